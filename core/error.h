// Error types that cross the core/app boundary. The CLI maps them to exit codes:
// InputError -> 2 (bad input, nothing written), CalibrationError -> 3 (the data cannot be
// calibrated, with the reason).
#pragma once

#include <stdexcept>
#include <string>

namespace spherecal {

// Bad input. what() is one line naming the file, the line or field, and what was expected,
// e.g. "session.json: samples[3].pose: expected 6 numbers for kuka_xyzabc, got 5".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// The data are valid but cannot give a trustworthy calibration (degenerate motion, too few
// usable samples, a solver that did not converge). what() names the cause and the remedy.
class CalibrationError : public std::runtime_error {
 public:
  explicit CalibrationError(const std::string& message) : std::runtime_error(message) {}
};

// A solve stopped on request (CalibrationOptions::cancel); no result. Not a CalibrationError:
// a cancelled solve says nothing about the data.
class SolveCancelled : public std::runtime_error {
 public:
  SolveCancelled() : std::runtime_error("the solve was cancelled") {}
};

}  // namespace spherecal
