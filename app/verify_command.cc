#include "app/verify_command.h"

#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli_common.h"
#include "app/commands.h"
#include "app/paths.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/verify.h"

namespace spherecal {
namespace {

nlohmann::json ToJson(const VerifyResult& r, const Session& session) {
  const double s = 1.0 / session.LengthToMm();
  auto vec = [](const Eigen::Vector3d& v, double f) {
    return nlohmann::json::array({v[0] * f, v[1] * f, v[2] * f});
  };
  nlohmann::json samples = nlohmann::json::array();
  for (const VerifySample& x : r.samples) {
    nlohmann::json j = {{"id", x.id}, {"used", x.used}};
    if (x.used) {
      j["r_over_R"] = x.r_over_R;
      j["side"] = x.side > 0 ? "+" : "-";
      j["center_base"] = vec(x.center_base, s);
      j["offset"] = x.offset_mm * s;
      j["offset_sigma"] = x.offset_sigma;
    } else {
      j["reason"] = x.reason;
    }
    samples.push_back(j);
  }
  return {
      {"format", "spherecal-verify/1"},
      {"units", session.units},
      {"verdict",
       {{"level", VerifyLevelName(r.level)}, {"headline", r.headline}, {"reasons", r.reasons}}},
      {"test",
       {{"chi2", r.chi2},
        {"dof", r.dof},
        {"limit", r.limit},
        {"chi2_after_change", r.chi2_after_change},
        {"sphere_free", r.sphere_free},
        {"robot_sigma", r.robot_sigma_mm * s},
        {"scatter_rms", r.scatter_rms_mm * s}}},
      {"change",
       {{"translation", vec(r.change.translation_mm, s)},
        {"rotation_deg", vec(r.change.rotation_deg, 1.0)},
        {"std",
         {{"translation", vec(r.change_sigma.tail<3>(), s)},
          {"rotation_deg", vec(r.change_sigma.head<3>(), 1.0)}}}}},
      {"sphere_center", vec(r.sphere_center, s)},
      {"samples", samples},
  };
}

}  // namespace

CLI::App* AddVerifySubcommand(CLI::App* parent, VerifyCommandOptions* o, LimitFlags* limits) {
  CLI::App* app = parent->add_subcommand(
      "verify", "Check that a hand-eye is still right with a few poses (exit 4 when not)");
  app->add_option("SESSION", o->session, "Session folder of the check poses (3 or more)")
      ->required();
  CLI::Option* result =
      app->add_option("--result", o->result, "The reference: a result.json of calibrate");
  CLI::Option* tcp = app->add_option(
      "--tcp", o->tcp, "The reference as the controller shows the tool frame: V1,...,Vn");
  result->excludes(tcp);
  app->add_option("--convention", o->convention, "Convention of --tcp (default: the session's)");
  app->add_option("--units", o->units, "Units of --tcp: mm or m (default: the session's)");
  app->add_option("--tcp-std", o->tcp_std,
                  "1 sigma of --tcp: MM,DEG per axis (default 0,0: exact)");
  app->add_option("--robot-accuracy", o->robot_accuracy,
                  "Robot pose error MM,DEG (default 0.05,0.01; the reference's when larger)");
  app->add_flag("--sphere-moved", o->sphere_moved,
                "The sphere may have moved since the calibration: its centre is estimated");
  app->add_option("--reject", o->reject, "Leave these poses out: ID,ID,...");
  app->add_option("--side", o->sides, "Set poses' sides: ID=+,ID=-,...");
  app->add_option("--json", o->json, "Also write the outcome as JSON (spherecal-verify/1)");
  app->add_option("--report", o->report, "Also write a one-page PNG of the check (1600x1000)");
  AddLimitOptions(app, limits);
  return app;
}

int RunVerifyCommand(const VerifyCommandOptions& o, std::ostream& out,
                     const VerifyPngRenderer& render) {
  if (!o.report.empty() && !render) {
    throw std::logic_error("verify --report runs in spherecal-render (StartRenderer)");
  }
  CheckDistinctPaths({{"--json", o.json}, {"--report", o.report}}, {{"--result", o.result}});
  if (!o.json.empty()) CheckOutputPath(o.json, o.session, "--json");
  if (!o.report.empty()) CheckOutputPath(o.report, o.session, "--report");
  if (o.result.empty() == o.tcp.empty()) {
    throw InputError("verify: give the reference hand-eye: --result OLD.json or --tcp V1,...");
  }
  if (o.result.empty() == false &&
      (!o.convention.empty() || !o.units.empty() || !o.tcp_std.empty())) {
    throw InputError(
        "--convention, --units and --tcp-std describe --tcp; a result.json names "
        "its own");
  }
  VerifyOptions options;
  if (!o.robot_accuracy.empty()) {
    std::tie(options.robot_accuracy_mm, options.robot_accuracy_deg) =
        ParseMmDeg("--robot-accuracy", o.robot_accuracy, false, "0.05,0.01");
  }
  double tcp_mm = 0.0, tcp_deg = 0.0;
  if (!o.tcp_std.empty()) {
    std::tie(tcp_mm, tcp_deg) = ParseMmDeg("--tcp-std", o.tcp_std, true, "0.05,0.01");
  }
  std::optional<PoseConvention> convention;
  if (!o.convention.empty()) {
    convention = ParsePoseConvention(o.convention);
    if (!convention) {
      throw InputError("--convention: '" + OneLine(o.convention) + "' is not a pose convention");
    }
  }
  if (!o.units.empty() && o.units != "mm" && o.units != "m") {
    throw InputError("--units: '" + OneLine(o.units) + "': expected mm or m");
  }
  const std::vector<double> tcp_values =
      o.tcp.empty() ? std::vector<double>() : ParseNumbers("--tcp", o.tcp, 0, "V1,V2,...");
  const Session session = ReadSession(o.session, o.read);
  options.rejected = ParseRejected(o.reject, session);
  options.side_overrides = ParseSides(o.sides, session);
  options.sphere_moved = o.sphere_moved;
  const ReferenceHandEye reference =
      o.result.empty()
          ? ReferenceFromValues(tcp_values, convention.value_or(session.convention),
                                o.units.empty() ? session.units : o.units, tcp_mm, tcp_deg)
          : ReadReferenceResult(o.result, session, o.read);
  const VerifyResult r = Verify(session, reference, options);
  OutputSet outputs;
  if (!o.json.empty()) outputs.Add(o.json, ToJson(r, session).dump(2) + "\n");
  if (!o.report.empty()) outputs.Add(o.report, render(session, r, reference.source));
  outputs.Commit();
  out << r.BriefReport();
  if (!o.report.empty()) out << "wrote " << o.report << "\n";
  if (reference.covariance.topLeftCorner<6, 6>().isZero()) {
    out << (o.tcp.empty()
                ? "note: " + o.result + " has no 1 sigma of its hand-eye: it is taken as exact\n"
                : std::string("note: the --tcp hand-eye is taken as exact; give "
                              "--tcp-std MM,DEG for its 1 sigma\n"));
  }
  return r.level == VerifyLevel::kStillValid ? kExitOk : kExitVerdictFail;
}

}  // namespace spherecal
