#include "core/methods.h"

#include "core/error.h"
#include "core/hand_eye.h"

namespace spherecal {

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "none";
}

std::optional<RobustLoss> ParseRobustLoss(const std::string& name) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    if (name == RobustLossName(l)) return l;
  }
  return std::nullopt;
}

const std::vector<MethodInfo>& Methods() {
  static const std::vector<MethodInfo> methods = [] {
    const EivOptions eiv;
    const PointFitOptions joint;
    std::vector<MethodInfo> m(4);
    m[0].method = Method::kEiv;
    m[0].name = "eiv";
    m[0].label = "eiv (errors in variables, default)";
    m[0].default_loss = eiv.loss;
    m[0].default_loss_scale_sigma = eiv.loss_scale;
    m[0].default_max_iterations = eiv.refine.max_iterations;
    m[0].calibrated_sigma = true;
    m[0].uses_robot_accuracy = true;
    m[0].can_estimate_radius = true;
    m[1].method = Method::kPaper;
    m[1].name = "paper";
    m[1].label = "paper (two-stage)";
    m[1].needs_translation_groups = true;
    m[1].as_published = true;
    m[2].method = Method::kJoint;
    m[2].name = "joint";
    m[2].label = "joint (point-level fit)";
    m[2].default_loss = joint.loss;
    m[2].default_loss_scale_sigma = joint.loss_scale_mm / joint.point_sigma_mm;
    m[2].default_max_iterations = joint.refine.max_iterations;
    m[2].can_estimate_radius = true;
    m[3].method = Method::kClosedForm;
    m[3].name = "closed_form";
    m[3].label = "closed_form (no refinement)";
    return m;
  }();
  return methods;
}

const MethodInfo* FindMethod(const std::string& name) {
  for (const MethodInfo& m : Methods()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const MethodInfo& InfoOf(Method method) {
  for (const MethodInfo& m : Methods()) {
    if (m.method == method) return m;
  }
  return Methods().front();  // Unreachable: every Method has a row.
}

Method ParseMethod(const std::string& name, const std::string& field) {
  const MethodInfo* m = FindMethod(name);
  if (m == nullptr) {
    throw InputError(field + ": '" + name + "' is unknown; expected " + MethodNames());
  }
  return m->method;
}

std::string MethodNames() {
  std::string out;
  const auto& all = Methods();
  for (size_t k = 0; k < all.size(); ++k) {
    out += (k == 0 ? "" : k + 1 == all.size() ? " or " : ", ") + all[k].name;
  }
  return out;
}

}  // namespace spherecal
