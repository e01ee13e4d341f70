#include "harness/stop.h"

#include <atomic>

namespace gd::harness {
namespace {

// Lock-free atomics are what a signal handler may touch.
std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

}  // namespace

void RequestStop(int signal) noexcept {
  int none = 0;
  stop_signal.compare_exchange_strong(none, signal);
  stop_requested.store(true);
}

bool StopRequested() noexcept { return stop_requested.load(); }

int StopSignal() noexcept { return stop_signal.load(); }

void ClearStopRequest() noexcept {
  stop_requested.store(false);
  stop_signal.store(0);
}

}  // namespace gd::harness
