#include "core/diagnosis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <Eigen/QR>

#include "core/evaluation.h"
#include "core/hand_eye.h"

namespace spherecal {
namespace {

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c, d);
  return buffer;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The median of a chi distribution with 3 dof: sqrt of chi²_3's median 2.366.
constexpr double kChi3Median = 1.5382;

// The coordinate-wise median of `points`.
Eigen::Vector3d MedianPoint(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    v.reserve(points.size());
    for (const Eigen::Vector3d& p : points) v.push_back(p[k]);
    if (v.size() == 2) {
      m[k] = 0.5 * (v[0] + v[1]);
    } else {
      m[k] = Median(v);
    }
  }
  return m;
}

// CentreOffsets of `centres` (per sample of `result`; those without an arc ignored).
CentreOffsets Offsets(const CalibrationResult& result,
                      const std::vector<Eigen::Vector3d>& centres) {
  CentreOffsets out;
  const size_t n = centres.size();
  std::map<std::string, std::vector<Eigen::Vector3d>> members;
  std::vector<Eigen::Vector3d> all;
  for (size_t i = 0; i < n; ++i) {
    if (result.samples[i].status != SampleStatus::kUsed) continue;
    members[result.samples[i].group].push_back(centres[i]);
    all.push_back(centres[i]);
  }
  std::map<std::string, Eigen::Vector3d> group_reference;
  for (const auto& [name, points] : members) {
    if (points.size() >= 2) group_reference[name] = MedianPoint(points);
  }
  const Eigen::Vector3d all_reference =
      all.empty() ? result.solution.sphere_center : MedianPoint(all);
  out.reference.assign(n, all_reference);
  out.offset_mm.assign(n, 0.0);
  std::vector<double> grouped, lone;
  for (size_t i = 0; i < n; ++i) {
    const SampleResult& s = result.samples[i];
    const auto g = group_reference.find(s.group);
    if (g != group_reference.end()) out.reference[i] = g->second;
    if (!s.arc.ok) continue;
    out.offset_mm[i] = (centres[i] - out.reference[i]).norm();
    if (s.status == SampleStatus::kUsed) {
      (g != group_reference.end() ? grouped : lone).push_back(out.offset_mm[i]);
    }
  }
  out.group_sigma_mm = Median(grouped) / kChi3Median;
  out.lone_sigma_mm = lone.size() >= 3 ? Median(lone) / kChi3Median : out.group_sigma_mm;
  if (grouped.empty()) out.group_sigma_mm = out.lone_sigma_mm;
  return out;
}

// Used samples per group name.
std::map<std::string, int> UsedPerGroup(const CalibrationResult& result) {
  std::map<std::string, int> used;
  for (const GroupStats& g : result.groups) used[g.name] = g.used;
  return used;
}

Eigen::Matrix3d BaseFromSensorRotation(const Session& session, const CalibrationResult& result,
                                       size_t i) {
  return (session.samples[i].base_from_flange * result.solution.flange_from_sensor).linear();
}

// The residual sums of squares of `y` regressed on `a` (columns), by a pivoting QR.
double Rss(const Eigen::MatrixXd& a, const Eigen::VectorXd& y) {
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::VectorXd x = qr.solve(y);
  return (y - a * x).squaredNorm();
}

struct ShapeTest {
  double share = 0.0, f = 0.0, rss = 0.0;
  bool significant = false;
};

}  // namespace

std::string DiagnosisKindName(DiagnosisKind kind) {
  switch (kind) {
    case DiagnosisKind::kNone:
      return "none";
    case DiagnosisKind::kNoArc:
      return "no arc";
    case DiagnosisKind::kNotOnSphere:
      return "not on the sphere";
    case DiagnosisKind::kSShape:
      return "S-shaped";
    case DiagnosisKind::kWShape:
      return "W-shaped";
    case DiagnosisKind::kSide:
      return "side";
    case DiagnosisKind::kRadius:
      return "radius or scale";
    case DiagnosisKind::kPose:
      return "pose";
    case DiagnosisKind::kSideAmbiguous:
      return "side ambiguous";
    case DiagnosisKind::kInfluence:
      return "influence";
    case DiagnosisKind::kOutsideWindow:
      return "outside window";
    case DiagnosisKind::kOperator:
      return "operator";
  }
  return "none";
}

