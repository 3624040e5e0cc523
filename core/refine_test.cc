// The shared refinement routine on problems whose minimum is known by hand.
#include "core/refine.h"

#include <atomic>
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"

namespace spherecal {
namespace {

// Rosenbrock's valley as two residuals: r = (10 (y - x^2), 1 - x), minimum at (1, 1).
struct Rosenbrock {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(10.0) * (p[1] - p[0] * p[0]);
    r[1] = T(1.0) - p[0];
    return true;
  }
};

std::unique_ptr<ceres::Problem> Valley(double* p) {
  auto problem = std::make_unique<ceres::Problem>();
  problem->AddResidualBlock(new ceres::AutoDiffCostFunction<Rosenbrock, 2, 2>(new Rosenbrock),
                            nullptr, p);
  return problem;
}

TEST(RefineTest, ConvergesToTheMinimumAndCountsItsIterations) {
  double p[2] = {-1.2, 1.0};
  std::atomic<int> iterations{0};
  RefineOptions o;
  o.iterations = &iterations;
  const auto problem = Valley(p);
  const ceres::Solver::Summary s = Refine(problem.get(), ceres::DENSE_QR, o, "the valley");
  EXPECT_NEAR(p[0], 1.0, 1e-8);
  EXPECT_NEAR(p[1], 1.0, 1e-8);
  EXPECT_LT(s.final_cost, 1e-20);
  // The callback counts every iteration Ceres reports (including its iteration 0).
  EXPECT_EQ(iterations.load(), static_cast<int>(s.iterations.size()));
  EXPECT_GT(iterations.load(), 2);
}

TEST(RefineTest, AStopAtTheCapWhileStillMovingIsNoSolution) {
  double p[2] = {-1.2, 1.0};
  RefineOptions o;
  o.max_iterations = 1;
  const auto problem = Valley(p);
  try {
    Refine(problem.get(), ceres::DENSE_QR, o, "the valley");
    FAIL() << "a solve stopped after 1 of ~20 iterations was accepted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("the valley did not converge within 1 iteration "),
              std::string::npos)
        << e.what();
  }
}

TEST(RefineTest, ACancelledSolveThrowsSolveCancelled) {
  double p[2] = {-1.2, 1.0};
  std::atomic<bool> cancel{true};
  RefineOptions o;
  o.cancel = &cancel;
  const auto problem = Valley(p);
  EXPECT_THROW(Refine(problem.get(), ceres::DENSE_QR, o, "the valley"), SolveCancelled);
}

TEST(RefineTest, OptionsNameTheBadField) {
  EXPECT_TRUE(RefineOptions().IsValid(nullptr));
  struct Case {
    RefineOptions o;
    const char* field;
  };
  RefineOptions iterations, function, parameter, gradient;
  iterations.max_iterations = 0;
  function.function_tolerance = 0.0;
  parameter.parameter_tolerance = std::nan("");
  gradient.gradient_tolerance = 2.0;
  for (const Case& c :
       {Case{iterations, "max_iterations"}, Case{function, "function_tolerance"},
        Case{parameter, "parameter_tolerance"}, Case{gradient, "gradient_tolerance"}}) {
    std::string error;
    EXPECT_FALSE(c.o.IsValid(&error)) << c.field;
    EXPECT_EQ(error.rfind(c.field, 0), 0u) << error;
  }
}

}  // namespace
}  // namespace spherecal
