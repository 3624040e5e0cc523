// The cost functions' Jacobians (automatic differentiation) against central differences, at
// random points of a realistic cell, and their residuals against values computed by hand.
#include "core/cost_functions.h"

#include <memory>
#include <random>
#include <vector>

#include <ceres/dynamic_numeric_diff_cost_function.h>
#include <ceres/numeric_diff_cost_function.h>
#include <gtest/gtest.h>

namespace spherecal {
namespace {

// Evaluates `f` at `blocks` (sizes `sizes`) and returns the residuals and the Jacobians, each
// block's row-major.
void Evaluate(const ceres::CostFunction& f, const std::vector<std::vector<double>>& blocks,
              std::vector<double>* residuals, std::vector<std::vector<double>>* jacobians) {
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  residuals->assign(f.num_residuals(), 0.0);
  jacobians->clear();
  std::vector<double*> jac;
  for (size_t k = 0; k < blocks.size(); ++k) {
    jacobians->emplace_back(f.num_residuals() * blocks[k].size(), 0.0);
  }
  for (auto& j : *jacobians) jac.push_back(j.data());
  ASSERT_TRUE(f.Evaluate(params.data(), residuals->data(), jac.data()));
}

// The largest difference between the two cost functions' Jacobians, relative to the largest
// entry.
double JacobianMismatch(const ceres::CostFunction& a, const ceres::CostFunction& b,
                        const std::vector<std::vector<double>>& blocks) {
  std::vector<double> ra, rb;
  std::vector<std::vector<double>> ja, jb;
  Evaluate(a, blocks, &ra, &ja);
  Evaluate(b, blocks, &rb, &jb);
  double diff = 0.0, scale = 1e-12;
  for (size_t k = 0; k < ja.size(); ++k) {
    for (size_t e = 0; e < ja[k].size(); ++e) {
      diff = std::max(diff, std::abs(ja[k][e] - jb[k][e]));
      scale = std::max(scale, std::abs(ja[k][e]));
    }
  }
  for (size_t e = 0; e < ra.size(); ++e) EXPECT_NEAR(ra[e], rb[e], 1e-9 * (1 + std::abs(ra[e])));
  return diff / scale;
}

Eigen::Isometry3d RandomPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(0.8, Eigen::Vector3d(u(*rng), u(*rng), 1).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(800 * u(*rng), 500 * u(*rng), 600 + 200 * u(*rng));
  return t;
}

TEST(CostFunctionsTest, EivCenterCostJacobiansMatchCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    CenterObservation o;
    o.base_from_flange = RandomPose(&rng);
    o.circle_center = Eigen::Vector3d(0.0, 20 * u(rng), 300 + 20 * u(rng));
    o.circle_radius = 34.75 * (0.5 + 0.45 * std::abs(u(rng)));
    o.side = trial % 2 ? 1 : -1;
    o.normal_axis = 0;
    const Eigen::Matrix3d r0 =
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    Eigen::Matrix3d l = Eigen::Matrix3d::Identity() * 5.0;
    l(0, 1) = 0.7;
    l(1, 2) = -0.4;
    const Eigen::Vector3d d(30 * u(rng), 40 * u(rng), 10 * u(rng));
    std::unique_ptr<ceres::CostFunction> autodiff(EivCenterCost::Create(o, r0, l, d));
    ceres::NumericDiffCostFunction<EivCenterCost, ceres::CENTRAL, 3, 3, 3, 3, 1, 12> numeric(
        new EivCenterCost(o, r0, l, d));
    std::vector<double> group(12);
    for (double& g : group) g = 0.05 * u(rng);
    const std::vector<std::vector<double>> blocks = {{1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)},
                                                     {100 * u(rng), 50 * u(rng), 80 + 10 * u(rng)},
                                                     {900 * u(rng), 300 * u(rng), 500 * u(rng)},
                                                     {34.75},
                                                     group};
    EXPECT_LT(JacobianMismatch(*autodiff, numeric, blocks), 1e-6) << "trial " << trial;
  }
}

// By hand: at w = 0, R0 = I, no robot error, L = I: r = R_m (p + T_t) + T_m - c.
TEST(CostFunctionsTest, EivCenterCostResidualByHand) {
  CenterObservation o;
  o.base_from_flange.translation() = Eigen::Vector3d(10, 20, 30);
  o.circle_center = Eigen::Vector3d(0, 1, 2);
  o.circle_radius = 3.0;
  o.side = 1;
  o.normal_axis = 0;
  std::unique_ptr<ceres::CostFunction> f(EivCenterCost::Create(
      o, Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()));
  std::vector<double> r;
  std::vector<std::vector<double>> j;
  Evaluate(*f, {{0, 0, 0}, {1, 1, 1}, {15, 22, 33}, {5.0}, std::vector<double>(12, 0.0)}, &r, &j);
  // p = (4, 1, 2) (PlaneDepth(5, 3) = 4); x = p + (1, 1, 1) + (10, 20, 30) - (15, 22, 33).
  EXPECT_DOUBLE_EQ(r[0], 0.0);
  EXPECT_DOUBLE_EQ(r[1], 0.0);
  EXPECT_DOUBLE_EQ(r[2], 0.0);
  // dr/dR along the normal: R / h = 5 / 4.
  EXPECT_DOUBLE_EQ(j[3][0], 1.25);
}

