#pragma once
// The two kinds of failure granseg reports. Both end a command with one message and a
// non-zero exit (app/ maps them to exit codes); neither leaves a half-written file behind.
#include <stdexcept>
#include <string>

namespace granseg {

// Bad input: case file, key, value, dump line, closure file. The message names the place
// (a JSON pointer such as /continuum/diffusion/A, or file:line) and the offending value.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run that cannot go on: solver failure, DEM instability, I/O failure.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace granseg
