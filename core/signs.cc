#include "core/signs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/error.h"
#include "core/verdict.h"

namespace spherecal {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// What a sample's term needs that does not depend on the solution: the sphere centre in the
// sensor frame and its covariance (the arc fit's, through eq. 5). A fit computes it once, not at
// every evaluation.
struct SensorPart {
  Eigen::Vector3d p;
  Eigen::Matrix3d cov;
};

SensorPart SensorPartOf(const CenterObservation& o, double radius) {
  return {o.SensorCenter(radius), o.SensorCenterCovariance(radius)};
}

// One sample's residual, Jacobian and inverse covariance at a solution (CentreModel).
CentreModel::Term TermAt(const CenterObservation& o, const SensorPart& part,
                         const HandEyeSolution& s, const CentreModelOptions& options) {
  CentreModel::Term t;
  const Eigen::Matrix3d& rm = o.base_from_flange.linear();
  const Eigen::Matrix3d& r0 = s.flange_from_sensor.linear();
  const Eigen::Vector3d rp = r0 * part.p;
  const Eigen::Vector3d lever = rp + s.flange_from_sensor.translation();
  const Eigen::Vector3d arm = rm * lever;  // The lever arm in the base frame.
  t.e = arm + o.base_from_flange.translation() - s.sphere_center;
  t.j.block<3, 3>(0, 0) = -rm * Skew(rp);
  t.j.block<3, 3>(0, 3) = rm;
  t.j.block<3, 3>(0, 6) = -Eigen::Matrix3d::Identity();
  const double sp = options.robot_sigma_mm;
  const double sr = options.robot_sigma_deg / kRadToDeg;
  // C = A C_s A^T + sp^2 1 + sr^2 rm [l]x [l]x^T rm^T, A = rm r0; the last term is
  // sr^2 (|l|^2 1 - (rm l)(rm l)^T) (rm a rotation).
  const Eigen::Matrix3d a = rm * r0;
  Eigen::Matrix3d c = a * part.cov * a.transpose();
  c.noalias() -= (sr * sr) * arm * arm.transpose();
  c.diagonal().array() += sp * sp + sr * sr * arm.squaredNorm();
  t.w = c.inverse();  // 3x3 SPD: the closed-form inverse, a third of an LDLT solve.
  return t;
}

CentreModel::Term ModelTerm(const CenterObservation& o, double radius, const HandEyeSolution& s,
                            const CentreModelOptions& options) {
  return TermAt(o, SensorPartOf(o, radius), s, options);
}

double CauchyRho(double z, double k2) { return k2 * std::log1p(z / k2); }

struct Evaluation {
  double cost = 0.0;
  Eigen::Matrix<double, 9, 9> h = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> g = Eigen::Matrix<double, 9, 1>::Zero();
};

// The cost, and unless `cost_only` the normal equations (and `fill`'s terms) at `s`; `parts`
// per observation.
Evaluation Evaluate(const std::vector<CenterObservation>& obs, const std::vector<double>& weights,
                    const std::vector<SensorPart>& parts, const HandEyeSolution& s,
                    const CentreModelOptions& options, CentreModel* fill, bool cost_only = false) {
  Evaluation ev;
  const double k2 = options.cauchy_sigma * options.cauchy_sigma;
  if (fill) {
    fill->z.assign(obs.size(), 0.0);
    fill->terms.assign(obs.size(), CentreModel::Term());
  }
  for (size_t i = 0; i < obs.size(); ++i) {
    if (!(weights[i] > 0)) continue;
    CentreModel::Term t = TermAt(obs[i], parts[i], s, options);
    t.w *= weights[i];
    const double z = t.e.dot(t.w * t.e);
    ev.cost += CauchyRho(z, k2);
    if (cost_only) continue;
    const double robust = 1.0 / (1.0 + z / k2);
    t.w *= robust;
    // J = [A, M, -1] (rotation, translation, centre): J^T W J by its upper blocks.
    const auto a = t.j.block<3, 3>(0, 0);
    const auto m = t.j.block<3, 3>(0, 3);
    const Eigen::Matrix3d wa = t.w * a;
    const Eigen::Matrix3d wm = t.w * m;
    ev.h.block<3, 3>(0, 0).noalias() += a.transpose() * wa;
    ev.h.block<3, 3>(0, 3).noalias() += a.transpose() * wm;
    ev.h.block<3, 3>(0, 6) -= wa.transpose();
    ev.h.block<3, 3>(3, 3).noalias() += m.transpose() * wm;
    ev.h.block<3, 3>(3, 6) -= wm.transpose();
    ev.h.block<3, 3>(6, 6) += t.w;
    ev.g.segment<3>(0).noalias() += wa.transpose() * t.e;
    ev.g.segment<3>(3).noalias() += wm.transpose() * t.e;
    ev.g.segment<3>(6).noalias() -= t.w * t.e;
    if (fill) {
      fill->z[i] = z;
      fill->terms[i] = t;
    }
  }
  if (!cost_only) {
    ev.h.block<3, 3>(3, 0) = ev.h.block<3, 3>(0, 3).transpose();
    ev.h.block<3, 3>(6, 0) = ev.h.block<3, 3>(0, 6).transpose();
    ev.h.block<3, 3>(6, 3) = ev.h.block<3, 3>(3, 6).transpose();
  }
  return ev;
}

HandEyeSolution Step(const HandEyeSolution& s, const Eigen::Matrix<double, 9, 1>& d) {
  HandEyeSolution out = s;
  out.flange_from_sensor.linear() = ExpSO3(d.head<3>()) * s.flange_from_sensor.linear();
  out.flange_from_sensor.translation() += d.segment<3>(3);
  out.sphere_center += d.tail<3>();
  return out;
}

}  // namespace

Eigen::Matrix<double, 6, 1> CentreModel::HandEyeSigma() const {
  Eigen::Matrix<double, 6, 1> sigma;
  sigma.setConstant(INFINITY);
  const Eigen::Matrix<double, 9, 9> cov =
      information.ldlt().solve(Eigen::Matrix<double, 9, 9>::Identity());
  if (!cov.allFinite()) return sigma;
  for (int k = 0; k < 6; ++k) {
    sigma[k] = std::sqrt(std::max(cov(k, k), 0.0)) * (k < 3 ? kRadToDeg : 1.0);
  }
  return sigma;
}

