#pragma once

#include <stdexcept>

namespace gd::results {

// A store, summary or run folder that cannot be read or written as asked: a
// corrupt or foreign file, a conflict between runs, a bad key. The message
// names the path, trial or key concerned.
class ResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gd::results
