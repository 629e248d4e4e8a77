#include "satsim/runtime/fiber.h"

#include <sys/mman.h>
#include <ucontext.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace satsim::runtime {

struct Fiber::Context {
  ucontext_t body;     // where the body parked
  ucontext_t runner;   // where its present runner called Resume (one runner at a time: the state says who)
};

Fiber::Fiber(std::function<void()> body, size_t stack_bytes) : body_(std::move(body)), ctx_(new Context) {
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  stack_bytes_ = (stack_bytes + page - 1) / page * page + page;   // and a guard page below it
  stack_ = mmap(nullptr, stack_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_STACK, -1, 0);
  if (stack_ == MAP_FAILED) {
    stack_ = nullptr;
    throw std::runtime_error("cannot map a stack of " + std::to_string(stack_bytes_) + " bytes for the host's step loop: " +
                             std::strerror(errno));
  }
  if (mprotect(stack_, page, PROT_NONE) != 0) {
    const int err = errno;
    munmap(stack_, stack_bytes_);
    stack_ = nullptr;
    throw std::runtime_error(std::string("cannot protect the guard page of the step loop's stack: ") + std::strerror(err));
  }
  if (getcontext(&ctx_->body) != 0) {
    const int err = errno;
    munmap(stack_, stack_bytes_);
    stack_ = nullptr;
    throw std::runtime_error(std::string("getcontext failed for the step loop's stack: ") + std::strerror(err));
  }
  ctx_->body.uc_stack.ss_sp = static_cast<char*>(stack_) + page;
  ctx_->body.uc_stack.ss_size = stack_bytes_ - page;
  ctx_->body.uc_link = nullptr;   // (Entry never returns: it swaps back to its runner)
  const auto p = reinterpret_cast<uintptr_t>(this);
  makecontext(&ctx_->body, reinterpret_cast<void (*)()>(&Fiber::Entry), 2, static_cast<unsigned>(p & 0xffffffffu),
              static_cast<unsigned>(static_cast<uint64_t>(p) >> 32));
}

Fiber::~Fiber() {
  if (stack_) munmap(stack_, stack_bytes_);
}

void Fiber::Entry(unsigned lo, unsigned hi) {
  auto* self = reinterpret_cast<Fiber*>(static_cast<uintptr_t>((static_cast<uint64_t>(hi) << 32) | lo));
  try {
    self->body_();
  } catch (...) {
    self->error_ = std::current_exception();
  }
  self->finished_ = true;
  swapcontext(&self->ctx_->body, &self->ctx_->runner);   // never resumed
  std::terminate();
}

void Fiber::Resume(bool driver) {
  poke_.store(true);
  while (true) {
    int expected = kParked;
    bool ok = state_.compare_exchange_strong(expected, kRunning);
    if (!ok && driver && expected == kParkedForDriver) ok = state_.compare_exchange_strong(expected, kRunning);
    if (!ok) return;   // running elsewhere (its runner sees the poke), for the driver, or done
    poke_.store(false);
    wants_driver_ = false;
    on_driver_ = driver;
    swapcontext(&ctx_->runner, &ctx_->body);
    // The body parked (or ended): only now may another thread carry it on.
    if (finished_) {
      state_.store(kDone);
      { std::lock_guard<std::mutex> l(driver_mutex_); }
      driver_cv_.notify_all();
      return;
    }
    if (wants_driver_) {
      state_.store(kParkedForDriver);
      { std::lock_guard<std::mutex> l(driver_mutex_); }
      driver_cv_.notify_all();
      return;
    }
    state_.store(kParked);
    // A poke that came while it ran (and found it running) is this runner's to honour.
    if (!poke_.load()) return;
  }
}

void Fiber::Park() { swapcontext(&ctx_->body, &ctx_->runner); }

void Fiber::ParkForDriver() {
  if (on_driver_) return;
  wants_driver_ = true;
  Park();
}

void Fiber::Drive(std::chrono::milliseconds slice) {
  if (state_.load() != kDone) Resume(true);
  if (state_.load() == kDone) {
    if (error_) {
      auto e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
    return;
  }
  std::unique_lock<std::mutex> l(driver_mutex_);
  driver_cv_.wait_for(l, slice, [&] {
    const int s = state_.load();
    return s == kParkedForDriver || s == kDone;
  });
}

}  // namespace satsim::runtime
