#include "app/plan_command.h"

#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli_common.h"
#include "app/commands.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/plan.h"
#include "core/pose.h"
#include "core/session_io.h"
#include "core/verify.h"

namespace spherecal {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d Pose(const std::string& flag, const std::string& text, PoseConvention convention,
                       double to_mm) {
  const std::vector<double> v = ParseNumbers(
      flag, text, static_cast<size_t>(PoseValueCount(convention)),
      std::to_string(PoseValueCount(convention)) + " values of " + PoseConventionName(convention));
  Eigen::Isometry3d pose;
  std::string error;
  if (!PoseFromValues(convention, v, to_mm, &pose, &error)) throw InputError(flag + ": " + error);
  return pose;
}

nlohmann::json StdJson(const Eigen::Matrix<double, 6, 1>& s, double to_units) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"translation_mm", {num(s[3]), num(s[4]), num(s[5])}},
          {"rotation_deg", {num(s[0]), num(s[1]), num(s[2])}},
          {"translation", {num(s[3] * to_units), num(s[4] * to_units), num(s[5] * to_units)}}};
}

std::string StdText(const Eigen::Matrix<double, 6, 1>& s) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "translation %.3f %.3f %.3f mm, rotation %.4f %.4f %.4f deg",
                s[3], s[4], s[5], s[0], s[1], s[2]);
  return buf;
}

}  // namespace

void AddPlanOptions(CLI::App* app, PlanCommandOptions* o) {
  app->add_option("--sphere", o->sphere, "Approximate sphere centre X,Y,Z (base frame, --units)")
      ->required();
  app->add_option("--radius", o->radius_mm, "Sphere radius, mm")->required();
  CLI::Option* he =
      app->add_option("--hand-eye", o->hand_eye, "Approximate hand-eye V1,...,V6 (--convention)");
  CLI::Option* fr =
      app->add_option("--from-result", o->from_result, "The hand-eye of a previous result.json");
  he->excludes(fr);
  app->add_option("--start", o->start,
                  "A flange pose V1,...,V6 (--convention) at which the sensor sees the sphere")
      ->required();
  app->add_option("--convention", o->convention, "Pose convention of --start, --hand-eye")
      ->required();
  app->add_option("--units", o->units, "mm or m (of --sphere, --start, --hand-eye, --box)")
      ->capture_default_str();
  app->add_option("--samples", o->samples, "Poses in the plan")->capture_default_str();
  app->add_option("--format", o->format, "Program: fanuc, kuka, abb, ur or csv")->required();
  app->add_option("--out", o->out, "Output folder (created; plan.json and the program)")
      ->required();
  app->add_option("--max-tilt", o->max_tilt_deg, "Largest tilt from the start orientation, deg")
      ->capture_default_str();
  app->add_option("--fov-width", o->fov_width_mm,
                  "Profile width at the sphere, mm (default: the fan of 28 deg)");
  app->add_option("--depth", o->depth, "Measuring range along the rays MIN,MAX, mm (120,420)");
  app->add_option("--box", o->box, "Flange positions allowed X0,Y0,Z0,X1,Y1,Z1 (--units)");
  app->add_option("--seed", o->seed, "Seed of the candidate poses")->capture_default_str();
}

