// The exception taxonomy for failures that are not bugs (STYLE.md, "three kinds of failure").
// Every message is one line that names the file, the element (line, vertex, face) and the problem;
// the command line prints it as it is and exits with code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace rectatlas::core {

// The input is well-formed as a file but not usable (index out of range, NaN coordinate, ...),
// or an option value is out of its range.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A file cannot be opened, read, parsed or written.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical solver failed in a way no fallback recovers from.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rectatlas::core
