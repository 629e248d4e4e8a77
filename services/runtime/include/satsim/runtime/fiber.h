// A function on a stack of its own that any thread may carry on (docs/runtime.md "The host on the delivering
// thread"). A distributed lockstep host runs its step loop in one: where it would sleep on the bus's condition
// variable and be woken by the thread that delivered a sample, it parks instead, and the delivering thread (Fast
// DDS's receiver) carries it on at once, which saves a hand-over between two threads per delivery.
//
// Rules for the body: it parks only where it holds no lock (a mutex locked on one thread and unlocked on another is
// undefined) and is not inside a catch block; a function that parks reads nothing of its thread's own (a
// thread_local, errno, pthread_self(): the compiler may read them once per function, and after a Park the function
// may run on another thread); what must not run on a delivering thread (waiting for that thread's own work:
// acknowledgements, a sleep) goes after ParkForDriver, which carries on only on the driver's thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>

namespace satsim::runtime {

class Fiber {
 public:
  // Nothing runs until the driver's first Drive.
  explicit Fiber(std::function<void()> body, size_t stack_bytes = size_t{8} << 20);
  ~Fiber();
  Fiber(const Fiber&) = delete;
  Fiber& operator=(const Fiber&) = delete;

  // (Any thread, any time, no lock held) What the body waits for may have come: carries it on here, now, if it is
  // parked (not for the driver); otherwise makes its runner carry it on once more when it parks. Never blocks.
  void Poke() { Resume(false); }
  // (The driver's thread) Carries the body on (its timed checks: deadlines, stop requests, liveness), then waits up to
  // `slice` for a ParkForDriver or the end. Rethrows what the body threw, once it has ended.
  void Drive(std::chrono::milliseconds slice);
  bool done() const { return state_.load() == kDone; }

  // (In the body) Gives the thread back until the next Poke or Drive.
  void Park();
  // (In the body) Gives the thread back and carries on only on the driver's thread; no-op if on it already.
  void ParkForDriver();
  bool on_driver() const { return on_driver_; }

 private:
  enum State : int { kParked, kParkedForDriver, kRunning, kDone };
  struct Context;
  static void Entry(unsigned lo, unsigned hi);
  void Resume(bool driver);

  std::function<void()> body_;
  std::unique_ptr<Context> ctx_;
  void* stack_ = nullptr;
  size_t stack_bytes_ = 0;
  std::atomic<int> state_{kParked};
  std::atomic<bool> poke_{false};
  bool wants_driver_ = false;   // (written by the body, read by its runner after it parked)
  bool finished_ = false;
  bool on_driver_ = false;
  std::exception_ptr error_;
  std::mutex driver_mutex_;
  std::condition_variable driver_cv_;
};

}  // namespace satsim::runtime
