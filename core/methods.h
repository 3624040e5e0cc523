// The solver methods and what each has: one table, read by the options' validation and the solve
// dispatch (calibration.cc), the verdict, the CLI help and the window's Solve panel. Adding a
// method is a row here and its case in Solve().
#ifndef SPHERECAL_CORE_METHODS_H_
#define SPHERECAL_CORE_METHODS_H_

#include <optional>
#include <string>
#include <vector>

namespace spherecal {

enum class Method {
  kEiv,         // Errors-in-variables on the sphere centres (the default; README).
  kPaper,       // The paper's two-stage method (METHOD.md sections 2-4).
  kJoint,       // Point-level joint fit (METHOD.md section 6).
  kClosedForm,  // Linear closed form, no refinement (METHOD.md section 7).
};

// The robust loss of a refining solve (Ceres' loss functions).
enum class RobustLoss {
  kNone,    // Plain least squares.
  kHuber,   // Quadratic, then linear beyond the scale.
  kCauchy,  // Logarithmic beyond the scale.
};

// "none", "huber", "cauchy": as in --robust-loss, review.json and result.json.
const char* RobustLossName(RobustLoss loss);
// The loss called `name`, or nullopt.
std::optional<RobustLoss> ParseRobustLoss(const std::string& name);
// "huber, cauchy or none": the names for a message or a help text.
inline constexpr const char* kRobustLossNames = "huber, cauchy or none";

struct MethodInfo {
  Method method;
  std::string name;   // As in --method, result.json and review.json: "eiv".
  std::string label;  // For people: "eiv (errors in variables, default)".
  // The robust loss when none is given; none for the linear methods, which have no loss.
  std::optional<RobustLoss> default_loss;
  // Where that loss starts to down-weight, in sigmas of the method's residual; 0 without one.
  double default_loss_scale_sigma = 0.0;
  int default_max_iterations = 0;         // Solver iterations per pass; 0 for the linear methods.
  bool calibrated_sigma = false;          // Its 1 sigma includes the robot's error.
  bool uses_robot_accuracy = false;       // The robot accuracy prior enters its solve.
  bool can_estimate_radius = false;       // It can estimate the sphere radius too.
  bool needs_translation_groups = false;  // Needs 2+ samples at one flange orientation.
  // Runs as published: no robust start, no outliers set aside, no radius diagnostic (the
  // paper's method, kept so its results can be compared with the paper's).
  bool as_published = false;
};

// Every method, the default first. The defaults are read from the methods' own options
// (EivOptions, PointFitOptions), so they are stated once.
const std::vector<MethodInfo>& Methods();

// The method called `name`, or nullptr.
const MethodInfo* FindMethod(const std::string& name);

// The method's row; `method` is always in the table.
const MethodInfo& InfoOf(Method method);

// The method's name, as in --method and the files: "eiv".
inline const std::string& MethodName(Method method) { return InfoOf(method).name; }

// The method called `name`; otherwise throws InputError "<field>: '<name>' is unknown; expected
// eiv, paper, joint or closed_form" (field: "--method", "review.json: method").
Method ParseMethod(const std::string& name, const std::string& field);

// "eiv, paper, joint or closed_form": the names for a message or a help text.
std::string MethodNames();

}  // namespace spherecal

#endif  // SPHERECAL_CORE_METHODS_H_
