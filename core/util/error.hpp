#pragma once
// Errors (ARCHITECTURE.md "Errors"): bad input is an InputError naming the file, key,
// frame or camera; the command line prints it on one line and exits with status 2.
// Anything else that escapes is an internal failure (exit status 1).
#include <stdexcept>
#include <string>

namespace tt {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown when a stop token was honoured; not an error for the user.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

[[noreturn]] inline void input_error(const std::string& what) { throw InputError(what); }

}  // namespace tt
