// The spherecal command line: every subcommand is a function of this library so tests can call
// it in-process. Exit codes: 0 success, 1 internal error, 2 bad input (nothing written),
// 3 calibration impossible (with the reason).
#pragma once

#include <ostream>

namespace spherecal {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitCalibrationImpossible = 3;
// calibrate: a result was written but its verdict is "fail" (result.json says why).
inline constexpr int kExitVerdictFail = 4;

// Parses argv and runs the chosen subcommand, writing its human output to `out` and errors
// (one line each) to `err`. Returns the process exit status.
int RunCli(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace spherecal