TEST(CostFunctionsTest, PointCostAndPriorJacobiansMatchCentralDifferences) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d pose = RandomPose(&rng);
    const Eigen::Vector3d q(0.0, 30 * u(rng), 300 + 20 * u(rng));
    std::unique_ptr<ceres::CostFunction> autodiff(PointCost::Create(pose, q));
    ceres::NumericDiffCostFunction<PointCost, ceres::CENTRAL, 1, 3, 3, 3, 1> numeric(
        new PointCost(pose, q));
    const std::vector<std::vector<double>> blocks = {{1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)},
                                                     {100 * u(rng), 50 * u(rng), 80 + 10 * u(rng)},
                                                     {900 * u(rng), 300 * u(rng), 500 * u(rng)},
                                                     {34.75}};
    EXPECT_LT(JacobianMismatch(*autodiff, numeric, blocks), 1e-6) << "trial " << trial;
  }
  std::unique_ptr<ceres::CostFunction> prior(GroupErrorPrior::Create(0.1, 0.002));
  ceres::NumericDiffCostFunction<GroupErrorPrior, ceres::CENTRAL, 12, 12> numeric(
      new GroupErrorPrior(0.1, 0.002));
  std::vector<double> group(12);
  for (double& g : group) g = 0.05 * u(rng);
  EXPECT_LT(JacobianMismatch(*prior, numeric, {group}), 1e-6);
  std::vector<double> r;
  std::vector<std::vector<double>> j;
  Evaluate(*prior, {group}, &r, &j);
  EXPECT_DOUBLE_EQ(r[0], group[0] / 0.1);
  EXPECT_DOUBLE_EQ(r[5], group[5] / 0.002);
}

TEST(CostFunctionsTest, SphereDistanceCostJacobianMatchesCentralDifferencesAndItsValueByHand) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3d> x;
    for (int k = 0; k < 5; ++k) {
      x.emplace_back(1250 + 40 * u(rng), -12 + 40 * u(rng), 600 + 40 * u(rng));
    }
    std::unique_ptr<ceres::CostFunction> autodiff(SphereDistanceCost::Create(x));
    ceres::DynamicNumericDiffCostFunction<SphereDistanceCost, ceres::CENTRAL> numeric(
        new SphereDistanceCost(x));
    numeric.AddParameterBlock(4);
    numeric.SetNumResiduals(5);
    const std::vector<std::vector<double>> blocks = {
        {1253.6 + u(rng), -12.5 + u(rng), 599.7 + u(rng), 34.75 + u(rng)}};
    EXPECT_LT(JacobianMismatch(*autodiff, numeric, blocks), 1e-6) << "trial " << trial;
  }
  // (3, 4, 12) from the origin is 13 mm away: 3 mm outside a sphere of 10 mm; d e / d c is
  // minus the unit vector to the point, d e / d R is -1. (0, 0, 4) is 6 mm inside.
  std::unique_ptr<ceres::CostFunction> f(SphereDistanceCost::Create({{3, 4, 12}, {0, 0, 4}}));
  std::vector<double> r;
  std::vector<std::vector<double>> j;
  Evaluate(*f, {{0, 0, 0, 10}}, &r, &j);
  EXPECT_NEAR(r[0], 3.0, 1e-12);
  EXPECT_NEAR(r[1], -6.0, 1e-12);
  EXPECT_NEAR(j[0][0], -3.0 / 13, 1e-12);
  EXPECT_NEAR(j[0][2], -12.0 / 13, 1e-12);
  EXPECT_DOUBLE_EQ(j[0][3], -1.0);
  EXPECT_NEAR(j[0][4 + 2], -1.0, 1e-12);
}

TEST(CostFunctionsTest, ReferencePriorJacobianAndResidualByHand) {
  Eigen::Matrix<double, 9, 9> l = Eigen::Matrix<double, 9, 9>::Identity() * 2.0;
  l(0, 3) = 0.5;  // Off-diagonal terms couple rotation, translation and centre.
  l(4, 7) = -0.25;
  const Eigen::Vector3d t_ref(2.0, -1.0, 107.0);
  const Eigen::Vector3d c_ref(1250.0, -12.0, 600.0);
  std::unique_ptr<ceres::CostFunction> prior(ReferencePriorCost::Create(t_ref, c_ref, l));
  ceres::NumericDiffCostFunction<ReferencePriorCost, ceres::CENTRAL, 9, 3, 3, 3> numeric(
      new ReferencePriorCost(t_ref, c_ref, l));
  const std::vector<std::vector<double>> blocks = {
      {1e-3, -2e-3, 5e-4}, {2.5, -1.0, 106.0}, {1250.5, -11.5, 601.0}};
  EXPECT_LT(JacobianMismatch(*prior, numeric, blocks), 1e-6);
  std::vector<double> r;
  std::vector<std::vector<double>> j;
  Evaluate(*prior, blocks, &r, &j);
  EXPECT_DOUBLE_EQ(r[0], 2.0 * 1e-3 + 0.5 * 0.5);  // 2 w_x + 0.5 (t_x - 2).
  EXPECT_DOUBLE_EQ(r[4], -0.125);                  // 2 (t_y + 1) - 0.25 (c_y + 12).
  EXPECT_DOUBLE_EQ(r[5], 2.0 * (106.0 - 107.0));
  EXPECT_DOUBLE_EQ(r[6], 2.0 * 0.5);
  EXPECT_DOUBLE_EQ(j[1][0 * 3 + 0], 0.5);  // d r_0 / d t_x.
  EXPECT_DOUBLE_EQ(j[2][8 * 3 + 2], 2.0);  // d r_8 / d c_z.
}

}  // namespace
}  // namespace spherecal
