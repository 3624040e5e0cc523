#include "core/refine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace spherecal {
namespace {

// Counts a Ceres solve's iterations and stops it when another thread sets the flag (either
// may be null).
class CancelCallback : public ceres::IterationCallback {
 public:
  CancelCallback(const std::atomic<bool>* flag, std::atomic<int>* iterations)
      : flag_(flag), iterations_(iterations) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (iterations_ != nullptr) ++*iterations_;
    return flag_ != nullptr && flag_->load() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* flag_;
  std::atomic<int>* iterations_;
};

// A solve that failed, or stopped at its iteration cap while still moving, is no solution: its
// covariance and residuals would describe a point that is not a minimum. The tolerances are
// strict (1e-12 and below), so a solve that reaches the cap with the cost changing by less
// than 1e-6 of itself per iteration (over the last three) is accepted.
void ThrowUnlessConverged(const ceres::Solver::Summary& summary, const std::string& what,
                          int max_iterations) {
  if (!summary.IsSolutionUsable()) {
    throw CalibrationError(what + " failed: " + summary.message);
  }
  if (summary.termination_type != ceres::NO_CONVERGENCE) return;
  double change = 0.0;
  const auto& it = summary.iterations;
  for (size_t k = it.size() > 3 ? it.size() - 3 : 0; k < it.size(); ++k) {
    if (it[k].cost > 0) change = std::max(change, std::abs(it[k].cost_change) / it[k].cost);
  }
  if (it.size() <= 1) change = 1.0;  // Not a single step taken.
  if (change < 1e-6) return;
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2g%%", 100.0 * change);
  throw CalibrationError(what + " did not converge within " + std::to_string(max_iterations) +
                         (max_iterations == 1 ? " iteration" : " iterations") +
                         " (the cost still changed by " + buffer +
                         " per iteration); raise --max-iterations, or check the poses' "
                         "convention and the sphere radius");
}

}  // namespace

bool RefineOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(max_iterations >= 1 && max_iterations <= 100000)) {
    return fail("max_iterations: expected 1 to 100000");
  }
  if (!(function_tolerance > 0 && function_tolerance < 1)) {
    return fail("function_tolerance: expected (0, 1)");
  }
  if (!(parameter_tolerance > 0 && parameter_tolerance < 1)) {
    return fail("parameter_tolerance: expected (0, 1)");
  }
  if (!(gradient_tolerance > 0 && gradient_tolerance < 1)) {
    return fail("gradient_tolerance: expected (0, 1)");
  }
  return true;
}

ceres::LossFunction* MakeLoss(RobustLoss loss, double scale) {
  if (!(scale > 0)) return nullptr;
  switch (loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

ceres::Problem::Options ProblemSharingLosses() {
  ceres::Problem::Options o;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

void ThrowIfCancelled(const std::atomic<bool>* flag) {
  if (flag != nullptr && flag->load()) throw SolveCancelled();
}

ceres::Solver::Summary Refine(ceres::Problem* problem, ceres::LinearSolverType linear_solver,
                              const RefineOptions& options, const std::string& what) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = linear_solver;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.num_threads = 1;
  CancelCallback cancel(options.cancel, options.iterations);
  solver_options.callbacks.push_back(&cancel);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, problem, &summary);
  ThrowIfCancelled(options.cancel);
  ThrowUnlessConverged(summary, what, options.max_iterations);
  return summary;
}

}  // namespace spherecal