double StudentTQuantile(double dof, double p) {
  const double z = NormalQuantile(p);
  const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2;
  const double g1 = (z3 + z) / 4.0;
  const double g2 = (5.0 * z5 + 16.0 * z3 + 3.0 * z) / 96.0;
  const double g3 = (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / 384.0;
  return z + g1 / dof + g2 / (dof * dof) + g3 / (dof * dof * dof);
}

DiagnosisScale ComputeDiagnosisScale(const Session& session, const CalibrationResult& result,
                                     const DiagnosisOptions& options) {
  DiagnosisScale scale;
  const size_t n = std::min(session.samples.size(), result.samples.size());
  std::vector<double> rms;
  std::vector<Eigen::Vector3d> centres(n, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < n; ++i) {
    const SampleResult& s = result.samples[i];
    if (!s.arc.ok) continue;
    rms.push_back(s.arc.rms);
    centres[i] = s.center_base;
  }
  scale.arc_noise_mm = Median(rms);
  scale.centres = Offsets(result, centres);

  // The verdict's radius check (calibration.cc Assess): the data's radius against the one used.
  const double used_radius = result.solution.sphere_radius;
  const double shift = result.radius_from_data_mm - used_radius;
  const VerdictOptions& vo = options.verdict;
  if (result.radius_from_data_sigma_mm > 0 && std::abs(shift) > vo.radius_floor_mm &&
      std::abs(shift) > vo.radius_warn_sigma * result.radius_from_data_sigma_mm) {
    scale.radius_shift_mm = shift;
    // Every centre at the depth the data's radius gives.
    const int normal = session.NormalAxis();
    for (size_t i = 0; i < n; ++i) {
      const SampleResult& s = result.samples[i];
      if (!s.arc.ok) continue;
      const double dh = PlaneDepth(result.radius_from_data_mm, s.arc.radius) -
                        PlaneDepth(used_radius, s.arc.radius);
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[normal] = s.side * dh;
      centres[i] += BaseFromSensorRotation(session, result, i) * e;
    }
    scale.radius_corrected = Offsets(result, centres);
  }
  return scale;
}

SampleDiagnosis DiagnoseSample(const Session& session, const CalibrationResult& result,
                               const DiagnosisScale& scale, size_t index,
                               const DiagnosisOptions& options) {
  SampleDiagnosis d;
  if (index >= result.samples.size() || index >= session.samples.size()) return d;
  const SampleResult& s = result.samples[index];
  const Sample& sample = session.samples[index];
  d.operator_rejected = s.status == SampleStatus::kOperator;
  const double alpha = options.false_alarm;
  const auto finish = [&](DiagnosisKind kind, const std::string& text, bool problem) {
    d.kind = kind;
    d.problem = problem;
    d.text =
        (d.operator_rejected && kind != DiagnosisKind::kOperator ? "operator-rejected; " : "") +
        text;
    return d;
  };

  // 1. No arc.
  if (!s.arc.ok) {
    std::string why = s.arc.reason.empty() ? s.reason : s.arc.reason;
    const std::string prefix = "arc fit failed: ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    return finish(DiagnosisKind::kNoArc, "no arc: " + why, false);
  }

  // 2-3. The arc's residuals: the best of the two shapes (F-tests of sin 2τ, S, and cos 2τ, W,
  // on top of what a circle absorbs), then the noise left after it against the session's.
  const int m = static_cast<int>(s.arc.inliers.size());
  bool indexed = true;  // The inliers index this session's profile (not another's result).
  for (int k : s.arc.inliers) {
    indexed = indexed && k >= 0 && k < static_cast<int>(sample.profile.size());
  }
  ShapeTest st, wt;
  double rss0 = 0.0;
  if (m >= 12 && indexed) {
    std::vector<Eigen::Vector2d> u(m);
    Eigen::VectorXd y(m);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k = 0; k < m; ++k) {
      const Eigen::Vector2d p = sample.profile[s.arc.inliers[k]] - s.arc.center;
      y[k] = p.norm() - s.arc.radius;
      u[k] = p.normalized();
      mean += u[k];
    }
    const Eigen::Vector2d mid = mean.norm() > 1e-12 ? mean.normalized() : Eigen::Vector2d(1, 0);
    Eigen::MatrixXd a(m, 4);
    std::vector<double> tau(m);
    for (int k = 0; k < m; ++k) {
      tau[k] = std::atan2(mid.x() * u[k].y() - mid.y() * u[k].x(), mid.dot(u[k]));
      a(k, 0) = 1.0;
      a(k, 1) = std::cos(tau[k]);
      a(k, 2) = std::sin(tau[k]);
      a(k, 3) = 0.0;
    }
    rss0 = Rss(a.leftCols(3), y);
    const double f_limit = std::pow(StudentTQuantile(m - 4, 1.0 - alpha / 2.0), 2);
    const auto test = [&](bool odd) {
      for (int k = 0; k < m; ++k) a(k, 3) = odd ? std::sin(2.0 * tau[k]) : std::cos(2.0 * tau[k]);
      const double rss1 = Rss(a, y);
      ShapeTest t;
      if (!(rss0 > 0)) return t;
      t.rss = rss1;
      t.share = std::max(0.0, (rss0 - rss1) / rss0);
      t.f = rss1 > 0 ? (rss0 - rss1) / (rss1 / (m - 4)) : INFINITY;
      t.significant = t.f > f_limit && t.share >= options.shape_min_share;
      return t;
    };
    st = test(true);
    wt = test(false);
    d.s_share = st.share;
    d.s_f = std::min(st.f, 1e12);
    d.w_share = wt.share;
    d.w_f = std::min(wt.f, 1e12);
  }
  const bool shaped = st.significant || wt.significant;
  const bool odd = st.significant && (!wt.significant || st.share >= wt.share);
  const ShapeTest& shape = odd ? st : wt;
  if (scale.arc_noise_mm > 0) {
    // The RMS without the shape, if one is significant.
    const double rms = shaped && m > 0 ? std::sqrt(shape.rss / m) : s.arc.rms;
    d.noise_ratio = rms / scale.arc_noise_mm;
    const double dof = std::max(1, m - (shaped ? 4 : 3));
    const double limit = Chi2Quantile(dof, 1.0 - alpha) / dof;
    if (d.noise_ratio * d.noise_ratio > limit && d.noise_ratio > options.noise_ratio) {
      return finish(DiagnosisKind::kNotOnSphere,
                    Fmt("arc residual %.3f mm, %.1f× the session's noise (%.3f mm) → not on "
                        "the sphere (edge, reflection, dirt)",
                        rms, d.noise_ratio, scale.arc_noise_mm),
                    true);
    }
  }
  if (shaped) {
    return finish(odd ? DiagnosisKind::kSShape : DiagnosisKind::kWShape,
                  std::string(odd ? "S" : "W") +
                      Fmt("-shaped arc residuals (%.0f%% of their variance, %.4f mm) → sensor "
                          "calibration (scale or skew between its axes)",
                          100.0 * shape.share, std::sqrt(shape.share * rss0 / m)),
                  true);
  }

  // 4-6. The centre: its offset from its reference against the centres' scatter and its own
  // arc's variance.
  CenterObservation o;
  o.circle_center = session.SensorPoint(s.arc.center);
  o.circle_radius = s.arc.radius;
  o.circle_covariance = SampleCircleCovariance(session, s.arc);
  o.normal_axis = session.NormalAxis();
  o.side = s.side;
  const double own = o.SensorCenterCovariance(result.solution.sphere_radius).trace();
  const std::map<std::string, int> used = UsedPerGroup(result);
  const auto g = used.find(s.group);
  const bool grouped = g != used.end() && g->second >= 2;
  const auto variance_of = [&](const CentreOffsets& c, double floor) {
    const double spread = std::max(floor, grouped ? c.group_sigma_mm : c.lone_sigma_mm);
    return 3.0 * spread * spread + own;
  };
  const double limit = Chi2Quantile(3, 1.0 - alpha);
  const double fits = Chi2Quantile(3, options.fits_level);
  const CentreOffsets& c = scale.centres;
  const double variance = variance_of(c, result.robot_sigma_from_data_mm);
  if (index < c.offset_mm.size() && variance > 0) {
    const double offset = c.offset_mm[index];
    d.offset_mm = offset;
    d.centre_q = 3.0 * offset * offset / variance;
    Eigen::Vector3d flip = s.center_sensor;
    flip[o.normal_axis] = -flip[o.normal_axis];
    const Eigen::Vector3d flipped =
        sample.base_from_flange * (result.solution.flange_from_sensor * flip);
    const double flipped_offset = (flipped - c.reference[index]).norm();
    d.flipped_q = 3.0 * flipped_offset * flipped_offset / variance;
    const std::string side = s.side > 0 ? "+" : "−";
    const std::string other = s.side > 0 ? "−" : "+";
    const std::string from = grouped ? " off its group's median" : " off the median centre";
    // 4. Side.
    if (d.centre_q > limit && d.flipped_q < fits) {
      const std::string whose = s.side_from_operator ? "set by the operator"
                                : s.side_inferred    ? "inferred"
                                                     : "recorded in session.json";
      return finish(DiagnosisKind::kSide,
                    Fmt("centre %.2f mm", offset) + from + " with its side " + side + " (" + whose +
                        "); the other side " + other +
                        Fmt(" fits %.0f× better (%.3f mm off) → side problem",
                            offset / std::max(flipped_offset, 1e-6), flipped_offset),
                    true);
    }
    // 5. Radius or sensor scale: against the scatter the centres keep at the data's radius.
    const CentreOffsets& rc = scale.radius_corrected;
    if (scale.radius_shift_mm != 0 && index < rc.offset_mm.size()) {
      const double v = variance_of(rc, 0.0);
      const double corrected = rc.offset_mm[index];
      const double q = v > 0 ? 3.0 * offset * offset / v : 0.0;
      if (q > limit && (3.0 * corrected * corrected / v < fits || corrected <= 0.5 * offset)) {
        return finish(
            DiagnosisKind::kRadius,
            Fmt("centre %.2f mm", offset) + from +
                Fmt(", %.2f mm at the radius the data give (%.3f mm, used %.3f mm; ", corrected,
                    result.radius_from_data_mm, result.solution.sphere_radius) +
                Fmt("plane %.1f mm from the centre) → radius or sensor scale",
                    PlaneDepth(result.solution.sphere_radius, s.arc.radius)),
            true);
      }
    }
    // 6. Pose.
    if (d.centre_q > limit) {
      const bool swapped = s.reason.find("swapped files?") != std::string::npos;
      return finish(DiagnosisKind::kPose,
                    Fmt("arc fits to %.3f mm but its centre is %.2f mm", s.arc.rms, offset) + from +
                        Fmt(" (ΔD %.2f mm, ", s.delta_d) +
                        Fmt("%.0fσ of the centres' scatter) → ", std::sqrt(d.centre_q)) +
                        (swapped ? "its profile belongs to another pose (swapped files?)"
                                 : "pose problem (its pose, or which profile goes with it)"),
                    true);
    }
  }

  // 7. Side ambiguous.
  const double fail_sigma = options.verdict.influence_fail_sigma;
  if (s.side_ambiguous &&
      (s.status == SampleStatus::kSolveRejected || s.side_flip_shift_sigma > fail_sigma)) {
    return finish(DiagnosisKind::kSideAmbiguous,
                  Fmt("side ambiguous: both sides fit and the choice moves the hand-eye %.1fσ "
                      "→ set its side (or measure with the plane further from the centre)",
                      s.side_flip_shift_sigma),
                  true);
  }
  // 8. The result rests on it.
  if (s.status == SampleStatus::kUsed && s.influence_sigma > fail_sigma) {
    return finish(DiagnosisKind::kInfluence,
                  s.influence_sigma >= 1e6
                      ? std::string("without it the hand-eye is undetermined → the result rests "
                                    "on it (add poses at other orientations)")
                      : Fmt("leaving it out moves the hand-eye %.1fσ → the result rests on it "
                            "(add poses at other orientations)",
                            s.influence_sigma),
                  true);
  }
  // 9-10. Decisions.
  if (s.status == SampleStatus::kOutsideWindow) {
    return finish(DiagnosisKind::kOutsideWindow, "outside the r/R window (" + s.reason + ")",
                  false);
  }
  if (d.operator_rejected) return finish(DiagnosisKind::kOperator, "operator-rejected", false);
  return d;
}

std::vector<SampleDiagnosis> DiagnoseSamples(const Session& session,
                                             const CalibrationResult& result,
                                             const DiagnosisOptions& options) {
  const DiagnosisScale scale = ComputeDiagnosisScale(session, result, options);
  std::vector<SampleDiagnosis> out(result.samples.size());
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = DiagnoseSample(session, result, scale, i, options);
  }
  return out;
}

}  // namespace spherecal
