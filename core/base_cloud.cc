#include "core/base_cloud.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "core/cost_functions.h"
#include "core/error.h"
#include "core/refine.h"

namespace spherecal {

SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& cluster,
                    double cluster_shift_sigma_mm) {
  SphereFit fit;
  const int n = static_cast<int>(points.size());
  fit.points = n;
  if (n < 5) {
    fit.reason = "sphere fit: " + std::to_string(n) + " points (< 5)";
    return fit;
  }
  // Algebraic start about the points' mean (well conditioned far from the origin).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= n;
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd b(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d y = points[k] - mean;
    a.row(k) << 2 * y.x(), 2 * y.y(), 2 * y.z(), 1.0;
    b[k] = y.squaredNorm();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  if (qr.rank() < 4) {
    fit.reason = "sphere fit: the points lie on one plane";
    return fit;
  }
  const Eigen::Vector4d start = qr.solve(b);
  const double r2 = start[3] + start.head<3>().squaredNorm();
  if (!(r2 > 0) || !std::isfinite(r2)) {
    fit.reason = "sphere fit: no sphere through the points";
    return fit;
  }
  double sphere[4] = {mean.x() + start[0], mean.y() + start[1], mean.z() + start[2], std::sqrt(r2)};
  ceres::Problem problem;
  problem.AddResidualBlock(SphereDistanceCost::Create(points), nullptr, sphere);
  try {
    Refine(&problem, ceres::DENSE_NORMAL_CHOLESKY, RefineOptions(), "sphere fit");
  } catch (const CalibrationError& e) {
    fit.reason = e.what();
    return fit;
  }
  fit.center = Eigen::Vector3d(sphere[0], sphere[1], sphere[2]);
  const double radius = sphere[3];
  fit.radius_mm = radius;
  // Residuals, Jacobians (d e / d(c, R) = (-(x - c)^T / ||x - c||, -1)) and the covariances.
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  // Per cluster: the score sum J_k^T e_k and A_g = sum J_k n_k^T (n_k = -J_k's centre part).
  // A cluster's points are usually contiguous: the last one's entry is kept at hand.
  using Scores = std::pair<Eigen::Vector4d, Eigen::Matrix<double, 4, 3>>;
  std::map<int, Scores> scores;
  Scores* current = nullptr;
  int current_g = 0;
  double sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = points[k] - fit.center;
    const double norm = d.norm();
    const double e = norm - radius;
    Eigen::Vector4d j;
    j << (norm > 0 ? Eigen::Vector3d(-d / norm) : Eigen::Vector3d::Zero()), -1.0;
    h.noalias() += j * j.transpose();
    sum2 += e * e;
    const int g = cluster.size() == points.size() ? cluster[k] : k;
    if (current == nullptr || g != current_g) {
      current = &scores.try_emplace(g, Eigen::Vector4d::Zero(), Eigen::Matrix<double, 4, 3>::Zero())
                     .first->second;
      current_g = g;
    }
    current->first += j * e;
    current->second.noalias() -= j * j.head<3>().transpose();
  }
  fit.rms_mm = std::sqrt(sum2 / n);
  fit.clusters = static_cast<int>(scores.size());
  Eigen::FullPivLU<Eigen::Matrix4d> lu(h);
  if (!lu.isInvertible()) {
    fit.reason = "sphere fit: the radius and centre are not determined by the points";
    return fit;
  }
  const Eigen::Matrix4d h_inv = lu.inverse();
  Eigen::Vector4d var = (sum2 / (n - 4)) * h_inv.diagonal();
  const int groups = fit.clusters;
  if (groups >= 5) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    for (const auto& [g, sa] : scores) m += sa.first * sa.first.transpose();
    const Eigen::Matrix4d clustered = h_inv * m * h_inv * (groups / (groups - 1.0));
    var = var.cwiseMax(clustered.diagonal());
  }
  if (cluster_shift_sigma_mm > 0) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    for (const auto& [g, sa] : scores) m += sa.second * sa.second.transpose();
    const Eigen::Matrix4d robot =
        h_inv * m * h_inv * (cluster_shift_sigma_mm * cluster_shift_sigma_mm);
    var = var.cwiseMax(robot.diagonal());
  }
  fit.center_sigma_mm = var.head<3>().cwiseMax(0.0).cwiseSqrt();
  fit.radius_sigma_mm = std::sqrt(std::max(0.0, var[3]));
  fit.ok = true;
  return fit;
}

