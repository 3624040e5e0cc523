#include "app/calibration_flags.h"

#include <algorithm>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/cli_common.h"
#include "core/error.h"
#include "core/methods.h"
#include "core/review_io.h"

namespace spherecal {

namespace {

// " eiv huber, joint cauchy": each method's default of `what` ("loss", "scale" or
// "iterations"), from core/methods.h, for the help texts.
std::string MethodDefaults(const std::string& what) {
  std::string out;
  for (const MethodInfo& m : Methods()) {
    if (!m.default_loss) continue;
    char value[32];
    if (what == "loss") {
      std::snprintf(value, sizeof(value), "%s", RobustLossName(*m.default_loss));
    } else if (what == "scale") {
      std::snprintf(value, sizeof(value), "%g", m.default_loss_scale_sigma);
    } else {
      std::snprintf(value, sizeof(value), "%d", m.default_max_iterations);
    }
    out += (out.empty() ? " " : ", ") + m.name + " " + value;
  }
  return out;
}

RobustLoss RobustLossFlag(const std::string& name) {
  const std::optional<RobustLoss> loss = ParseRobustLoss(name);
  if (!loss) {
    throw InputError("--robust-loss: '" + name + "' is unknown; expected " + kRobustLossNames);
  }
  return *loss;
}

}  // namespace

bool CalibrationFlags::Empty() const {
  return method.empty() && window.empty() && !estimate_radius && robot_accuracy.empty() &&
         robust_loss.empty() && robust_scale == 0.0 && max_iterations == 0 && reject.empty() &&
         sides.empty() && target.empty() && review.empty();
}

void AddCalibrationOptions(CLI::App* app, CalibrationFlags* f) {
  const CalibrationOptions defaults;
  app->add_option("--method", f->method,
                  MethodNames() + " (default " + MethodName(defaults.method) + ")");
  app->add_option("--window", f->window,
                  "Hard r/R window: LO,HI, paper (0.6,0.92) or none (default none)");
  app->add_flag("--estimate-radius", f->estimate_radius, "Estimate the sphere radius too");
  app->add_option("--robot-accuracy", f->robot_accuracy,
                  "Robot pose error prior MM,DEG (default 0.05,0.01)");
  app->add_option(
      "--robust-loss", f->robust_loss,
      "huber, cauchy or none (default: the method's own:" + MethodDefaults("loss") + ")");
  app->add_option(
      "--robust-scale", f->robust_scale,
      "Where the robust loss starts, in sigmas (default:" + MethodDefaults("scale") + ")");
  app->add_option("--max-iterations", f->max_iterations,
                  "Solver iterations per pass before the solve counts as not converged "
                  "(exit 3); 0: the method's own (" +
                      MethodDefaults("iterations").substr(1) + ")")
      ->capture_default_str();
  app->add_option("--reject", f->reject, "Reject these sample ids: ID,ID,...");
  app->add_option("--side", f->sides,
                  "Set samples' sides (never changed by the search): ID=+,ID=-,...");
  app->add_option("--target", f->target,
                  "1 sigma target MM,DEG: the verdict fails above it (default none: "
                  "above 1 mm or 0.2 deg it warns)");
  CLI::Option* review = app->add_option(
      "--review", f->review,
      "Use the decisions of a review.json saved by `spherecal gui` (window, method, loss, "
      "robot accuracy, rejections)");
  for (const char* other : {"--method", "--window", "--estimate-radius", "--robot-accuracy",
                            "--robust-loss", "--robust-scale", "--reject"}) {
    review->excludes(other);
  }
}

namespace {

// The flags that need no session, applied to *o (parsed; InputError naming the flag).
void ApplyValueFlags(const CalibrationFlags& f, CalibrationOptions* o) {
  if (!f.method.empty()) o->method = ParseMethod(f.method, "--method");
  if (!f.window.empty()) o->window = ParseWindowSpec(f.window);
  if (f.estimate_radius) o->estimate_radius = true;
  if (!f.robot_accuracy.empty()) {
    std::tie(o->robot_accuracy_mm, o->robot_accuracy_deg) =
        ParseMmDeg("--robot-accuracy", f.robot_accuracy, false, "0.05,0.01");
  }
  if (!f.robust_loss.empty()) o->robust_loss = RobustLossFlag(f.robust_loss);
  if (f.robust_scale != 0.0) o->robust_scale_sigma = f.robust_scale;
  if (f.max_iterations != 0) o->max_iterations = f.max_iterations;
  if (!f.target.empty()) {
    std::tie(o->target_mm, o->target_deg) = ParseMmDeg("--target", f.target, true, "0.5,0.1");
  }
}

}  // namespace

void CheckCalibrationFlags(const CalibrationFlags& f) {
  CalibrationOptions o;
  ApplyValueFlags(f, &o);
  std::string error;
  if (!o.IsValid(&error)) throw InputError("--" + error);
}

CalibrationOptions ApplyCalibrationFlags(const CalibrationFlags& f, const Session& session,
                                         CalibrationOptions o) {
  CheckCalibrationFlags(f);
  std::string error;
  if (!f.review.empty()) {
    o = ReviewOptions(f.review, session, o);
    if (!o.IsValid(&error)) throw InputError(f.review + ": " + error);
  }
  ApplyValueFlags(f, &o);
  for (const std::string& id : ParseRejected(f.reject, session)) o.operator_rejected.insert(id);
  for (const auto& [id, side] : ParseSides(f.sides, session)) o.side_overrides[id] = side;
  // Flags that do not go together (e.g. --estimate-radius with a review.json's paper method).
  if (!o.IsValid(&error)) throw InputError("--" + error);
  return o;
}

}  // namespace spherecal