CentreModel FitCentreModel(const std::vector<CenterObservation>& obs,
                           const std::vector<double>& weights, double sphere_radius,
                           const HandEyeSolution& start, const CentreModelOptions& options) {
  CentreModel model;
  HandEyeSolution s = start;
  s.sphere_radius = sphere_radius;
  s.covariance.resize(0, 0);
  s.warnings.clear();
  std::vector<SensorPart> parts(obs.size());
  for (size_t i = 0; i < obs.size(); ++i) {
    if (weights[i] > 0) parts[i] = SensorPartOf(obs[i], sphere_radius);
  }
  Evaluation ev = Evaluate(obs, weights, parts, s, options, nullptr);
  for (int it = 0; it < options.iterations; ++it) {
    if (options.cancel != nullptr && options.cancel->load()) throw SolveCancelled();
    const double reg = 1e-12 * std::max(ev.h.trace(), 1e-30);
    const Eigen::Matrix<double, 9, 1> d =
        -(ev.h + reg * Eigen::Matrix<double, 9, 9>::Identity()).ldlt().solve(ev.g);
    if (!d.allFinite()) break;
    // Halve the step until the cost does not rise (Cauchy makes the problem non-convex).
    double scale = 1.0;
    bool accepted = false;
    for (int k = 0; k < 6; ++k, scale *= 0.5) {
      const HandEyeSolution trial = Step(s, d * scale);
      // The full step is evaluated in full (it is usually taken); a halved one by its cost
      // first (near convergence rounding rejects several in a row).
      const Evaluation e = Evaluate(obs, weights, parts, trial, options, nullptr, k > 0);
      if (e.cost <= ev.cost) {
        s = trial;
        ev = k > 0 ? Evaluate(obs, weights, parts, s, options, nullptr) : e;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    if (d.head<3>().norm() * scale < 1e-10 && d.tail<6>().norm() * scale < 1e-7) break;
  }
  ev = Evaluate(obs, weights, parts, s, options, &model);
  model.solution = s;
  model.cost = ev.cost;
  model.information = ev.h;
  model.ok = std::isfinite(ev.cost) && s.flange_from_sensor.matrix().allFinite();
  return model;
}

double RobustRobotSigma(const CentreModel& model, const CentreModelOptions& options) {
  std::vector<double> z;
  for (size_t i = 0; i < model.z.size(); ++i) {
    if (model.terms[i].w.squaredNorm() > 0) z.push_back(model.z[i]);
  }
  if (z.size() < 4) return options.robot_sigma_mm;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  // The median of chi^2 with 3 degrees of freedom is 2.366; residuals of a fit have fewer
  // (9 unknowns over 3n values), so expect 2.366 (1 - 9 / 3n).
  const double expected = 2.366 * std::max(0.2, 1.0 - 3.0 / static_cast<double>(z.size()));
  const double factor = std::sqrt(std::max(1.0, z[z.size() / 2] / expected));
  return options.robot_sigma_mm * std::min(factor, 1e3);
}

CentreModel FitCentreModelAtDataScale(const std::vector<CenterObservation>& obs,
                                      const std::vector<double>& weights, double sphere_radius,
                                      const HandEyeSolution& start, CentreModelOptions* options) {
  const CentreModel at_prior = FitCentreModel(obs, weights, sphere_radius, start, *options);
  const double sigma = RobustRobotSigma(at_prior, *options);
  options->robot_sigma_deg *= sigma / options->robot_sigma_mm;
  options->robot_sigma_mm = sigma;
  return FitCentreModel(obs, weights, sphere_radius, at_prior.solution, *options);
}

double SplitTest::LimitAt(double level) const {
  return Chi2Quantile(std::max(dof, 1),
                      1.0 - (1.0 - level) / (std::max(splits, 1) * std::max(family, 1)));
}

SplitTest TestSplits(const CentreModel& model, const std::vector<CenterObservation>& obs,
                     const std::vector<double>& weights, double shared_sigma_mm, double level,
                     int max_splits, SplitMoves moves, int family) {
  using M9 = Eigen::Matrix<double, 9, 9>;
  using V9 = Eigen::Matrix<double, 9, 1>;
  using M39 = Eigen::Matrix<double, 3, 9>;
  SplitTest out;
  if (!model.ok || max_splits < 1 || !(shared_sigma_mm > 0)) return out;
  const bool free_offsets = std::isinf(shared_sigma_mm);
  std::vector<size_t> used;
  for (size_t i = 0; i < model.terms.size() && i < weights.size() && i < obs.size(); ++i) {
    if (weights[i] > 0 && model.terms[i].w.squaredNorm() > 0) used.push_back(i);
  }
  const size_t n = used.size();
  const size_t min_side = std::max<size_t>(4, n / 10);
  if (n < 2 * min_side) return out;
  // The splits scanned: k = the position (among the used) of the first later sample.
  std::vector<size_t> at;
  const size_t span = n - 2 * min_side + 1;
  const size_t count = std::min<size_t>(span, static_cast<size_t>(max_splits));
  for (size_t j = 0; j < count; ++j) {
    const size_t k = min_side + (count > 1 ? j * (span - 1) / (count - 1) : span / 2);
    if (at.empty() || at.back() != k) at.push_back(k);
  }
  // The groups (one flange orientation each) and their sums of W_i J_i, W_i e_i, W_i.
  struct Group {
    M39 wj = M39::Zero();
    Eigen::Vector3d we = Eigen::Vector3d::Zero();
    Eigen::Matrix3d m_inv = Eigen::Matrix3d::Zero();  // (sigma^-2 I + sum W_i)^-1, then.
    size_t first = SIZE_MAX, last = 0;                // Positions among the used.
    std::vector<size_t> members;                      // Positions among the used.
  };
  std::map<int, size_t> index;
  std::vector<Group> groups;
  std::vector<int> group_of(n, -1);
  const Eigen::Matrix3d shared =
      Eigen::Matrix3d::Identity() * (free_offsets ? 0.0 : shared_sigma_mm * shared_sigma_mm);
  const Eigen::Matrix3d shared_inv =
      Eigen::Matrix3d::Identity() *
      (free_offsets ? 0.0 : 1.0 / (shared_sigma_mm * shared_sigma_mm));
  // A sample alone at its orientation carries its shared error alone: W' = (W^-1 + s^2 I)^-1
  // (nothing when the offsets are free).
  std::vector<Eigen::Matrix3d> w(n);
  for (size_t k = 0; k < n; ++k) {
    const CentreModel::Term& t = model.terms[used[k]];
    w[k] = t.w;
    if (obs[used[k]].group < 0) {
      w[k] = free_offsets ? Eigen::Matrix3d::Zero().eval() : (t.w.inverse() + shared).inverse();
      continue;
    }
    auto [it, added] = index.emplace(obs[used[k]].group, groups.size());
    if (added) groups.emplace_back();
    Group& g = groups[it->second];
    group_of[k] = static_cast<int>(it->second);
    g.wj += t.w * t.j;
    g.we += t.w * t.e;
    g.m_inv += t.w;
    g.first = std::min(g.first, k);
    g.last = k;
    g.members.push_back(k);
  }
  M9 h = M9::Zero();
  V9 g_theta = V9::Zero();
  for (Group& g : groups) {
    g.m_inv = (g.m_inv + shared_inv).inverse().eval();
    h -= g.wj.transpose() * g.m_inv * g.wj;
    g_theta -= g.wj.transpose() * g.m_inv * g.we;
  }
  // The later part's sums at each split of `positions` (increasing), by one backward pass: A
  // (= B before the cut groups), the score, and for every group its later members' sum of
  // W_i J_i, kept up as the pass goes (a split costs the groups it cuts, not their members).
  std::vector<M39> later(groups.size(), M39::Zero());
  M9 ad = M9::Zero();
  V9 gd = V9::Zero();
  const auto later_sums = [&](const std::vector<size_t>& positions, std::vector<M9>* a,
                              std::vector<M9>* b, std::vector<V9>* gs) {
    a->assign(positions.size(), M9::Zero());
    b->assign(positions.size(), M9::Zero());
    gs->assign(positions.size(), V9::Zero());
    for (M39& l : later) l.setZero();
    ad.setZero();
    gd.setZero();
    M9 full = M9::Zero();
    V9 full_g = V9::Zero();
    size_t next = positions.size();
    for (size_t k = n; k-- > 0;) {
      const CentreModel::Term& t = model.terms[used[k]];
      const Eigen::Matrix<double, 9, 3> jw = t.j.transpose() * w[k];
      ad += jw * t.j;
      gd += jw * t.e;
      if (group_of[k] >= 0) {
        later[group_of[k]] += t.w * t.j;
        const Group& g = groups[group_of[k]];
        if (g.first == k) {
          full += g.wj.transpose() * g.m_inv * g.wj;
          full_g += g.wj.transpose() * g.m_inv * g.we;
        }
      }
      if (next > 0 && positions[next - 1] == k) {
        --next;
        (*a)[next] = ad - full;
        (*b)[next] = ad - full;
        (*gs)[next] = gd - full_g;
        // Groups the split cuts: only their later members move with the later part.
        for (size_t gi = 0; gi < groups.size(); ++gi) {
          const Group& g = groups[gi];
          if (!(g.first < k && k <= g.last)) continue;
          (*a)[next] -= later[gi].transpose() * g.m_inv * later[gi];
          (*b)[next] -= later[gi].transpose() * g.m_inv * g.wj;
          (*gs)[next] -= later[gi].transpose() * g.m_inv * g.we;
        }
      }
    }
  };
  std::vector<M9> a, b;
  std::vector<V9> gs;
  later_sums(at, &a, &b, &gs);
  h += ad;
  g_theta += gd;
  // Rotations (rad) and lengths (mm) differ in scale: work on the problem normalised by the
  // information before the groups' offsets (free offsets cancel the sphere centre's and the
  // translation's information within a group: H is singular there, and a scale taken from H
  // itself would blow its rounding up to look like information).
  V9 d = ad.diagonal();
  if (!(d.maxCoeff() > 0) || !d.allFinite()) return out;
  d = d.cwiseMax(1e-12 * d.maxCoeff()).cwiseSqrt().cwiseInverse();
  const M9 hn = d.asDiagonal() * h * d.asDiagonal();
  // H^+ over the directions the whole session determines.
  const Eigen::SelfAdjointEigenSolver<M9> h_eig(0.5 * (hn + hn.transpose()));
  if (h_eig.info() != Eigen::Success || !(h_eig.eigenvalues().maxCoeff() > 0)) return out;
  V9 h_inv_diag = V9::Zero();
  for (int e = 0; e < 9; ++e) {
    const double lambda = h_eig.eigenvalues()[e];
    if (lambda > 1e-9 * h_eig.eigenvalues().maxCoeff()) h_inv_diag[e] = 1.0 / lambda;
  }
  const M9 hn_pinv =
      h_eig.eigenvectors() * h_inv_diag.asDiagonal() * h_eig.eigenvectors().transpose();
  const V9 gtn = d.asDiagonal() * g_theta;
  out.splits = static_cast<int>(at.size());
  out.family = family;
  out.moves = moves;
  // The statistic at each split of `positions` from its sums; the one of the largest
  // chi2 / limit goes to *best (with its index in `positions`) when above *best_ratio.
  const auto scan = [&](const std::vector<size_t>& positions, const std::vector<M9>& a,
                        const std::vector<M9>& b, const std::vector<V9>& gs, SplitTest* best,
                        double* best_ratio, size_t* best_index) {
    for (size_t s = 0; s < positions.size(); ++s) {
      const M9 an = d.asDiagonal() * a[s] * d.asDiagonal();
      const M9 bn = d.asDiagonal() * b[s] * d.asDiagonal();
      M9 vn = an - bn * hn_pinv * bn.transpose();
      vn = 0.5 * (vn + vn.transpose()).eval();
      // The efficient score: the part of the later samples' gradient theta cannot absorb.
      V9 gn = d.asDiagonal() * gs[s] - bn * (hn_pinv * gtn);
      // Only the parameters that may move: the others' rows and columns of V are dropped (the
      // block of V over a subset is that subset's efficient information).
      for (int e = 0; e < 9; ++e) {
        const bool moves_here =
            moves == SplitMoves::kAll || (moves == SplitMoves::kHandEye ? e < 6 : e >= 6);
        if (moves_here) continue;
        vn.row(e).setZero();
        vn.col(e).setZero();
        gn[e] = 0.0;
      }
      const Eigen::SelfAdjointEigenSolver<M9> eig(vn);
      if (eig.info() != Eigen::Success) continue;
      const double top = eig.eigenvalues().maxCoeff();
      if (!(top > 0)) continue;
      double chi2 = 0.0;
      int rank = 0;
      V9 delta_n = V9::Zero();
      for (int e = 0; e < 9; ++e) {
        const double lambda = eig.eigenvalues()[e];
        if (!(lambda > 1e-3 * top)) continue;
        const double u = eig.eigenvectors().col(e).dot(gn);
        chi2 += u * u / lambda;
        delta_n -= eig.eigenvectors().col(e) * (u / lambda);
        ++rank;
      }
      SplitTest candidate = out;
      candidate.first_later = used[positions[s]];
      candidate.chi2 = chi2;
      candidate.peak_chi2 = chi2;
      candidate.dof = rank;
      candidate.delta = d.asDiagonal() * delta_n;
      candidate.limit = candidate.LimitAt(level);
      candidate.ok = true;
      if (chi2 / candidate.limit > *best_ratio) {
        *best_ratio = chi2 / candidate.limit;
        *best = candidate;
        *best_index = s;
      }
    }
  };
  double best = -1.0;
  size_t best_at = 0;
  scan(at, a, b, gs, &out, &best, &best_at);
  // With more splits than scanned (beyond about 80 samples), the split named is refined to where
  // the statistic peaks between the scanned neighbours of the best one; the test stays the one
  // over the splits scanned (chi2, limit), the peak's statistic and move are the named split's.
  if (out.ok && at.size() > 1 && at.size() < span) {
    std::vector<size_t> around;
    const size_t from = best_at > 0 ? at[best_at - 1] + 1 : min_side;
    const size_t to = best_at + 1 < at.size() ? at[best_at + 1] : n - min_side + 1;
    for (size_t k = from; k < to; ++k) {
      if (k != at[best_at]) around.push_back(k);
    }
    if (!around.empty()) {
      later_sums(around, &a, &b, &gs);
      SplitTest peak = out;
      double peak_ratio = best;
      size_t peak_at = 0;
      scan(around, a, b, gs, &peak, &peak_ratio, &peak_at);
      if (peak_ratio > best) {
        peak.chi2 = out.chi2;
        peak.limit = out.limit;
        peak.dof = out.dof;
        out = peak;
      }
    }
  }
  return out;
}

HandEyeMove MoveOf(const Eigen::Isometry3d& base, const Eigen::Isometry3d& moved,
                   const Eigen::Matrix<double, 6, 1>& sigma) {
  HandEyeMove m;
  const Eigen::AngleAxisd turn(moved.linear() * base.linear().transpose());
  m.rotation_deg = turn.angle() * turn.axis() * kRadToDeg;
  m.translation_mm = moved.translation() - base.translation();
  for (int k = 0; k < 3; ++k) {
    m.sigmas = std::max(m.sigmas, std::abs(m.rotation_deg[k]) / std::max(sigma[k], 1e-9));
    m.sigmas = std::max(m.sigmas, std::abs(m.translation_mm[k]) / std::max(sigma[3 + k], 1e-9));
  }
  return m;
}

int PredictedSide(const CenterObservation& o, const HandEyeSolution& s) {
  const Eigen::Vector3d p = (o.base_from_flange * s.flange_from_sensor).inverse() * s.sphere_center;
  return p[o.normal_axis] >= 0 ? 1 : -1;
}

namespace {

// The best rigid fit of point pairs (a_k, b_k), min over R, t of sum ||R a_k + t - b_k||^2,
// from running sums, so that changing one pair costs O(1): the optimum is
// sum |a_k - a_mean|^2 + sum |b_k - b_mean|^2 - 2 lambda_max(K), K Davenport's matrix of the
// centred correlation (see HornRotation).
class RigidFitSums {
 public:
  void Add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double weight) {
    sba_ += weight * b * a.transpose();
    sa_ += weight * a;
    sb_ += weight * b;
    saa_ += weight * a.squaredNorm();
    sbb_ += weight * b.squaredNorm();
    n_ += weight;
  }
  double Cost() const {
    if (n_ < 2) return 0.0;
    const Eigen::Vector3d am = sa_ / n_, bm = sb_ / n_;
    const Eigen::Matrix3d s = sba_ - n_ * bm * am.transpose();
    return std::max(0.0, saa_ - n_ * am.squaredNorm() + sbb_ - n_ * bm.squaredNorm() -
                             2.0 * DavenportMaxEigenvalue(s));
  }

 private:
  Eigen::Matrix3d sba_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sa_ = Eigen::Vector3d::Zero(), sb_ = Eigen::Vector3d::Zero();
  double saa_ = 0.0, sbb_ = 0.0, n_ = 0.0;
};

// Infers the signs of one translation group's samples up to one flip of the whole group, by
// the rigidity of the motion: p_i - p_j = -R_s^T (T_i - T_j) (the pattern with the smallest
// rigid-fit residual). Candidates are every split along the main direction of motion (a sweep
// across the sphere changes sign once), then single flips while they lower the cost.
std::vector<int> InferGroupSigns(const std::vector<const CenterObservation*>& members,
                                 const std::vector<bool>& fixed, double radius) {
  const size_t n = members.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (auto* m : members) mean += m->base_from_flange.translation();
  mean /= static_cast<double>(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (auto* m : members) {
    const Eigen::Vector3d d = m->base_from_flange.translation() - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector3d axis =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(2);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> lambda(n);
  for (size_t k = 0; k < n; ++k) {
    lambda[k] = axis.dot(members[k]->base_from_flange.translation() - mean);
  }
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return lambda[x] < lambda[y]; });
  // a_k(s) = p_k(+1) + (s - 1) h_k e_n: only the normal coordinate depends on the sign.
  std::vector<Eigen::Vector3d> plus(n), b(n);
  std::vector<double> h(n);
  for (size_t k = 0; k < n; ++k) {
    CenterObservation o = *members[k];
    o.side = 1;
    plus[k] = o.SensorCenter(radius);
    h[k] = plus[k][o.normal_axis] - o.circle_center[o.normal_axis];
    b[k] = -members[k]->base_from_flange.translation();
  }
  auto point = [&](size_t k, int sign) {
    Eigen::Vector3d a = plus[k];
    if (sign < 0) a[members[k]->normal_axis] -= 2.0 * h[k];
    return a;
  };
  auto feasible = [&](size_t k, int sign) { return !fixed[k] || sign == members[k]->side; };

  std::vector<int> best(n, 1);
  double best_cost = INFINITY;
  for (int first : {-1, 1}) {
    // Split 0: every sample has sign -first; then move the samples across one by one.
    std::vector<int> signs(n, -first);
    RigidFitSums sums;
    int infeasible = 0;
    for (size_t k = 0; k < n; ++k) {
      sums.Add(point(k, signs[k]), b[k], 1.0);
      infeasible += !feasible(k, signs[k]);
    }
    for (size_t split = 0; split <= n; ++split) {
      if (split > 0) {
        const size_t k = order[split - 1];
        infeasible -= !feasible(k, signs[k]);
        sums.Add(point(k, signs[k]), b[k], -1.0);
        signs[k] = first;
        sums.Add(point(k, signs[k]), b[k], 1.0);
        infeasible += !feasible(k, signs[k]);
      }
      if (infeasible > 0) continue;
      const double cost = sums.Cost();
      if (cost < best_cost) {
        best_cost = cost;
        best = signs;
      }
    }
  }
  if (!std::isfinite(best_cost)) {
    // Fixed signs contradict every split: start from them.
    for (size_t k = 0; k < n; ++k) best[k] = fixed[k] ? members[k]->side : 1;
  }
  RigidFitSums sums;
  for (size_t k = 0; k < n; ++k) sums.Add(point(k, best[k]), b[k], 1.0);
  best_cost = sums.Cost();
  for (int sweep = 0; sweep < 3; ++sweep) {
    bool improved = false;
    for (size_t k = 0; k < n; ++k) {
      if (fixed[k]) continue;
      sums.Add(point(k, best[k]), b[k], -1.0);
      sums.Add(point(k, -best[k]), b[k], 1.0);
      const double cost = sums.Cost();
      if (cost < best_cost * (1.0 - 1e-9)) {
        best[k] = -best[k];
        best_cost = cost;
        improved = true;
      } else {
        sums.Add(point(k, -best[k]), b[k], -1.0);
        sums.Add(point(k, best[k]), b[k], 1.0);
      }
    }
    if (!improved) break;
  }
  return best;
}

// Rotation stage cost of a set of signs across groups (Horn residual of the paper's eq. 7).
double RotationCost(const std::vector<CenterObservation>& obs, const std::vector<double>& weights,
                    double radius, bool* mirrored) {
  std::map<int, std::vector<size_t>> groups;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (weights[i] > 0 && obs[i].group >= 0) groups[obs[i].group].push_back(i);
  }
  std::vector<Eigen::Vector3d> as, bs;
  for (const auto& [g, members] : groups) {
    if (members.size() < 2) continue;
    const Eigen::Matrix3d rbar = obs[members[0]].base_from_flange.linear();
    Eigen::Vector3d pm = Eigen::Vector3d::Zero(), bm = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> p, b;
    for (size_t i : members) {
      p.push_back(obs[i].SensorCenter(radius));
      b.push_back(-rbar.transpose() * obs[i].base_from_flange.translation());
      pm += p.back();
      bm += b.back();
    }
    pm /= static_cast<double>(p.size());
    bm /= static_cast<double>(p.size());
    for (size_t k = 0; k < p.size(); ++k) {
      as.push_back(p[k] - pm);
      bs.push_back(b[k] - bm);
    }
  }
  if (as.size() < 3) return 0.0;
  const Eigen::Matrix3d r = HornRotation(as, bs, mirrored);
  double cost = 0.0;
  for (size_t k = 0; k < as.size(); ++k) cost += (r * as[k] - bs[k]).squaredNorm();
  return cost;
}

}  // namespace

