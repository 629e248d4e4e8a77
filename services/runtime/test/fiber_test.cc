// The fiber the host's step loop runs on (satsim/runtime/fiber.h): no poke is lost, whatever thread pokes and
// whenever; what must run on the driver's thread does; what the body throws reaches the driver.
#include "satsim/runtime/fiber.h"

#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace satsim::runtime {
namespace {

// The thread running the caller. (Not std::this_thread::get_id(): pthread_self() is declared const, so the compiler
// may read it once for a whole function, across a Park; the rule in fiber.h.)
long ThisThread() { return syscall(SYS_gettid); }

// The body waits for each of n increments in turn; two other threads increment and poke. With the driver's slice
// at 30 s a lost poke would leave the body parked until the driver's next slice: the count of the driver's turns
// says whether that happened, not the time.
TEST(Fiber, NoPokeIsLostWhenTwoThreadsPokeWhileItRunsAndParks) {
  constexpr int kN = 20000;
  std::atomic<int> counter{0};
  Fiber* self = nullptr;
  int seen = 0;
  std::vector<long> ran_on;
  const long driver = ThisThread();
  Fiber f([&] {
    for (int i = 1; i <= kN; ++i) {
      while (counter.load() < i) self->Park();
      ++seen;
      if (ran_on.empty() || ran_on.back() != ThisThread()) ran_on.push_back(ThisThread());
    }
  });
  self = &f;
  const auto poker = [&] {
    for (int i = 0; i < kN / 2; ++i) {
      counter.fetch_add(1);
      f.Poke();
    }
  };
  f.Drive(std::chrono::milliseconds(0));   // starts it: it parks waiting for the first increment
  std::thread a(poker), b(poker);
  int turns = 1;
  while (!f.done()) {
    f.Drive(std::chrono::seconds(30));
    ++turns;
  }
  a.join();
  b.join();
  EXPECT_EQ(seen, kN);
  EXPECT_LE(turns, 2);   // (the start, and the turn that waits for the end; a lost poke makes a third, 30 s later)
  // It was carried on by the pokers' threads, not only by the driver.
  EXPECT_TRUE(std::any_of(ran_on.begin(), ran_on.end(), [&](long t) { return t != driver; }));
}

TEST(Fiber, WhatFollowsParkForDriverRunsOnTheDriversThread) {
  const long driver = ThisThread();
  long before = 0, after = 0;
  std::atomic<bool> go{false};
  Fiber* self = nullptr;
  Fiber f([&] {
    while (!go.load()) self->Park();
    before = ThisThread();
    self->ParkForDriver();
    after = ThisThread();
    EXPECT_TRUE(self->on_driver());
  });
  self = &f;
  f.Drive(std::chrono::milliseconds(0));
  std::thread t([&] {
    go.store(true);
    f.Poke();   // carries it on here, up to ParkForDriver
    f.Poke();   // refused: it waits for the driver
  });
  t.join();
  EXPECT_NE(before, driver);
  EXPECT_FALSE(f.done());
  while (!f.done()) f.Drive(std::chrono::seconds(30));
  EXPECT_EQ(after, driver);
}

TEST(Fiber, APokeFromTheBodyItselfCarriesOnAfterItParks) {
  int steps = 0;
  Fiber* self = nullptr;
  Fiber f([&] {
    self->Poke();   // (as a delivery to a sink of its own process does)
    self->Park();   // carried on at once by the runner, which saw the poke
    ++steps;
  });
  self = &f;
  f.Drive(std::chrono::seconds(30));
  EXPECT_TRUE(f.done());
  EXPECT_EQ(steps, 1);
}

TEST(Fiber, WhatTheBodyThrowsReachesTheDriver) {
  Fiber* self = nullptr;
  Fiber f([&] {
    self->Park();
    throw std::runtime_error("the step loop failed");
  });
  self = &f;
  f.Drive(std::chrono::milliseconds(0));
  std::thread t([&] { f.Poke(); });   // it ends on this thread
  t.join();
  EXPECT_TRUE(f.done());
  EXPECT_THROW(f.Drive(std::chrono::milliseconds(0)), std::runtime_error);
}

}  // namespace
}  // namespace satsim::runtime
