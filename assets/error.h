#pragma once

#include <stdexcept>
#include <string>

namespace gd {

// Bad input or configuration: the message names where (file, line, key or byte
// offset), what was expected and what was found. Thrown at module boundaries
// only; a trial turns it into an error status, the command line into exit 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gd
