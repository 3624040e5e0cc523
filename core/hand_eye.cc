#include "core/hand_eye.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "core/cost_functions.h"
#include "core/error.h"
#include "core/refine.h"

namespace spherecal {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Nearest rotation to a 3x3 matrix (SVD, det forced to +1).
Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// Sphere centre in the sensor frame as a function of R (templated for the radius estimate):
// circle centre + s * PlaneDepth(R, r) e_n.
template <typename T>
Eigen::Matrix<T, 3, 1> SensorCenterT(const CenterObservation& o, const T& radius) {
  Eigen::Matrix<T, 3, 1> p = o.circle_center.cast<T>();
  p[o.normal_axis] += T(static_cast<double>(o.side)) * PlaneDepth(radius, T(o.circle_radius));
  return p;
}

// Covariance of the sphere centre in the sensor frame from the arc fit's (u, v, r) covariance,
// through p = (s sqrt(R^2 - r^2), u, v): dp_n/dr = -s r / h. Near r = R the derivative is
// bounded by using h >= sqrt(2 R sigma_r), the second-order size of the p_n error there.
Eigen::Matrix3d SensorCenterCovariance(const CenterObservation& o, double radius) {
  const double sigma_r = std::sqrt(std::max(o.circle_covariance(2, 2), 1e-12));
  const double h = std::max(PlaneDepth(radius, o.circle_radius), std::sqrt(2.0 * radius * sigma_r));
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();  // Rows: sensor axes; columns: u, v, r.
  int col = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (axis == o.normal_axis) continue;
    g(axis, col++) = 1.0;
  }
  g(o.normal_axis, 2) = -o.side * o.circle_radius / h;
  return g * o.circle_covariance * g.transpose();
}

}  // namespace

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d CenterObservation::SensorCenter(double sphere_radius) const {
  return SensorCenterT<double>(*this, sphere_radius);
}

Eigen::Matrix3d CenterObservation::SensorCenterCovariance(double sphere_radius) const {
  return spherecal::SensorCenterCovariance(*this, sphere_radius);
}

namespace {

// Davenport's symmetric 4x4 matrix K of S = sum b_k a_k^T: for a unit quaternion q,
// q^T K q = sum b_k^T R(q) a_k.
Eigen::Matrix4d DavenportMatrix(const Eigen::Matrix3d& s) {
  const double sxx = s(0, 0), sxy = s(0, 1), sxz = s(0, 2);
  const double syx = s(1, 0), syy = s(1, 1), syz = s(1, 2);
  const double szx = s(2, 0), szy = s(2, 1), szz = s(2, 2);
  Eigen::Matrix4d k;
  k << sxx + syy + szz, szy - syz, sxz - szx, syx - sxy,  //
      szy - syz, sxx - syy - szz, sxy + syx, sxz + szx,   //
      sxz - szx, sxy + syx, -sxx + syy - szz, syz + szy,  //
      syx - sxy, sxz + szx, syz + szy, -sxx - syy + szz;
  return k;
}

}  // namespace

double DavenportMaxEigenvalue(const Eigen::Matrix3d& s) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(DavenportMatrix(s), Eigen::EigenvaluesOnly)
      .eigenvalues()[3];
}

Eigen::Matrix3d HornRotation(const std::vector<Eigen::Vector3d>& a,
                             const std::vector<Eigen::Vector3d>& b, bool* mirror_better) {
  // S = sum b a^T; the optimal unit quaternion is the eigenvector of the largest eigenvalue of
  // Davenport's matrix K(S).
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < a.size(); ++k) s += b[k] * a[k].transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(DavenportMatrix(s));
  const Eigen::Vector4d q = eig.eigenvectors().col(3);
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  if (mirror_better) {
    // Compare the proper fit with the best orthogonal matrix of either determinant.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d o = svd.matrixU() * svd.matrixV().transpose();
    double cost_proper = 0.0, cost_best = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
      cost_proper += (r * a[i] - b[i]).squaredNorm();
      cost_best += (o * a[i] - b[i]).squaredNorm();
    }
    *mirror_better = o.determinant() < 0 && cost_best < 0.25 * cost_proper;
  }
  return r;
}

