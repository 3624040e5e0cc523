#include "app/cli_common.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "core/error.h"

namespace spherecal {

namespace {
// A whole number in [1, max] for a limit flag; InputError naming the flag otherwise.
std::uint64_t ParseCount(const std::string& flag, const std::string& text, std::uint64_t max,
                         const std::string& default_value) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || value < 1 || value > max) {
    throw InputError(flag + ": '" + text + "' is not a whole number from 1 to " +
                     std::to_string(max) + " (default " + default_value + ")");
  }
  return value;
}

// Mebibytes (fractions allowed, e.g. 0.5) for a size limit flag, as bytes.
std::uintmax_t ParseMib(const std::string& flag, const std::string& text,
                        const std::string& default_value) {
  double mib = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, mib);
  constexpr double kMaxMib = 1024.0 * 1024.0;  // 1 TiB.
  if (ec != std::errc() || ptr != end || !(mib > 0.0) || !(mib <= kMaxMib)) {
    throw InputError(flag + ": '" + text + "' is not a size in MiB above 0 and up to " +
                     FormatDouble(kMaxMib) + " (default " + default_value + ")");
  }
  return std::max<std::uintmax_t>(1, static_cast<std::uintmax_t>(std::llround(mib * 1048576.0)));
}

}  // namespace

void AddLimitOptions(CLI::App* app, LimitFlags* f) {
  app->add_option("--max-file-mib", f->file_mib,
                  "Read limit: largest session.json or pose file, MiB")
      ->type_name("MIB")
      ->capture_default_str();
  app->add_option("--max-profile-mib", f->profile_mib, "Read limit: largest profile file, MiB")
      ->type_name("MIB")
      ->capture_default_str();
  app->add_option("--max-points", f->points, "Read limit: most points in one profile")
      ->type_name("N")
      ->capture_default_str();
  app->add_option("--max-samples", f->samples, "Read limit: most samples in a session or import")
      ->type_name("N")
      ->capture_default_str();
  app->add_option("--max-total-points", f->total_points,
                  "Read limit: most points of all profiles of a session together")
      ->type_name("N")
      ->capture_default_str();
  app->add_option("--max-nesting,--max-json-depth", f->nesting,
                  "Read limit: deepest nesting of session.json and YAML/XML/JSON profiles")
      ->type_name("N")
      ->capture_default_str();
}

SessionReadOptions ParseLimits(const LimitFlags& f) {
  const LimitFlags defaults;
  SessionReadOptions o;
  o.max_session_json_bytes = ParseMib("--max-file-mib", f.file_mib, defaults.file_mib);
  o.max_profile_bytes = ParseMib("--max-profile-mib", f.profile_mib, defaults.profile_mib);
  o.max_points_per_profile =
      static_cast<std::size_t>(ParseCount("--max-points", f.points, 1000000000, defaults.points));
  o.max_samples =
      static_cast<std::size_t>(ParseCount("--max-samples", f.samples, 100000000, defaults.samples));
  o.max_json_depth =
      static_cast<int>(ParseCount("--max-nesting", f.nesting, 10000, defaults.nesting));
  o.max_total_points = static_cast<std::size_t>(
      ParseCount("--max-total-points", f.total_points, 10000000000ULL, defaults.total_points));
  return o;
}

std::string OneLine(const std::string& message) {
  std::string s;
  for (char c : message) {
    if (c == '\n') {
      s += "\\n";
    } else if (c == '\r') {
      s += "\\r";
    } else {
      s += c;
    }
  }
  return s;
}

std::vector<std::string> SplitIds(const std::string& text) {
  std::vector<std::string> ids;
  std::stringstream in(text);
  std::string id;
  while (std::getline(in, id, ',')) {
    if (!id.empty()) ids.push_back(id);
  }
  return ids;
}

std::pair<double, double> ParseMmDeg(const std::string& flag, const std::string& text,
                                     bool zero_allowed, const std::string& example) {
  const size_t comma = text.find(',');
  try {
    size_t a = 0, b = 0;
    if (comma == std::string::npos) throw std::invalid_argument("");
    const double mm = std::stod(text.substr(0, comma), &a);
    const double deg = std::stod(text.substr(comma + 1), &b);
    const bool in_range =
        zero_allowed ? mm >= 0 && deg >= 0 && (mm > 0 || deg > 0) : mm > 0 && deg > 0;
    if (a != comma || b != text.size() - comma - 1 || !in_range || !std::isfinite(mm) ||
        !std::isfinite(deg)) {
      throw std::invalid_argument("");
    }
    return {mm, deg};
  } catch (const std::exception&) {
    throw InputError(flag + ": '" + text + "' is not MM,DEG with two " +
                     (zero_allowed ? "non-negative numbers, not both 0" : "positive numbers") +
                     " (e.g. " + example + ")");
  }
}

std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv, std::ostream& out,
                                    std::ostream& err) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    err << "spherecal: " << message << " (see spherecal --help)\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

int RunGuarded(const std::function<int()>& command, std::ostream& err) {
  try {
    return command();
  } catch (const InputError& e) {
    err << "spherecal: " << OneLine(e.what()) << "\n";
    return kExitBadInput;
  } catch (const CalibrationError& e) {
    err << "spherecal: calibration impossible: " << OneLine(e.what()) << "\n";
    return kExitCalibrationImpossible;
  } catch (const std::exception& e) {
    err << "spherecal: internal error: " << OneLine(e.what()) << "\n";
    return kExitInternal;
  }
}

std::vector<double> ParseNumbers(const std::string& flag, const std::string& text, size_t count,
                                 const std::string& what) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw InputError(flag + ": '" + OneLine(item) + "' is not a number; expected " + what);
    }
    values.push_back(v);
  }
  if (count > 0 && values.size() != count) {
    throw InputError(flag + ": " + std::to_string(values.size()) + " numbers; expected " + what);
  }
  return values;
}

namespace {
bool HasSampleId(const Session& session, const std::string& id) {
  return std::any_of(session.samples.begin(), session.samples.end(),
                     [&](const Sample& s) { return s.id == id; });
}
}  // namespace

std::set<std::string> ParseRejected(const std::string& text, const Session& session) {
  std::set<std::string> ids;
  for (const std::string& id : SplitIds(text)) {
    if (!HasSampleId(session, id)) {
      throw InputError("--reject: no sample '" + OneLine(id) + "' in " + session.folder.string());
    }
    ids.insert(id);
  }
  return ids;
}

std::map<std::string, int> ParseSides(const std::string& text, const Session& session) {
  std::map<std::string, int> sides;
  for (const std::string& item : SplitIds(text)) {
    const size_t eq = item.rfind('=');
    const std::string id = eq == std::string::npos ? item : item.substr(0, eq);
    const std::string side = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (side != "+" && side != "-") {
      throw InputError("--side: '" + OneLine(item) + "' is not ID=+ or ID=-");
    }
    if (!HasSampleId(session, id)) {
      throw InputError("--side: no sample '" + OneLine(id) + "' in " + session.folder.string());
    }
    sides[id] = side == "+" ? 1 : -1;
  }
  return sides;
}

}  // namespace spherecal