void InferInitialSides(std::vector<CenterObservation>* observations,
                       const std::vector<double>& weights, const std::vector<bool>& side_fixed,
                       double radius, std::vector<std::string>* warnings) {
  std::vector<CenterObservation>& obs = *observations;
  std::map<int, std::vector<size_t>> groups;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (weights[i] > 0 && obs[i].group >= 0) groups[obs[i].group].push_back(i);
  }
  // 1. Within each translation group, up to a flip of the whole group.
  std::vector<int> flippable;  // Groups whose signs are all inferred.
  for (const auto& [g, members] : groups) {
    if (members.size() < 2) continue;
    std::vector<const CenterObservation*> m;
    std::vector<bool> fixed;
    bool any_fixed = false;
    for (size_t i : members) {
      m.push_back(&obs[i]);
      fixed.push_back(side_fixed[i]);
      any_fixed = any_fixed || side_fixed[i];
    }
    const std::vector<int> signs = InferGroupSigns(m, fixed, radius);
    for (size_t k = 0; k < members.size(); ++k) obs[members[k]].side = signs[k];
    if (!any_fixed) flippable.push_back(g);
  }
  // 2. Across groups: the flips that make the rotation stage fit best (a wrong flip mirrors a
  // group's motion, which no rotation can match).
  if (!flippable.empty()) {
    const size_t count = std::min<size_t>(flippable.size(), 12);
    double best_cost = INFINITY;
    unsigned best_mask = 0;
    for (unsigned mask = 0; mask < (1u << count); ++mask) {
      for (size_t k = 0; k < count; ++k) {
        if (mask & (1u << k)) {
          for (size_t i : groups[flippable[k]]) obs[i].side = -obs[i].side;
        }
      }
      bool mirrored = false;
      const double cost = RotationCost(obs, weights, radius, &mirrored);
      if (!mirrored && cost < best_cost) {
        best_cost = cost;
        best_mask = mask;
      }
      for (size_t k = 0; k < count; ++k) {
        if (mask & (1u << k)) {
          for (size_t i : groups[flippable[k]]) obs[i].side = -obs[i].side;
        }
      }
    }
    for (size_t k = 0; k < count; ++k) {
      if (best_mask & (1u << k)) {
        for (size_t i : groups[flippable[k]]) obs[i].side = -obs[i].side;
      }
    }
  }
  bool mirrored = false;
  RotationCost(obs, weights, radius, &mirrored);
  if (mirrored) {
    throw CalibrationError(
        "the sphere-centre signs give a mirrored frame (det R = -1): check the samples' side "
        "fields in session.json and the order of profile_axes");
  }
  // 3. Lone samples (and everything, when there are no translation groups): from a preliminary
  // solution, iterated until the signs settle.
  std::vector<size_t> lone;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (side_fixed[i]) continue;
    const bool in_group =
        obs[i].group >= 0 && groups.count(obs[i].group) && groups[obs[i].group].size() >= 2;
    if (!in_group) lone.push_back(i);
  }
  if (lone.empty()) return;
  bool have_groups = false;
  for (const auto& [g, members] : groups) have_groups = have_groups || members.size() >= 2;
  if (have_groups) {
    // The translation groups give a solution without the lone samples; it predicts their signs.
    std::vector<double> group_weights = weights;
    for (size_t i : lone) group_weights[i] = 0.0;
    try {
      const HandEyeSolution s = SolvePaper(obs, group_weights, radius);
      for (size_t i : lone) obs[i].side = PredictedSide(obs[i], s);
    } catch (const CalibrationError&) {
      have_groups = false;
    }
  }
  if (!have_groups) {
    // No groups: greedy sign flips that lower the closed form's residual (zero for consistent
    // noise-free signs), from all + and from all -, keeping the better.
    double best_cost = INFINITY;
    std::vector<int> best_signs;
    for (int start : {1, -1}) {
      for (size_t i : lone) obs[i].side = start;
      double cost = ClosedFormResidual(obs, weights, radius);
      for (int sweep = 0; sweep < 4 && lone.size() <= 400; ++sweep) {
        bool improved = false;
        for (size_t i : lone) {
          obs[i].side = -obs[i].side;
          const double trial = ClosedFormResidual(obs, weights, radius);
          if (trial < cost * (1.0 - 1e-9)) {
            cost = trial;
            improved = true;
          } else {
            obs[i].side = -obs[i].side;
          }
        }
        if (!improved) break;
      }
      // The first start is kept when neither gives a finite residual (too few samples used:
      // the solver reports the cause).
      if (best_signs.empty() || cost < best_cost ||
          (!std::isfinite(best_cost) && std::isfinite(cost))) {
        best_cost = cost;
        best_signs.clear();
        for (size_t i : lone) best_signs.push_back(obs[i].side);
      }
    }
    for (size_t k = 0; k < lone.size(); ++k) obs[lone[k]].side = best_signs[k];
  }
  // Then let the closed form over everything settle the signs.
  for (int iteration = 0; iteration < 5; ++iteration) {
    HandEyeSolution s;
    try {
      s = SolveClosedForm(obs, weights, radius);
    } catch (const CalibrationError&) {
      return;  // CheckMotion and the solver report the cause.
    }
    bool changed = false;
    for (size_t i : lone) {
      const int side = PredictedSide(obs[i], s);
      changed = changed || side != obs[i].side;
      obs[i].side = side;
    }
    if (!changed) return;
  }
  warnings->push_back("the signs of the lone samples did not settle in 5 iterations");
}