void SolveTranslationAndCenter(const std::vector<CenterObservation>& obs,
                               const std::vector<double>& weights, double sphere_radius,
                               HandEyeSolution* solution) {
  const Eigen::Matrix3d rt = solution->flange_from_sensor.linear();
  int rows = 0;
  for (double w : weights) rows += w > 0 ? 3 : 0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, 6);
  Eigen::VectorXd b(rows);
  int row = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    const double sw = std::sqrt(weights[i]);
    const Eigen::Matrix3d& rm = obs[i].base_from_flange.linear();
    a.block<3, 3>(row, 0) = sw * rm;
    a.block<3, 3>(row, 3) = -sw * Eigen::Matrix3d::Identity();
    b.segment<3>(row) = -sw * (rm * rt * obs[i].SensorCenter(sphere_radius) +
                               obs[i].base_from_flange.translation());
    row += 3;
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues();
  solution->condition_number = sv.size() == 6 && sv[5] > 0 ? sv[0] / sv[5] : INFINITY;
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  solution->flange_from_sensor.translation() = x.head<3>();
  solution->sphere_center = x.tail<3>();
  solution->sphere_radius = sphere_radius;
}

HandEyeSolution SolvePaper(const std::vector<CenterObservation>& obs,
                           const std::vector<double>& weights, double sphere_radius) {
  std::map<int, std::vector<size_t>> groups;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (weights[i] > 0 && obs[i].group >= 0) groups[obs[i].group].push_back(i);
  }
  HandEyeSolution sol;
  sol.sphere_radius = sphere_radius;
  Eigen::Vector3d tt = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rt = Eigen::Matrix3d::Identity();
  // Iterate: rotation from the groups (carrying the drift term with the current estimates),
  // then translation and centre.
  for (int iteration = 0; iteration < 4; ++iteration) {
    std::vector<Eigen::Vector3d> as, bs;
    for (const auto& [g, members] : groups) {
      if (members.size() < 2) continue;
      const Eigen::Matrix3d& rbar = obs[members[0]].base_from_flange.linear();
      // R_t p_i - b_i is the same for every sample of the group, with
      // b_i = Rbar^T (-R_m,i T_t - T_m,i - (R_m,i - Rbar) R_t p_i).
      std::vector<Eigen::Vector3d> p, bi;
      Eigen::Vector3d pm = Eigen::Vector3d::Zero(), bm = Eigen::Vector3d::Zero();
      for (size_t i : members) {
        const Eigen::Matrix3d& rm = obs[i].base_from_flange.linear();
        const Eigen::Vector3d pi = obs[i].SensorCenter(sphere_radius);
        const Eigen::Vector3d drift =
            iteration == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d((rm - rbar) * rt * pi);
        const Eigen::Vector3d b =
            rbar.transpose() * (-rm * tt - obs[i].base_from_flange.translation() - drift);
        p.push_back(pi);
        bi.push_back(b);
        pm += pi;
        bm += b;
      }
      pm /= static_cast<double>(members.size());
      bm /= static_cast<double>(members.size());
      for (size_t k = 0; k < p.size(); ++k) {
        as.push_back(p[k] - pm);
        bs.push_back(bi[k] - bm);
      }
    }
    if (as.size() < 3) {
      throw CalibrationError(
          "paper method: no translation group with 2 or more usable samples; record at least "
          "two groups of pure translations (same flange orientation) across the sphere");
    }
    // The difference vectors must span two directions at least.
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& b : bs) scatter += b * b.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    if (eig.eigenvalues()[1] < 1e-6 * eig.eigenvalues()[2] || eig.eigenvalues()[2] <= 0) {
      throw CalibrationError(
          "paper method: every translation moves along one direction, so the rotation is "
          "undetermined; add a translation group that moves in another direction (>= 20 mm)");
    }
    bool mirrored = false;
    rt = HornRotation(as, bs, &mirrored);
    if (mirrored) {
      throw CalibrationError(
          "the sphere-centre signs (sides) give a mirrored frame (det R = -1): check the samples' "
          "side fields and the order of profile_axes");
    }
    sol.flange_from_sensor.linear() = rt;
    SolveTranslationAndCenter(obs, weights, sphere_radius, &sol);
    tt = sol.flange_from_sensor.translation();
    ++sol.iterations;
  }
  if (sol.condition_number > 1e3) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "the translation stage is ill-conditioned (condition number %.3g): add poses "
                  "rotated by >= 15 deg about two different axes",
                  sol.condition_number);
    sol.warnings.push_back(text);
  }
  return sol;
}