namespace {

// The cloud of the samples i with used(i), their arcs arc(i) (non-null), with the hand-eye.
template <typename ArcOf, typename UsedOf>
BaseCloud Build(const Session& session, ArcOf arc, UsedOf used,
                const Eigen::Isometry3d& flange_from_sensor, const BaseCloudOptions& options) {
  if (options.max_points < 1) throw InputError("base cloud: max_points must be at least 1");
  const size_t n = session.samples.size();
  long total = 0;
  for (size_t i = 0; i < n; ++i) {
    if (used(i) && arc(i).ok) total += static_cast<long>(arc(i).inliers.size());
  }
  BaseCloud cloud;
  cloud.stride =
      static_cast<int>(std::max<long>(1, (total + options.max_points - 1) / options.max_points));
  cloud.points.reserve(static_cast<size_t>(total / cloud.stride + 1));
  // Every stride-th point of the whole cloud (counted across the profiles, so that at most
  // ceil(total / stride) <= max_points are kept).
  long seen = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!used(i) || !arc(i).ok) continue;
    const Sample& s = session.samples[i];
    const Eigen::Isometry3d base_from_sensor = s.base_from_flange * flange_from_sensor;
    for (const int idx : arc(i).inliers) {
      if (seen++ % cloud.stride != 0) continue;
      if (idx < 0 || idx >= static_cast<int>(s.profile.size())) continue;
      cloud.points.push_back(base_from_sensor * session.SensorPoint(s.profile[idx]));
      cloud.sample.push_back(static_cast<int>(i));
    }
  }
  cloud.fit = FitSphere(cloud.points, cloud.sample, options.robot_position_sigma_mm);
  if (cloud.fit.ok) {
    cloud.signed_distance_mm.reserve(cloud.points.size());
    for (const Eigen::Vector3d& p : cloud.points) {
      cloud.signed_distance_mm.push_back((p - cloud.fit.center).norm() - cloud.fit.radius_mm);
    }
  }
  return cloud;
}

}  // namespace

BaseCloud ComputeBaseCloud(const Session& session, const std::vector<ArcFit>& arcs,
                           const std::vector<bool>& used,
                           const Eigen::Isometry3d& flange_from_sensor,
                           const BaseCloudOptions& options) {
  const size_t n = session.samples.size();
  if (arcs.size() != n || used.size() != n) {
    throw InputError("base cloud: " + std::to_string(arcs.size()) + " arcs and " +
                     std::to_string(used.size()) + " flags for " + std::to_string(n) + " samples");
  }
  return Build(
      session, [&](size_t i) -> const ArcFit& { return arcs[i]; },
      [&](size_t i) { return used[i]; }, flange_from_sensor, options);
}

BaseCloud ComputeBaseCloud(const Session& session, const CalibrationResult& result,
                           const BaseCloudOptions& options) {
  if (result.samples.size() != session.samples.size()) {
    throw InputError("base cloud: a result of " + std::to_string(result.samples.size()) +
                     " samples for a session of " + std::to_string(session.samples.size()));
  }
  return Build(
      session, [&](size_t i) -> const ArcFit& { return result.samples[i].arc; },
      [&](size_t i) { return result.samples[i].status == SampleStatus::kUsed; },
      result.solution.flange_from_sensor, options);
}

}  // namespace spherecal
