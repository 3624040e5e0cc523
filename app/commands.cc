#include "app/commands.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include "app/gui/app_state.h"
#include "app/gui_command.h"
#include "app/import_command.h"
#include "app/paths.h"
#include "app/report_command.h"
#include "core/calibration.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/methods.h"
#include "core/result_io.h"
#include "core/session_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace fs = std::filesystem;

namespace {

// " eiv huber, joint cauchy": each method's default of `what` ("loss", "scale" or
// "iterations"), from core/methods.h, for the help texts.
std::string MethodDefaults(const std::string& what) {
  std::string out;
  for (const MethodInfo& m : Methods()) {
    if (m.default_loss.empty()) continue;
    char value[32];
    if (what == "loss") {
      std::snprintf(value, sizeof(value), "%s", m.default_loss.c_str());
    } else if (what == "scale") {
      std::snprintf(value, sizeof(value), "%g", m.default_loss_scale_sigma);
    } else {
      std::snprintf(value, sizeof(value), "%d", m.default_max_iterations);
    }
    out += (out.empty() ? " " : ", ") + m.name + " " + value;
  }
  return out;
}

// "x01,x02" -> {"x01", "x02"} (empty fields dropped).
std::vector<std::string> SplitIds(const std::string& text) {
  std::vector<std::string> ids;
  std::stringstream in(text);
  std::string id;
  while (std::getline(in, id, ',')) {
    if (!id.empty()) ids.push_back(id);
  }
  return ids;
}

// The calibration options of a review.json written by the window (its decisions), so that the
// command line reproduces what the operator saw. Rejected ids the session does not have are an
// error: the file belongs to another session.
CalibrationOptions ReviewOptions(const std::string& path, const Session& session,
                                 const CalibrationOptions& base) {
  SessionReadOptions limits;
  limits.max_session_json_bytes = 1u << 20;
  const nlohmann::json j = ReadJsonFile(path, limits);  // session.json's checks.
  std::vector<std::string> dropped;
  Decisions d;
  try {
    d = DecisionsFromJson(j, session, &dropped);
  } catch (const InputError& e) {
    std::string m = e.what();
    if (m.rfind("review.json: ", 0) == 0) m = m.substr(13);
    throw InputError(path + ": " + m);
  }
  if (!dropped.empty()) {
    throw InputError(path + ": rejected: no sample '" + dropped.front() + "' in " +
                     session.folder.string() + " (a review.json of another session?)");
  }
  CalibrationOptions o = d.ToOptions();
  o.arc = base.arc;
  o.group_tolerance_deg = base.group_tolerance_deg;
  return o;
}

// "MM,DEG" of --robot-accuracy (both positive) or --target (both >= 0, not both 0); InputError
// naming `flag` with `example` otherwise.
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

// An error message as one line: a line break from a file name (or any other source) would
// break the one-line promise of exit statuses 2 and 3, so each becomes "\n" (or "\r").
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

int CheckCommand(const std::string& folder, const SessionReadOptions& read, std::ostream& out) {
  const Session s = ReadSession(folder, read);
  const std::vector<std::string> groups =
      EffectiveGroups(s, CalibrationOptions().group_tolerance_deg);
  bool groups_given = true;
  for (const Sample& x : s.samples) groups_given = groups_given && !x.group.empty();
  std::vector<size_t> counts;
  int skipped = 0;
  for (const Sample& x : s.samples) {
    counts.push_back(x.profile.size());
    skipped += x.skipped_points;
  }
  std::vector<size_t> sorted = counts;
  std::sort(sorted.begin(), sorted.end());
  out << "session: " << folder << (s.name.empty() ? "" : " (" + s.name + ")") << "\n";
  out << "units: " << s.units << "; sphere radius " << s.sphere_radius_mm / s.LengthToMm() << " "
      << s.units << "\n";
  out << "pose convention: " << PoseConventionName(s.convention) << "\n";
  out << "profile axes: " << AxisName(s.profile_axes[0]) << "," << AxisName(s.profile_axes[1])
      << " (laser-plane normal: sensor " << AxisName(s.NormalAxis()) << ")\n";
  out << "samples: " << s.samples.size() << "\n";
  out << "points per profile: min " << sorted.front() << ", median " << sorted[sorted.size() / 2]
      << ", max " << sorted.back() << "; no-return points skipped: " << skipped << "\n";
  std::map<std::string, int> per_group;
  std::vector<std::string> order;
  for (const auto& g : groups) {
    if (per_group[g]++ == 0) order.push_back(g);
  }
  out << "groups (" << (groups_given ? "from session.json" : "found by flange orientation")
      << "): " << order.size() << "\n";
  for (const auto& g : order) out << "  " << g << ": " << per_group[g] << " samples\n";
  for (size_t i = 0; i < s.samples.size(); ++i) {
    const Sample& x = s.samples[i];
    out << "  sample " << x.id << ": group " << groups[i] << ", " << x.profile.size() << " points"
        << (x.side ? std::string(", side ") + (*x.side > 0 ? "+" : "-") : std::string()) << "\n";
  }
  out << "OK\n";
  return kExitOk;
}

}  // namespace