namespace {

// The closed form's linear system: rows R_m,i M p_i + R_m,i T_t - c = -T_m,i, unknowns
// (M row-major, T_t, c).
void ClosedFormSystem(const std::vector<CenterObservation>& obs, const std::vector<double>& weights,
                      double sphere_radius, Eigen::MatrixXd* a, Eigen::VectorXd* b) {
  int rows = 0;
  for (double w : weights) rows += w > 0 ? 3 : 0;
  a->setZero(rows, 15);
  b->resize(rows);
  int row = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    const double sw = std::sqrt(weights[i]);
    const Eigen::Matrix3d& rm = obs[i].base_from_flange.linear();
    const Eigen::Vector3d p = obs[i].SensorCenter(sphere_radius);
    for (int r = 0; r < 3; ++r) {
      // Row r of R_m M p: sum_a sum_b R_m(r, a) M(a, b) p(b).
      for (int ma = 0; ma < 3; ++ma) {
        for (int mb = 0; mb < 3; ++mb) (*a)(row + r, 3 * ma + mb) = sw * rm(r, ma) * p(mb);
      }
      a->block<1, 3>(row + r, 9) = sw * rm.row(r);
      (*a)(row + r, 12 + r) = -sw;
    }
    b->segment<3>(row) = -sw * obs[i].base_from_flange.translation();
    row += 3;
  }
}

}  // namespace

double ClosedFormResidual(const std::vector<CenterObservation>& obs,
                          const std::vector<double>& weights, double sphere_radius) {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  ClosedFormSystem(obs, weights, sphere_radius, &a, &b);
  if (a.rows() < 15) return INFINITY;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 15) return INFINITY;
  return (a * qr.solve(b) - b).squaredNorm();
}

HandEyeSolution SolveClosedForm(const std::vector<CenterObservation>& obs,
                                const std::vector<double>& weights, double sphere_radius) {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  ClosedFormSystem(obs, weights, sphere_radius, &a, &b);
  if (a.rows() < 15) {
    throw CalibrationError("closed-form start: needs at least 5 usable samples");
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 15) {
    throw CalibrationError("closed-form start: the poses do not determine the hand-eye (rank " +
                           std::to_string(qr.rank()) +
                           " of 15); add poses rotated by >= 15 deg about two different axes");
  }
  const Eigen::VectorXd x = qr.solve(b);
  Eigen::Matrix3d m;
  m << x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8];
  HandEyeSolution sol;
  sol.flange_from_sensor.linear() = ProjectToSO3(m);
  SolveTranslationAndCenter(obs, weights, sphere_radius, &sol);
  return sol;
}

namespace {

// Key of the robot-error block of observation i: its group, or a key of its own when alone.
long GroupKey(const CenterObservation& o, size_t i) {
  return o.group >= 0 ? o.group : -1 - static_cast<long>(i);
}

// Covariance of the parameter blocks [w, T_t, c, (R)] from Ceres, in that order.
bool CeresCovariance(ceres::Problem* problem, double* w, double* tt, double* c, double* radius,
                     bool with_radius, Eigen::MatrixXd* out) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  options.null_space_rank = -1;
  options.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(options);
  std::vector<const double*> blocks = {w, tt, c};
  if (with_radius) blocks.push_back(radius);
  if (!covariance.Compute(blocks, problem)) return false;
  const int n = with_radius ? 10 : 9;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(n, n);
  if (!covariance.GetCovarianceMatrix(blocks, m.data())) return false;
  *out = m;
  return out->allFinite();
}

