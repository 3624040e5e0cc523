// What every spherecal command line shares: the read limits, the one-line error form, the
// exit statuses of the exceptions (core/error.h) and small flag parsers.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/session.h"
#include "core/session_io.h"

namespace CLI {
class App;
}

namespace spherecal {

// The read limits of every command that reads a session or imports (README "Limits"), as
// given on the command line; validated by ParseLimits before anything is read.
struct LimitFlags {
  std::string file_mib = "64";
  std::string profile_mib = "256";
  std::string points = "1000000";
  std::string samples = "100000";
  std::string nesting = "64";
  std::string total_points = "10000000";
};

// Registers the --max-* read limit flags on `app`.
void AddLimitOptions(CLI::App* app, LimitFlags* f);

// The read limits the flags give; InputError naming the flag on a bad value.
SessionReadOptions ParseLimits(const LimitFlags& f);

// An error message as one line: a line break from a file name (or any other source) would
// break the one-line promise of exit statuses 2 and 3, so each becomes "\n" (or "\r").
std::string OneLine(const std::string& message);

// "x01,x02" -> {"x01", "x02"} (empty fields dropped).
std::vector<std::string> SplitIds(const std::string& text);

// "MM,DEG" of --robot-accuracy (both positive) or --target (both >= 0, not both 0); InputError
// naming `flag` with `example` otherwise.
std::pair<double, double> ParseMmDeg(const std::string& flag, const std::string& text,
                                     bool zero_allowed, const std::string& example);

// "1.5,-2,3" -> {1.5, -2, 3}: finite numbers separated by commas; `count` of them unless 0.
// InputError "FLAG: 'x' is not a number; expected WHAT" (or the count) otherwise.
std::vector<double> ParseNumbers(const std::string& flag, const std::string& text, size_t count,
                                 const std::string& what);

// The ids of --reject ("ID,ID") and the sides of --side ("ID=+,ID=-"), each a sample of
// `session`; InputError naming the flag and the item otherwise.
std::set<std::string> ParseRejected(const std::string& text, const Session& session);
std::map<std::string, int> ParseSides(const std::string& text, const Session& session);

// Parses argv into `app`. Returns the exit status when the command line ends here (help,
// version: 0; a parse error: 2, one line on `err`), nullopt when a subcommand is to run.
std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv, std::ostream& out,
                                    std::ostream& err);

// Runs `command` and maps what it throws to the exit statuses (commands.h) with one line on
// `err`: InputError 2, CalibrationError 3 ("calibration impossible: ..."), others 1.
int RunGuarded(const std::function<int()>& command, std::ostream& err);

}  // namespace spherecal
