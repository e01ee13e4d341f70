#pragma once

// A request to stop a run, from a signal (SIGINT, SIGTERM) or a caller:
// workers take no new trial, providers' process groups are killed at once,
// the trials in flight are discarded (a rerun redoes them), and the store
// keeps every trial it committed.

namespace gd::harness {

// Async-signal-safe: a signal handler may call it. `signal` is what the run
// reports (0: not a signal).
void RequestStop(int signal) noexcept;
bool StopRequested() noexcept;
int StopSignal() noexcept;  // the signal of the first request, 0 if none or not a signal
// For tests and for a process that runs again after a stop.
void ClearStopRequest() noexcept;

}  // namespace gd::harness