// The same covariance for the errors-in-variables problem with many robot-error blocks, by
// the Schur complement over them. Every residual involves theta = [w, T_t, c, (R)] and at most
// one 12-parameter block e_g, so H = J^T J is block-arrow and
//   cov(theta) = (H_tt - sum_g H_tg H_gg^-1 H_gt)^+,
// in O(n); Ceres' DENSE_SVD takes the SVD of the whole dense Jacobian (10^4 samples: 9 min,
// 1.9 GB) and its sparse QR took a minute. H_gg is regular: each block has its prior.
// Eigenvalues below 1e-14 of the largest are dropped, as DENSE_SVD drops them.
bool SchurCovariance(ceres::Problem* problem, double* w, double* tt, double* c, double* radius,
                     bool with_radius, const std::vector<double*>& group_blocks,
                     Eigen::MatrixXd* out) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = {w, tt, c};
  if (with_radius) evaluate.parameter_blocks.push_back(radius);
  const int p = with_radius ? 10 : 9;
  for (double* g : group_blocks) evaluate.parameter_blocks.push_back(g);
  ceres::CRSMatrix j;
  if (!problem->Evaluate(evaluate, nullptr, nullptr, nullptr, &j)) return false;
  const size_t groups = group_blocks.size();
  Eigen::MatrixXd htt = Eigen::MatrixXd::Zero(p, p);
  std::vector<Eigen::Matrix<double, 12, 12>> hgg(groups, Eigen::Matrix<double, 12, 12>::Zero());
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 12>> htg(
      groups, Eigen::Matrix<double, Eigen::Dynamic, 12>::Zero(p, 12));
  Eigen::VectorXd theta_row(p);
  Eigen::Matrix<double, 12, 1> group_row;
  for (int r = 0; r < j.num_rows; ++r) {
    theta_row.setZero();
    group_row.setZero();
    long group = -1;
    for (int k = j.rows[r]; k < j.rows[r + 1]; ++k) {
      const int col = j.cols[k];
      if (col < p) {
        theta_row[col] = j.values[k];
      } else {
        const long g = (col - p) / 12;
        if (group >= 0 && g != group) return false;  // Not block-arrow: not this problem.
        group = g;
        group_row[(col - p) % 12] = j.values[k];
      }
    }
    htt.noalias() += theta_row * theta_row.transpose();
    if (group >= 0) {
      hgg[group].noalias() += group_row * group_row.transpose();
      htg[group].noalias() += theta_row * group_row.transpose();
    }
  }
  Eigen::MatrixXd schur = htt;
  for (size_t g = 0; g < groups; ++g) {
    const Eigen::LDLT<Eigen::Matrix<double, 12, 12>> ldlt(hgg[g]);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    schur.noalias() -= htg[g] * ldlt.solve(htg[g].transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (schur + schur.transpose()));
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  const double largest = lambda.maxCoeff();
  if (!(largest > 0)) return false;
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(p);
  for (int k = 0; k < p; ++k) {
    if (lambda[k] > 1e-14 * largest) inverse[k] = 1.0 / lambda[k];
  }
  *out = eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
  return out->allFinite();
}

void ApplyRotationCorrection(double* w, Eigen::Matrix3d* r0) {
  *r0 = ExpSO3(Eigen::Vector3d(w[0], w[1], w[2])) * *r0;
  w[0] = w[1] = w[2] = 0.0;
}

// The refined parameters into *sol: the rotation exp([w]x) r0, the translation, the sphere.
void StoreEstimate(const Eigen::Matrix3d& r0, const double* w, const Eigen::Vector3d& tt,
                   const Eigen::Vector3d& c, double radius, HandEyeSolution* sol) {
  sol->flange_from_sensor.linear() = ExpSO3(Eigen::Vector3d(w[0], w[1], w[2])) * r0;
  sol->flange_from_sensor.translation() = tt;
  sol->sphere_center = c;
  sol->sphere_radius = radius;
}

}  // namespace