int RunCli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  // Ceres logs through glog to stderr ("Linear solver failure ..." when a step fails, which the
  // solver recovers from): that would break the one-line error output. Its failures reach us
  // through its summary and become CalibrationErrors, so only fatal messages are kept.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"spherecal: hand-eye calibration of a line-laser scanner with a calibration sphere"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "spherecal 0.1.0");
  LimitFlags limits;  // Shared by the commands that read: only one subcommand runs.

  // check
  std::string check_session;
  CLI::App* check = app.add_subcommand("check", "Validate a session folder and print a summary");
  check->add_option("SESSION", check_session, "Session folder")->required();
  AddLimitOptions(check, &limits);

  // simulate
  SimulatorOptions sim;
  std::string sim_out, sim_convention = "kuka_xyzabc", sim_axes = "y,z";
  bool sim_force = false;
  CLI::App* simulate = app.add_subcommand("simulate", "Write a simulated session with truth.json");
  simulate->add_option("--preset", sim.preset, "Cell preset: paper or near-centre")
      ->capture_default_str();
  simulate->add_option("--out", sim_out, "Output session folder")->required();
  simulate->add_option("--seed", sim.seed, "Random seed")->capture_default_str();
  simulate->add_flag("--noise-free", sim.noise_free, "No noise at all");
  simulate->add_option("--convention", sim_convention, "Pose convention of session.json")
      ->capture_default_str();
  simulate->add_option("--units", sim.units, "mm or m")->capture_default_str();
  simulate->add_option("--profile-axes", sim_axes, "Sensor axes of the profile columns, e.g. y,z")
      ->capture_default_str();
  simulate->add_option("--sensor-noise", sim.sensor_noise_mm, "Point noise sigma, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-repeatability", sim.robot_repeatability_mm,
                   "Random position error sigma per pose, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-error", sim.robot_error_mm,
                   "Pose-dependent position error amplitude, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-orientation-error", sim.robot_orientation_error_deg,
                   "Orientation error sigma per pose, deg")
      ->capture_default_str();
  simulate->add_option("--outliers", sim.outlier_fraction, "Fraction of spurious points")
      ->capture_default_str();
  simulate->add_flag("--background", sim.background, "Also measure the table plane");
  simulate
      ->add_option("--extra-orientations", sim.extra_orientations,
                   "Extra samples at random orientations")
      ->capture_default_str();
  simulate->add_flag("--record-side", sim.record_side,
                     "Write each sample's side into session.json");
  simulate
      ->add_option("--steps-per-group", sim.steps_per_group, "Translation steps per orientation")
      ->capture_default_str();
  // Faults, to see what the verdict says of them.
  simulate
      ->add_option("--radius-error", sim.radius_error,
                   "Fault: session.json's radius is the true one times (1 + this)")
      ->capture_default_str();
  simulate
      ->add_option("--profile-scale-error", sim.profile_scale_error,
                   "Fault: profiles scaled by (1 + this)")
      ->capture_default_str();
  simulate
      ->add_option("--bump-mm", sim.bump_mm,
                   "Fault: sensor moved on the flange after half the samples, mm")
      ->capture_default_str();
  simulate->add_option("--bump-deg", sim.bump_deg, "Fault: ... and rotated, deg")
      ->capture_default_str();
  simulate->add_flag("--force", sim_force, "Replace an existing output folder");

  // calibrate
  std::string cal_session, cal_out = "result.json", cal_window = "none", cal_accuracy, cal_yaml,
                           cal_csv;
  CalibrationOptions cal;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Calibrate flange_from_sensor");
  calibrate->add_option("SESSION", cal_session, "Session folder")->required();
  calibrate->add_option("-o,--output", cal_out, "result.json to write")->capture_default_str();
  calibrate->add_option("--method", cal.method, MethodNames())->capture_default_str();
  calibrate->add_option("--window", cal_window, "Hard r/R window: LO,HI, paper (0.6,0.92) or none")
      ->capture_default_str();
  calibrate->add_flag("--estimate-radius", cal.estimate_radius, "Estimate the sphere radius too");
  calibrate->add_option("--robot-accuracy", cal_accuracy,
                        "Robot pose error prior MM,DEG (default 0.05,0.01)");
  calibrate->add_option(
      "--robust-loss", cal.robust_loss,
      "huber, cauchy or none (default: the method's own:" + MethodDefaults("loss") + ")");
  calibrate->add_option(
      "--robust-scale", cal.robust_scale_sigma,
      "Where the robust loss starts, in sigmas (default:" + MethodDefaults("scale") + ")");
  calibrate
      ->add_option("--max-iterations", cal.max_iterations,
                   "Solver iterations per pass before the solve counts as not converged "
                   "(exit 3); 0: the method's own (" +
                       MethodDefaults("iterations").substr(1) + ")")
      ->capture_default_str();
  std::string cal_reject, cal_review;
  calibrate->add_option("--reject", cal_reject, "Reject these sample ids: ID,ID,...");
  std::string cal_sides, cal_target;
  calibrate->add_option("--side", cal_sides,
                        "Set samples' sides (never changed by the search): ID=+,ID=-,...");
  calibrate->add_option("--target", cal_target,
                        "1 sigma target MM,DEG: the verdict fails above it (default none: "
                        "above 1 mm or 0.2 deg it warns)");
  CLI::Option* review_option = calibrate->add_option(
      "--review", cal_review,
      "Use the decisions of a review.json saved by `spherecal gui` (window, method, loss, "
      "robot accuracy, rejections)");
  for (const char* other : {"--method", "--window", "--estimate-radius", "--robot-accuracy",
                            "--robust-loss", "--robust-scale", "--reject"}) {
    review_option->excludes(other);
  }
  calibrate->add_option("--opencv-yaml", cal_yaml, "Also write an OpenCV FileStorage YAML");
  calibrate->add_option("--samples-csv", cal_csv, "Also write a per-sample CSV");
  AddLimitOptions(calibrate, &limits);

  // report
  ReportCommandOptions report_options;
  CLI::App* report =
      app.add_subcommand("report", "Calibrate (or read a result) and render a PNG report");
  AddReportOptions(report, &report_options);
  AddLimitOptions(report, &limits);

  // gui
  GuiCommandOptions gui_options;
  CLI::App* gui =
      app.add_subcommand("gui", "The operator's window (or --screenshot without a display)");
  AddGuiOptions(gui, &gui_options);
  AddLimitOptions(gui, &limits);

  // import
  ImportCommandOptions import_options;
  CLI::App* import =
      app.add_subcommand("import", "Build a session from a robot program and profile files");
  AddImportOptions(import, &import_options);
  AddLimitOptions(import, &limits);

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

  try {
    // The limits first: nothing is read before they are known to be valid.
    const SessionReadOptions read_options = ParseLimits(limits);
    import_options.limits = read_options;
    report_options.read = read_options;
    gui_options.read = read_options;
    if (check->parsed()) return CheckCommand(check_session, read_options, out);
    if (simulate->parsed()) {
      auto convention = ParsePoseConvention(sim_convention);
      if (!convention) throw InputError("--convention: '" + sim_convention + "' is unknown");
      sim.convention = *convention;
      sim.profile_axes = ParseProfileAxesFlag(sim_axes);
      const SimulatedSession s = Simulate(sim);
      WriteSession(s.session, sim_out, sim_force, {{"truth.json", s.truth.ToJson(sim.units)}});
      out << "wrote " << sim_out << ": " << s.session.samples.size() << " samples, truth.json\n";
      return kExitOk;
    }
    if (calibrate->parsed()) {
      cal.window = ParseWindowSpec(cal_window);
      if (!cal_accuracy.empty()) {
        std::tie(cal.robot_accuracy_mm, cal.robot_accuracy_deg) =
            ParseMmDeg("--robot-accuracy", cal_accuracy, false, "0.05,0.01");
      }
      std::string error;
      if (!cal.IsValid(&error)) throw InputError("--" + error);
      CheckDistinctPaths(
          {{"--output", cal_out}, {"--opencv-yaml", cal_yaml}, {"--samples-csv", cal_csv}});
      OutputSet outputs;
      const Session session = ReadSession(cal_session, read_options);
      if (!cal_review.empty()) {
        cal = ReviewOptions(cal_review, session, cal);
        if (!cal.IsValid(&error)) throw InputError(cal_review + ": " + error);
      }
      for (const std::string& id : SplitIds(cal_reject)) {
        if (std::none_of(session.samples.begin(), session.samples.end(),
                         [&](const Sample& s) { return s.id == id; })) {
          throw InputError("--reject: no sample '" + id + "' in " + cal_session);
        }
        cal.operator_rejected.insert(id);
      }
      for (const std::string& item : SplitIds(cal_sides)) {
        const size_t eq = item.rfind('=');
        const std::string id = eq == std::string::npos ? item : item.substr(0, eq);
        const std::string side = eq == std::string::npos ? "" : item.substr(eq + 1);
        if (side != "+" && side != "-") {
          throw InputError("--side: '" + item + "' is not ID=+ or ID=-");
        }
        if (std::none_of(session.samples.begin(), session.samples.end(),
                         [&](const Sample& s) { return s.id == id; })) {
          throw InputError("--side: no sample '" + id + "' in " + cal_session);
        }
        cal.side_overrides[id] = side == "+" ? 1 : -1;
      }
      if (!cal_target.empty()) {
        std::tie(cal.verdict.target_mm, cal.verdict.target_deg) =
            ParseMmDeg("--target", cal_target, true, "0.5,0.1");
        if (!cal.IsValid(&error)) throw InputError("--" + error);
      }
      CheckOutputPath(cal_out, cal_session, "--output");
      if (!cal_yaml.empty()) CheckOutputPath(cal_yaml, cal_session, "--opencv-yaml");
      if (!cal_csv.empty()) CheckOutputPath(cal_csv, cal_session, "--samples-csv");
      const CalibrationResult result = Calibrate(session, cal);
      outputs.Add(cal_out, ResultToJson(session, result).dump(2) + "\n");
      if (!cal_yaml.empty()) outputs.Add(cal_yaml, ResultToOpenCvYaml(session, result));
      if (!cal_csv.empty()) outputs.Add(cal_csv, ResultToSamplesCsv(session, result));
      outputs.Commit();
      out << result.BriefReport(session.convention, session.units);
      out << "wrote " << cal_out << (cal_yaml.empty() ? "" : ", " + cal_yaml)
          << (cal_csv.empty() ? "" : ", " + cal_csv) << "\n";
      if (result.verdict.level == VerdictLevel::kFail) {
        err << "spherecal: the verdict is FAIL: do not use this hand-eye; " << cal_out
            << " says why\n";
        return kExitVerdictFail;
      }
      return kExitOk;
    }
    if (report->parsed()) {
      CheckDistinctPaths(
          {{"--output", report_options.output},
           {"--outliers gallery",
            report_options.outliers > 0 ? GalleryPath(report_options.output) : std::string()}},
          {{"--result", report_options.result}});
      return RunReportCommand(report_options, out);
    }
    if (gui->parsed()) return RunGuiCommand(gui_options, out, err);
    if (import->parsed()) return RunImportCommand(import_options, out);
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
  return kExitOk;
}

}  // namespace spherecal
