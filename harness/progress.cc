#include "harness/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace gd::harness {

Progress::Progress(size_t total, bool enabled)
    : total_(total),
      enabled_(enabled),
      terminal_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::Update(size_t done, int errors) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ < std::chrono::milliseconds(terminal_ ? 200 : 5000)) return;
  last_print_ = now;
  Print(done, errors, false);
}

void Progress::Finish(size_t done, int errors) { Print(done, errors, true); }

void Progress::Print(size_t done, int errors, bool final) {
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0;
  const std::string status =
      fmt::format("{}/{} trials, {} errors, {:.2f} trials/s, {} {:.0f} s", done, total_, errors,
                  rate, final ? "took" : "ETA", final ? elapsed : eta);
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
    fmt::print(stderr, "\r[{}{}] {}{}", std::string(filled, '#'), std::string(kWidth - filled, '.'),
               status, final ? "\n" : "");
  } else {
    fmt::print(stderr, "gdbench: {}\n", status);
  }
  std::fflush(stderr);
}

}  // namespace gd::harness