HandEyeSolution SolveEiv(const std::vector<CenterObservation>& obs,
                         const std::vector<double>& weights, double sphere_radius,
                         const HandEyeSolution& start, const EivOptions& options) {
  HandEyeSolution sol = start;
  Eigen::Matrix3d r0 = start.flange_from_sensor.linear();
  double w[3] = {0, 0, 0};
  Eigen::Vector3d tt = start.flange_from_sensor.translation();
  Eigen::Vector3d c = start.sphere_center;
  double radius = sphere_radius;
  // One robot-error block per flange orientation: per translation group, and per lone sample;
  // d_i relative to the group's mean flange position.
  std::map<long, Eigen::Matrix<double, 12, 1>> group_error;
  std::map<long, std::pair<Eigen::Vector3d, int>> group_mean;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    const long key = GroupKey(obs[i], i);
    group_error[key].setZero();
    auto& [sum, count] = group_mean[key];
    if (count == 0) sum.setZero();
    sum += obs[i].base_from_flange.translation();
    ++count;
  }
  std::vector<Eigen::Vector3d> d(obs.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    const auto& [sum, count] = group_mean[GroupKey(obs[i], i)];
    d[i] = obs[i].base_from_flange.translation() - sum / count;
  }
  double sigma_pos = options.robot_position_sigma_mm;
  // The robot's orientation error keeps its prior ratio to the position error while the
  // variance-component step scales both.
  const double rot_per_pos =
      options.robot_orientation_sigma_deg * kDeg / options.robot_position_sigma_mm;
  int used = 0;
  for (double wt : weights) used += wt > 0 ? 1 : 0;
  const int unknowns = 9 + (options.estimate_radius ? 1 : 0);
  const int dof = 3 * used - unknowns;
  if (dof <= 0) {
    throw CalibrationError("too few usable samples for the hand-eye (" + std::to_string(used) +
                           ")");
  }

  // One loss for every residual of the problem (it outlives the problem).
  const std::unique_ptr<ceres::LossFunction> loss(MakeLoss(options.loss, options.loss_scale));
  std::unique_ptr<ceres::Problem> problem;
  for (int outer = 0; outer <= options.outer_iterations; ++outer) {
    problem = std::make_unique<ceres::Problem>(ProblemSharingLosses());
    // Covariances at the current linearisation point.
    std::vector<Eigen::Matrix3d> sigma(obs.size(), Eigen::Matrix3d::Identity());
    std::vector<double> robot_share(obs.size(), 0.0);
    const double sigma_rot = rot_per_pos * sigma_pos;
    for (size_t i = 0; i < obs.size(); ++i) {
      if (!(weights[i] > 0)) continue;
      const Eigen::Matrix3d& rm = obs[i].base_from_flange.linear();
      const Eigen::Vector3d lever = r0 * obs[i].SensorCenter(radius) + tt;
      const Eigen::Matrix3d sensor_cov =
          rm * r0 * SensorCenterCovariance(obs[i], radius) * r0.transpose() * rm.transpose();
      const Eigen::Matrix3d robot_cov =
          Eigen::Matrix3d::Identity() * (sigma_pos * sigma_pos) +
          sigma_rot * sigma_rot * rm * Skew(lever) * Skew(lever).transpose() * rm.transpose();
      sigma[i] = (sensor_cov + robot_cov) / weights[i];
      robot_share[i] = robot_cov.trace() / (sensor_cov + robot_cov).trace();
      const Eigen::Matrix3d whiten = Eigen::LLT<Eigen::Matrix3d>(sigma[i].inverse()).matrixU();
      problem->AddResidualBlock(EivCenterCost::Create(obs[i], r0, whiten, d[i]), loss.get(), w,
                                tt.data(), c.data(), &radius,
                                group_error[GroupKey(obs[i], i)].data());
    }
    const double sigma_offset = std::max(options.offset_prior_factor * sigma_pos, 1e-6);
    const double sigma_gradient =
        std::max(options.gradient_prior_factor * sigma_pos / options.gradient_length_mm, 1e-9);
    for (auto& [key, block] : group_error) {
      problem->AddResidualBlock(GroupErrorPrior::Create(sigma_offset, sigma_gradient), nullptr,
                                block.data());
    }
    if (!options.estimate_radius) problem->SetParameterBlockConstant(&radius);
    const ceres::Solver::Summary summary =
        Refine(problem.get(), ceres::DENSE_SCHUR, options.refine, "the errors-in-variables solve");
    sol.iterations += static_cast<int>(summary.iterations.size());
    if (outer == options.outer_iterations || !options.estimate_variance) break;
    // Variance-component step: scale the robot's error so that chi^2 / dof = 1, counting the
    // priors' residuals with the data's (each group block adds as many residuals as unknowns).
    double chi2 = summary.final_cost * 2.0;
    const double ratio = chi2 / dof;
    double share = 0.0;
    for (double v : robot_share) share += v;
    share = std::clamp(share / used, 0.05, 1.0);
    const double scale = std::clamp(1.0 + (ratio - 1.0) / share, 0.01, 100.0);
    sigma_pos = std::clamp(sigma_pos * std::sqrt(scale), 1e-4, 10.0);
    ApplyRotationCorrection(w, &r0);
  }
  sol.variance_factor = sigma_pos / options.robot_position_sigma_mm;
  Eigen::MatrixXd cov;
  // The Schur complement over the robot-error blocks (exact when the problem has full rank, as
  // it has when the solve converged); Ceres' dense SVD up to dense_covariance_max_parameters.
  std::vector<double*> group_blocks;
  for (auto& [key, block] : group_error) group_blocks.push_back(block.data());
  const bool have_cov = problem->NumParameters() <= options.dense_covariance_max_parameters
                            ? CeresCovariance(problem.get(), w, tt.data(), c.data(), &radius,
                                              options.estimate_radius, &cov)
                            : SchurCovariance(problem.get(), w, tt.data(), c.data(), &radius,
                                              options.estimate_radius, group_blocks, &cov);
  StoreEstimate(r0, w, tt, c, radius, &sol);
  if (have_cov) {
    sol.covariance = cov;
  } else {
    sol.warnings.push_back("the covariance could not be computed (near-singular problem)");
  }
  return sol;
}