namespace {

// A side pattern scored by a re-fit of the centre model: from `start` and, for patterns that
// move many sides at once, also from the closed form of the pattern itself.
CentreModel Refit(const std::vector<CenterObservation>& obs, const std::vector<double>& weights,
                  double radius, const HandEyeSolution& start, bool also_closed_form,
                  const CentreModelOptions& options) {
  CentreModel best = FitCentreModel(obs, weights, radius, start, options);
  if (also_closed_form) {
    try {
      const HandEyeSolution cf = SolveClosedForm(obs, weights, radius);
      if (cf.flange_from_sensor.matrix().allFinite() && cf.sphere_center.allFinite()) {
        CentreModel m = FitCentreModel(obs, weights, radius, cf, options);
        if (m.ok && (!best.ok || m.cost < best.cost)) best = m;
      }
    } catch (const CalibrationError&) {
    }
  }
  return best;
}

struct Candidate {
  std::vector<size_t> flips;  // Observations whose side this candidate flips.
  bool whole = false;         // Many sides at once: also re-fit from its own closed form.
  double quick = 0.0;         // Cost change at the fixed solution.
  bool always = false;        // Re-fitted whatever the budget (the whole-pattern moves).
};

}  // namespace

SideSearchResult SearchSides(const std::vector<CenterObservation>& observations,
                             const std::vector<double>& weights,
                             const std::vector<bool>& side_fixed, double radius,
                             const HandEyeSolution& start, const SideSearchOptions& search) {
  std::vector<CenterObservation> obs = observations;
  SideSearchResult out;
  const size_t n = obs.size();
  std::vector<size_t> free;
  for (size_t i = 0; i < n; ++i) {
    if (weights[i] > 0 && !side_fixed[i]) free.push_back(i);
  }
  // The scale every pattern is scored at: what the start's residuals show, never below the
  // prior (scored at the prior, 1 mm of robot error would make every pattern an outlier).
  CentreModelOptions options = search.model;
  // Many free samples: the search runs on an even subsample of the used ones (every k-th), and
  // every other free side is the one its solution predicts better; the scoring and the
  // ambiguity test below then see all. Each re-fit of the search costs a pass over every
  // sample: 10^4 samples took 24 s of search, 10^5 would take minutes.
  const bool subsampled =
      search.max_search_samples > 0 && free.size() > static_cast<size_t>(search.max_search_samples);
  HandEyeSolution scored_from = start;
  if (subsampled) {
    const size_t stride = (free.size() + search.max_search_samples - 1) / search.max_search_samples;
    // Every stride-th free sample, and every stride-th of those with a fixed side.
    std::vector<double> sub_weights(n, 0.0);
    size_t k_free = 0, k_fixed = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!(weights[i] > 0)) continue;
      size_t& k = side_fixed[i] ? k_fixed : k_free;
      if (k++ % stride == 0) sub_weights[i] = weights[i];
    }
    SideSearchOptions inner = search;
    inner.max_search_samples = 0;
    inner.max_flip_refit_samples = -1;  // Only its sides and model are used.
    const SideSearchResult sub = SearchSides(obs, sub_weights, side_fixed, radius, start, inner);
    if (sub.model.ok) {
      scored_from = sub.model.solution;
      CentreModelOptions scale = search.model;
      scale.robot_sigma_mm = std::max(scale.robot_sigma_mm, RobustRobotSigma(sub.model, scale));
      for (size_t i : free) {
        if (sub_weights[i] > 0) {
          obs[i].side = sub.sides[i];
          continue;
        }
        double z[2];
        for (int side : {1, -1}) {
          CenterObservation o = obs[i];
          o.side = side;
          const CentreModel::Term t = ModelTerm(o, radius, scored_from, scale);
          z[side > 0 ? 0 : 1] = t.e.dot(t.w * t.e);
        }
        obs[i].side = z[0] <= z[1] ? 1 : -1;
      }
    }
  }
  CentreModel current = FitCentreModelAtDataScale(obs, weights, radius, scored_from, &options);
  const double k2 = options.cauchy_sigma * options.cauchy_sigma;

  auto flip = [&](const std::vector<size_t>& which) {
    for (size_t i : which) obs[i].side = -obs[i].side;
  };
  // Cost change of flipping `which` with the solution held.
  auto quick = [&](const std::vector<size_t>& which) {
    double delta = 0.0;
    for (size_t i : which) {
      CenterObservation o = obs[i];
      o.side = -o.side;
      CentreModel::Term t = ModelTerm(o, radius, current.solution, options);
      t.w *= weights[i];
      delta += CauchyRho(t.e.dot(t.w * t.e), k2) - CauchyRho(current.z[i], k2);
    }
    return delta;
  };

  if (!free.empty() && current.ok && !subsampled) {
    // Candidate moves: all free sides +, all -, each group's free sides flipped, each single.
    std::map<int, std::vector<size_t>> groups;
    for (size_t i : free) {
      if (obs[i].group >= 0) groups[obs[i].group].push_back(i);
    }
    for (int move = 0; move < search.max_moves; ++move) {
      std::vector<Candidate> candidates;
      for (int sign : {1, -1}) {
        Candidate c;
        for (size_t i : free) {
          if (obs[i].side != sign) c.flips.push_back(i);
        }
        c.whole = c.always = true;
        if (!c.flips.empty()) candidates.push_back(c);
      }
      candidates.push_back({free, true, 0.0, true});  // Every free side flipped.
      // Group flips: all re-fitted up to max_group_refits groups; beyond, the best at the
      // fixed solution (10^5 samples in 150 groups: 150 re-fits of 10^5 samples a move).
      std::vector<Candidate> group_moves;
      for (const auto& [g, members] : groups) {
        if (members.size() >= 2) group_moves.push_back({members, true, quick(members), false});
      }
      if (group_moves.size() > static_cast<size_t>(std::max(0, search.max_group_refits))) {
        std::stable_sort(group_moves.begin(), group_moves.end(),
                         [](const Candidate& a, const Candidate& b) { return a.quick < b.quick; });
        group_moves.resize(static_cast<size_t>(std::max(0, search.max_group_refits)));
      }
      for (Candidate& c : group_moves) c.always = true;
      candidates.insert(candidates.end(), group_moves.begin(), group_moves.end());
      // Many samples: each barely moves the solution, so the single flips that lower the cost
      // at the fixed solution are taken together, as one candidate.
      const bool batch = free.size() > 60;
      if (batch) {
        Candidate c;
        for (size_t i : free) {
          if (quick({i}) < 0.0) c.flips.push_back(i);
        }
        c.whole = c.always = true;
        if (!c.flips.empty()) candidates.push_back(c);
      } else {
        for (size_t i : free) candidates.push_back({{i}, false, 0.0});
      }
      for (Candidate& c : candidates) c.quick = c.always ? 0.0 : quick(c.flips);
      // Whole-pattern candidates are always re-fitted; the rest best first, up to the budget.
      std::stable_sort(candidates.begin(), candidates.end(),
                       [](const Candidate& a, const Candidate& b) {
                         if (a.always != b.always) return a.always;
                         return a.quick < b.quick;
                       });
      double best_cost = current.cost;
      int best = -1;
      CentreModel best_model;
      int refits = 0;
      for (size_t k = 0; k < candidates.size(); ++k) {
        const Candidate& c = candidates[k];
        // Single flips beyond the budget (the worst at the fixed solution) are not re-fitted.
        if (!c.always && refits >= search.refits_per_round) continue;
        ++refits;
        flip(c.flips);
        CentreModel m = Refit(obs, weights, radius, current.solution, c.whole, options);
        flip(c.flips);
        // A move must gain at least half a unit of whitened squared residual: smaller gains
        // are noise, and chasing them costs a re-fit each.
        if (m.ok && m.cost < best_cost - std::max(0.5, 1e-6 * best_cost)) {
          best_cost = m.cost;
          best = static_cast<int>(k);
          best_model = m;
        }
      }
      if (best < 0) break;
      flip(candidates[best].flips);
      current = best_model;
      // A better pattern shows the noise better: score on at the smaller scale it shows (a
      // wrong start inflates the scale until every pattern fits).
      const double sigma = RobustRobotSigma(current, search.model);
      if (sigma < options.robot_sigma_mm * 0.95) {
        options.robot_sigma_mm = sigma;
        options.robot_sigma_deg =
            search.model.robot_sigma_deg * sigma / search.model.robot_sigma_mm;
        current = FitCentreModel(obs, weights, radius, current.solution, options);
      }
    }
    // The samples the noise cannot decide: both sides fit. Search their patterns exhaustively.
    std::vector<size_t> undecided;
    for (size_t i : free) {
      if (current.z[i] > search.both_fit_chi2) continue;
      CenterObservation o = obs[i];
      o.side = -o.side;
      CentreModel::Term t = ModelTerm(o, radius, current.solution, options);
      t.w *= weights[i];
      if (t.e.dot(t.w * t.e) <= search.both_fit_chi2) undecided.push_back(i);
    }
    if (undecided.size() >= 2) {
      // Keep those whose flip changes the cost most: they matter most.
      std::sort(undecided.begin(), undecided.end(),
                [&](size_t a, size_t b) { return quick({a}) > quick({b}); });
      // 2^N re-fits of n samples each: N shrinks as the session grows (10 at 30 samples, 5 at
      // 3000).
      size_t limit = static_cast<size_t>(std::clamp(search.max_exhaustive, 0, 20));
      while (limit > 1 && (static_cast<double>(1u << limit) * static_cast<double>(n)) > 1e5) {
        --limit;
      }
      undecided.resize(std::min(undecided.size(), limit));
      const std::vector<int> base_sides = [&] {
        std::vector<int> v;
        for (size_t i : undecided) v.push_back(obs[i].side);
        return v;
      }();
      double best_cost = current.cost;
      unsigned best_mask = 0;
      CentreModel best_model = current;
      for (unsigned mask = 1; mask < (1u << undecided.size()); ++mask) {
        for (size_t k = 0; k < undecided.size(); ++k) {
          obs[undecided[k]].side = (mask & (1u << k)) ? -base_sides[k] : base_sides[k];
        }
        CentreModel m = FitCentreModel(obs, weights, radius, current.solution, options);
        if (m.ok && m.cost < best_cost - std::max(0.5, 1e-6 * best_cost)) {
          best_cost = m.cost;
          best_mask = mask;
          best_model = m;
        }
      }
      for (size_t k = 0; k < undecided.size(); ++k) {
        obs[undecided[k]].side = (best_mask & (1u << k)) ? -base_sides[k] : base_sides[k];
      }
      current = best_model;
    }
  }

  out.sides.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out.sides[i] = obs[i].side;
    out.changed += obs[i].side != observations[i].side;
  }
  if (search.max_flip_refit_samples < 0) {
    out.model = current;
    return out;
  }
  out.ambiguous.assign(n, false);
  out.flip_shift_sigma.assign(n, 0.0);
  size_t used = 0;
  for (size_t i = 0; i < n; ++i) used += weights[i] > 0;
  const int max_exact = static_cast<int>(std::min<size_t>(
      20, static_cast<size_t>(search.max_flip_refit_samples) / std::max<size_t>(used, 1)));
  // Ambiguity: both sides fit, and the choice moves the hand-eye by more than its sigma. The
  // shift is first estimated by one Gauss-Newton step (d theta = -H^-1 J_i^T W_i d e_i), and
  // re-fitted where that estimate is within a factor two of mattering.
  const Eigen::Matrix<double, 6, 1> sigma = current.HandEyeSigma();
  const Eigen::Matrix<double, 9, 9> h_inverse =
      current.information.ldlt().solve(Eigen::Matrix<double, 9, 9>::Identity());
  int exact = 0;
  for (size_t i : free) {
    if (!current.ok || !h_inverse.allFinite()) break;
    {
      CenterObservation o = obs[i];
      o.side = -o.side;
      const CentreModel::Term t = ModelTerm(o, radius, current.solution, options);
      const Eigen::Matrix<double, 9, 1> d = -h_inverse * current.terms[i].j.transpose() *
                                            current.terms[i].w * (t.e - current.terms[i].e);
      double shift = 0.0;
      for (int k = 0; k < 6; ++k) {
        shift =
            std::max(shift, std::abs(d[k] * (k < 3 ? kRadToDeg : 1.0)) / std::max(sigma[k], 1e-9));
      }
      out.flip_shift_sigma[i] = shift;
      if (shift < 0.5 * search.ambiguous_shift_sigma || current.z[i] > search.both_fit_chi2) {
        continue;
      }
      if (++exact > max_exact) {
        // Beyond the re-fit budget the one-step estimate stands.
        CenterObservation f = obs[i];
        f.side = -f.side;
        CentreModel::Term tf = ModelTerm(f, radius, current.solution, options);
        tf.w *= weights[i];
        out.ambiguous[i] =
            tf.e.dot(tf.w * tf.e) <= search.both_fit_chi2 && shift > search.ambiguous_shift_sigma;
        continue;
      }
    }
    obs[i].side = -obs[i].side;
    const CentreModel m = FitCentreModel(obs, weights, radius, current.solution, options);
    CentreModel::Term t = ModelTerm(obs[i], radius, m.solution, options);
    obs[i].side = -obs[i].side;
    if (!m.ok) continue;
    t.w *= weights[i];
    out.flip_shift_sigma[i] =
        MoveOf(current.solution.flange_from_sensor, m.solution.flange_from_sensor, sigma).sigmas;
    const bool both_fit =
        current.z[i] <= search.both_fit_chi2 && t.e.dot(t.w * t.e) <= search.both_fit_chi2;
    out.ambiguous[i] = both_fit && out.flip_shift_sigma[i] > search.ambiguous_shift_sigma;
  }
  out.model = current;
  return out;
}

}  // namespace spherecal