int RunPlanCommand(const PlanCommandOptions& o, std::ostream& out) {
  const std::optional<PoseConvention> convention = ParsePoseConvention(o.convention);
  if (!convention) {
    throw InputError("--convention: '" + OneLine(o.convention) + "' is not a pose convention");
  }
  if (o.units != "mm" && o.units != "m") {
    throw InputError("--units: '" + OneLine(o.units) + "': expected mm or m");
  }
  const double to_mm = o.units == "m" ? 1000.0 : 1.0;
  const std::optional<ProgramFormat> format = ParseProgramFormat(o.format);
  if (!format) {
    throw InputError("--format: '" + OneLine(o.format) + "': expected fanuc, kuka, abb, ur or csv");
  }
  if (o.hand_eye.empty() == o.from_result.empty()) {
    throw InputError(
        "plan: give the approximate hand-eye: --hand-eye V1,... or --from-result "
        "result.json");
  }
  if (!(o.radius_mm > 0 && o.radius_mm < 1000)) {
    throw InputError("--radius: expected a radius in mm (0 to 1000)");
  }
  PlanCell cell;
  const std::vector<double> c = ParseNumbers("--sphere", o.sphere, 3, "X,Y,Z");
  cell.sphere_center = Eigen::Vector3d(c[0], c[1], c[2]) * to_mm;
  cell.sphere_radius_mm = o.radius_mm;
  cell.start = Pose("--start", o.start, *convention, to_mm);
  if (!o.hand_eye.empty()) {
    cell.flange_from_sensor = Pose("--hand-eye", o.hand_eye, *convention, to_mm);
  } else {
    const ResultHandEye he = ReadResultHandEye(ReadJsonFile(o.from_result), o.from_result);
    if (he.profile_axes && *he.profile_axes != std::array<int, 2>{1, 2}) {
      throw InputError(o.from_result +
                       ": profile_axes: plan models a sensor whose profiles are its y, z "
                       "(laser plane x = 0); give --hand-eye in those axes");
    }
    cell.flange_from_sensor = he.flange_from_sensor;
  }
  PlanOptions po;
  po.samples = o.samples;
  po.max_tilt_deg = o.max_tilt_deg;
  po.fov_width_mm = o.fov_width_mm;
  po.seed = o.seed;
  if (!o.depth.empty()) {
    const std::vector<double> d = ParseNumbers("--depth", o.depth, 2, "MIN,MAX in mm");
    po.depth = std::array<double, 2>{d[0], d[1]};
  }
  if (!o.box.empty()) {
    const std::vector<double> b = ParseNumbers("--box", o.box, 6, "X0,Y0,Z0,X1,Y1,Z1");
    po.box = Eigen::AlignedBox3d(Eigen::Vector3d(b[0], b[1], b[2]) * to_mm,
                                 Eigen::Vector3d(b[3], b[4], b[5]) * to_mm);
    if (po.box->isEmpty()) throw InputError("--box: expected X0 <= X1, Y0 <= Y1, Z0 <= Z1");
  }
  std::string error;
  if (!po.IsValid(&error)) throw InputError("--" + error);
  {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) {
      throw InputError("--out: '" + o.out + "' is a file; expected a folder");
    }
    if (fs::exists(fs::path(o.out) / "session.json", ec)) {
      throw InputError("--out: '" + o.out +
                       "' holds a session (session.json); spherecal never writes into its input");
    }
    const fs::path parent = fs::absolute(o.out, ec).parent_path();
    if (!fs::is_directory(parent, ec)) {
      throw InputError("--out: folder '" + parent.string() + "' does not exist");
    }
  }
  const Plan plan = MakePlan(cell, po);

  // plan.json, poses as session.json's samples[].pose (the convention, the units).
  nlohmann::json poses = nlohmann::json::array();
  for (size_t i = 0; i < plan.poses.size(); ++i) {
    poses.push_back({{"id", plan.poses[i].id},
                     {"group", plan.poses[i].group},
                     {"pose", ValuesFromPose(*convention, plan.poses[i].base_from_flange, to_mm)},
                     {"r_over_R", plan.r_over_R[i]}});
  }
  const std::vector<ProgramFile> program = WriteProgram(*format, plan.poses, "spherecal_plan");
  nlohmann::json files = nlohmann::json::array();
  for (const ProgramFile& f : program) files.push_back(f.name);
  const nlohmann::json json = {
      {"format", "spherecal-plan/1"},
      {"pose_convention", PoseConventionName(*convention)},
      {"units", o.units},
      {"poses", poses},
      {"predicted_std", StdJson(plan.predicted_std, 1.0 / to_mm)},
      {"paper_plan_std", StdJson(plan.paper_plan_std, 1.0 / to_mm)},
      {"program", {{"format", ProgramFormatName(*format)}, {"files", files}}},
  };
  std::error_code ec;
  const bool created = !fs::exists(o.out, ec);
  fs::create_directories(o.out, ec);
  if (ec) throw InputError("--out: cannot create '" + o.out + "': " + ec.message());
  OutputSet outputs;
  outputs.Add(fs::path(o.out) / "plan.json", json.dump(2) + "\n");
  for (const ProgramFile& f : program) outputs.Add(fs::path(o.out) / f.name, f.text);
  try {
    outputs.Commit();
  } catch (...) {
    if (created) fs::remove(o.out, ec);  // Only if still empty.
    throw;
  }
  int groups = 0;
  std::string last;
  for (const PlannedPose& p : plan.poses) {
    if (p.group != last && p.group.size() == 1) ++groups;
    last = p.group;
  }
  out << "plan: " << plan.poses.size() << " poses (" << groups
      << " translation groups, the rest single poses at other orientations) from "
      << plan.feasible_candidates << " candidates the sensor sees\n";
  out << "predicted 1 sigma:     " << StdText(plan.predicted_std) << "\n";
  out << "the paper's plan (" << plan.poses.size() << " poses): " << StdText(plan.paper_plan_std)
      << "\n";
  out << "wrote " << (fs::path(o.out) / "plan.json").string();
  for (const ProgramFile& f : program) out << ", " << (fs::path(o.out) / f.name).string();
  out << "\ncheck reach, collisions and the robot configuration at reduced speed before running "
         "it\n";
  return kExitOk;
}

}  // namespace spherecal