HandEyeSolution SolvePointFit(const std::vector<CenterObservation>& obs,
                              const std::vector<double>& weights, double sphere_radius,
                              const HandEyeSolution& start, const PointFitOptions& options) {
  HandEyeSolution sol = start;
  Eigen::Matrix3d r0 = start.flange_from_sensor.linear();
  double w[3] = {0, 0, 0};
  Eigen::Vector3d tt = start.flange_from_sensor.translation();
  Eigen::Vector3d c = start.sphere_center;
  double radius = sphere_radius;
  size_t count = 0;
  // One loss for every point (it outlives the problem), not one per residual block.
  const std::unique_ptr<ceres::LossFunction> loss(MakeLoss(options.loss, options.loss_scale_mm));
  std::unique_ptr<ceres::Problem> problem;
  // Twice: the second pass re-centres the rotation so the covariance is taken at w = 0.
  for (int pass = 0; pass < 2; ++pass) {
    problem = std::make_unique<ceres::Problem>(ProblemSharingLosses());
    count = 0;
    for (size_t i = 0; i < obs.size(); ++i) {
      if (!(weights[i] > 0)) continue;
      for (const Eigen::Vector3d& q : obs[i].points) {
        problem->AddResidualBlock(PointCost::Create(obs[i].base_from_flange, r0 * q), loss.get(), w,
                                  tt.data(), c.data(), &radius);
        ++count;
      }
    }
    if (count < 10) throw CalibrationError("point fit: too few points");
    if (!options.estimate_radius) problem->SetParameterBlockConstant(&radius);
    const ceres::Solver::Summary summary =
        Refine(problem.get(), ceres::DENSE_QR, options.refine, "the joint point fit");
    sol.iterations += static_cast<int>(summary.iterations.size());
    ApplyRotationCorrection(w, &r0);
  }
  StoreEstimate(r0, w, tt, c, radius, &sol);
  // The point residuals' own scale: sigma^2 = sum e^2 / (n - p).
  double sum_sq = 0.0;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    for (const Eigen::Vector3d& q : obs[i].points) {
      const Eigen::Vector3d x = obs[i].base_from_flange * (sol.flange_from_sensor * q);
      const double e = (x - c).norm() - radius;
      sum_sq += e * e;
    }
  }
  sol.variance_factor = sum_sq / std::max<double>(1.0, static_cast<double>(count) - 10.0);
  Eigen::MatrixXd cov;
  if (CeresCovariance(problem.get(), w, tt.data(), c.data(), &radius, options.estimate_radius,
                      &cov)) {
    sol.covariance = cov * sol.variance_factor;
  } else {
    sol.warnings.push_back("the covariance could not be computed (near-singular problem)");
  }
  return sol;
}

}  // namespace spherecal
