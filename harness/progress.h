#pragma once

#include <chrono>
#include <cstddef>

namespace gd::harness {

// Progress of a run on stderr: a bar with rate and ETA on a terminal, a plain
// line every few seconds otherwise (logs, CI).
class Progress {
 public:
  Progress(size_t total, bool enabled);
  void Update(size_t done, int errors);
  void Finish(size_t done, int errors);

 private:
  void Print(size_t done, int errors, bool final);

  size_t total_;
  bool enabled_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace gd::harness
