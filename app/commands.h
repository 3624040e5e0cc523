// The spherecal command line: every subcommand is a function of a library so tests can call
// it in-process. Exit codes: 0 success, 1 internal error, 2 bad input (nothing written),
// 3 calibration impossible (with the reason), 4 a result whose verdict is "fail".
#pragma once

#include <ostream>
#include <string_view>

namespace spherecal {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitCalibrationImpossible = 3;
// calibrate: a result was written but its verdict is "fail" (result.json says why).
inline constexpr int kExitVerdictFail = 4;

inline constexpr const char* kVersion = "spherecal 0.1.0";
inline constexpr const char* kReportHelp = "Calibrate (or read a result) and render a PNG report";
inline constexpr const char* kGuiHelp = "The operator's window (or --screenshot without a display)";

// Parses argv and runs the chosen subcommand of check, simulate, calibrate and import, writing
// its human output to `out` and errors (one line each) to `err`. Returns the process exit
// status. report and gui are listed in the help but run in spherecal-render (render_cli.h):
// given here they are an internal error (main starts the renderer for them first).
int RunCli(int argc, char** argv, std::ostream& out, std::ostream& err);

// True for the subcommands that render (report, gui).
bool IsRenderCommand(std::string_view subcommand);
// True when the command line renders: report, gui, or verify with --report.
bool NeedsRenderer(int argc, char** argv);

// Replaces this process by `spherecal-render` beside it (the directory of /proc/self/exe)
// with the same arguments. Returns only on failure: 1, with one line on `err`.
int StartRenderer(int argc, char** argv, std::ostream& err);

}  // namespace spherecal
