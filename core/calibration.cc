#include "core/calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "core/error.h"
#include "core/methods.h"
#include "core/parallel.h"
#include "core/signs.h"

namespace spherecal {

// `advise`: an unsolvable window says which would do; `assess`: the verdict (Assess);
// `ratio_radius_mm`: the radius r/R and the window are taken against (0: the certified one).
CalibrationResult CalibrateImpl(const Session& session, const std::vector<ArcFit>& arcs,
                                const CalibrationOptions& options, bool advise, bool assess = true,
                                double ratio_radius_mm = 0.0);

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// Samples of the largest linearised influence whose leave-one-out is re-fitted (Assess).
constexpr size_t kExactLeaveOneOut = 5;

void ThrowIfCancelled(const CalibrationOptions& options) {
  if (options.cancel != nullptr && options.cancel->load()) throw SolveCancelled();
}

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// The reason of a sample outside the r/R window.
std::string OutsideWindowReason(double r_over_R, const std::array<double, 2>& window) {
  return Fmt("r/R %.3f outside [%.2f, %.2f]", r_over_R, window[0], window[1]);
}

// What Solve() uses as its robust loss, for people: "huber at 3 sigma", "none".
std::string LossDescription(const CalibrationOptions& o) {
  const MethodInfo* m = &InfoOf(o.method);
  if (!m->default_loss) return "";
  const std::string loss = RobustLossName(o.robust_loss ? *o.robust_loss : *m->default_loss);
  if (loss == "none") return "none";
  const double scale =
      o.robust_scale_sigma > 0 ? o.robust_scale_sigma : m->default_loss_scale_sigma;
  return loss + Fmt(" at %g sigma", scale);
}

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * kRadToDeg;
}

struct Prepared {
  std::vector<CenterObservation> obs;
  std::vector<double> weights;  // 0 for samples not used.
  std::vector<bool> side_given;
  std::vector<std::string> groups;  // Effective group names.
};

// Warnings an operator should act on: groups that disagree, samples far off the others.
// Warnings of one kind are merged into one, with the worst examples (issue 15: 45 lines of
// group pairs buried what mattered).
void AddConsistencyWarnings(CalibrationResult* result) {
  std::vector<const BetweenGroups*> disagree;
  std::map<std::string, int> members;
  for (const GroupStats& g : result->groups) members[g.name] = g.used;
  for (const BetweenGroups& b : result->between_groups) {
    // Only translation groups: a single-pose sample is judged by its own dD below.
    if (b.delta_d > 2.0 && members[b.a] > 1 && members[b.b] > 1) disagree.push_back(&b);
  }
  std::sort(disagree.begin(), disagree.end(),
            [](const BetweenGroups* a, const BetweenGroups* b) { return a->delta_d > b->delta_d; });
  if (disagree.size() == 1) {
    result->warnings.push_back("groups " + disagree[0]->a + " and " + disagree[0]->b +
                               Fmt(" disagree by %.2f mm", disagree[0]->delta_d) +
                               ": check the group assignment, the sides and the poses");
  } else if (!disagree.empty()) {
    std::string worst;
    for (size_t k = 0; k < disagree.size() && k < 3; ++k) {
      worst += (k ? ", " : "") + disagree[k]->a + "-" + disagree[k]->b +
               Fmt(" %.2f mm", disagree[k]->delta_d);
    }
    result->warnings.push_back(std::to_string(disagree.size()) +
                               " pairs of groups disagree by more than 2 mm (worst: " + worst +
                               "): check the group assignment, the sides and the poses");
  }
  std::vector<double> dd;
  for (const SampleResult& s : result->samples) {
    if (s.status == SampleStatus::kUsed) dd.push_back(s.delta_d);
  }
  if (dd.size() < 4) return;
  std::nth_element(dd.begin(), dd.begin() + dd.size() / 2, dd.end());
  const double median = std::max(dd[dd.size() / 2], 1e-3);
  std::vector<const SampleResult*> far;
  for (const SampleResult& s : result->samples) {
    if (s.status == SampleStatus::kUsed && s.delta_d > 5.0 * median && s.delta_d > 0.2) {
      far.push_back(&s);
    }
  }
  std::sort(far.begin(), far.end(),
            [](const SampleResult* a, const SampleResult* b) { return a->delta_d > b->delta_d; });
  if (far.size() == 1) {
    result->warnings.push_back("sample " + far[0]->id +
                               Fmt(": dD %.3f mm is %.0fx the median; review it", far[0]->delta_d,
                                   far[0]->delta_d / median));
  } else if (!far.empty()) {
    std::string worst;
    for (size_t k = 0; k < far.size() && k < 3; ++k) {
      worst += (k ? ", " : "") + far[k]->id + Fmt(" %.3f mm", far[k]->delta_d);
    }
    result->warnings.push_back(std::to_string(far.size()) +
                               Fmt(" samples have a dD above 5x the median (%.3f mm): ", median) +
                               worst + (far.size() > 3 ? ", ...; review them" : "; review them"));
  }
}

// Data that cannot be one sphere seen by one sensor (a wrong radius, convention, unit or
// profile axis) still "solve", to centres scattered over centimetres: refuse them rather than
// return a hand-eye with a huge sigma. The threshold, a median Delta D above 15% of R (at least
// 2 mm), is ~100x what a real cell shows (0.02-1 mm) and far below what such errors give
// (a radius 40% too small: ~100 mm).
void CheckGrossInconsistency(const CalibrationResult& result, double radius) {
  std::vector<double> dd;
  for (const SampleResult& s : result.samples) {
    if (s.status == SampleStatus::kUsed) dd.push_back(s.delta_d);
  }
  if (dd.size() < 4) return;
  std::nth_element(dd.begin(), dd.begin() + dd.size() / 2, dd.end());
  const double median = dd[dd.size() / 2];
  const double limit = std::max(0.15 * radius, 2.0);
  if (median > limit) {
    throw CalibrationError(
        Fmt("the sphere centres of the used samples disagree (median dD %.1f "
            "mm, more than %.1f mm): the data do not show one sphere of "
            "radius %.3f mm; check sphere.radius in session.json, the pose "
            "convention and units, and the profile axes",
            median, limit, radius));
  }
}

// Weak-motion checks before solving: names the motion to add.
void CheckMotion(const Prepared& prep, Method method, std::vector<std::string>* warnings,
                 const std::string& why_unused = "") {
  std::vector<Eigen::Matrix3d> orientations;
  int used = 0;
  for (size_t i = 0; i < prep.obs.size(); ++i) {
    if (!(prep.weights[i] > 0)) continue;
    ++used;
    const Eigen::Matrix3d& r = prep.obs[i].base_from_flange.linear();
    bool known = false;
    for (const auto& o : orientations) known = known || RotationAngleDeg(o, r) < 1.0;
    if (!known) orientations.push_back(r);
  }
  if (used < 4) {
    throw CalibrationError("only " + std::to_string(used) +
                           " usable samples; at least 4 are needed (10 or more per orientation "
                           "recommended)" +
                           (why_unused.empty() ? std::string() : "; " + why_unused));
  }
  if (orientations.size() < 2) {
    throw CalibrationError(
        "all usable samples share one flange orientation, so the sensor's position on the "
        "flange is unobservable; add poses rotated by >= 15 deg about two different axes");
  }
  // Rotation axes (flange frame) of the orientation changes.
  std::vector<Eigen::Vector3d> axes;
  double max_angle = 0.0;
  for (size_t a = 0; a < orientations.size(); ++a) {
    for (size_t b = a + 1; b < orientations.size(); ++b) {
      const Eigen::AngleAxisd aa(orientations[a].transpose() * orientations[b]);
      max_angle = std::max(max_angle, aa.angle() * kRadToDeg);
      if (aa.angle() * kRadToDeg > 2.0) axes.push_back(aa.axis());
    }
  }
  bool two_axes = false;
  for (size_t a = 0; a < axes.size() && !two_axes; ++a) {
    for (size_t b = a + 1; b < axes.size() && !two_axes; ++b) {
      two_axes = axes[a].cross(axes[b]).norm() > std::sin(10.0 / kRadToDeg);
    }
  }
  if (axes.empty()) {
    throw CalibrationError(
        Fmt("the flange orientations differ by %.2f deg at most, so the sensor's "
            "position is unobservable; add poses rotated by >= 15 deg about "
            "two different axes",
            max_angle));
  }
  if (!two_axes) {
    // Name the sensor axis most perpendicular to the one rotation axis, in flange terms.
    const Eigen::Vector3d& axis = axes.front();
    int best = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(axis[k]) < std::abs(axis[best])) best = k;
    }
    throw CalibrationError(Fmt("every orientation change is a rotation about one axis (flange "
                               "direction %.2f %.2f %.2f), so the translation along it is "
                               "unobservable; add a pose rotated about the flange's ",
                               axis.x(), axis.y(), axis.z()) +
                           AxisName(best) + " axis by >= 15 deg");
  }
  if (max_angle < 10.0 && warnings) {
    warnings->push_back(
        Fmt("the flange orientations differ by %.1f deg at most: the sensor's "
            "position is weakly determined; rotations of >= 15 deg are recommended",
            max_angle));
  }
  const MethodInfo* info = &InfoOf(method);
  if (info->needs_translation_groups) {
    bool any_group = false;
    std::map<int, int> counts;
    for (size_t i = 0; i < prep.obs.size(); ++i) {
      if (prep.weights[i] > 0 && prep.obs[i].group >= 0)
        any_group = ++counts[prep.obs[i].group] >= 2 || any_group;
    }
    if (!any_group) {
      throw CalibrationError(
          "the paper method needs translation groups (2 or more samples at one flange "
          "orientation); none has enough usable samples");
    }
  }
}

bool ArcIsFinite(const ArcFit& fit) {
  return fit.center.allFinite() && std::isfinite(fit.radius) && std::isfinite(fit.rms) &&
         std::isfinite(fit.span_deg);
}

// The first value of `result` that would be written and is not finite, named for a person;
// empty when every value is finite.
std::string FirstNonFinite(const CalibrationResult& result) {
  const HandEyeSolution& s = result.solution;
  if (!s.flange_from_sensor.matrix().allFinite()) return "the hand-eye";
  if (!s.sphere_center.allFinite() || !std::isfinite(s.sphere_radius)) return "the sphere";
  if (!result.std_translation_mm.allFinite() || !result.std_rotation_deg.allFinite() ||
      !result.std_center_mm.allFinite() || !std::isfinite(result.std_radius_mm)) {
    return "the standard deviations";
  }
  for (const GroupStats& g : result.groups) {
    if (!g.mean.allFinite() || !std::isfinite(g.sigma)) return "group " + g.name;
  }
  for (const BetweenGroups& b : result.between_groups) {
    if (!std::isfinite(b.delta_d)) return "Delta D between " + b.a + " and " + b.b;
  }
  for (const SampleResult& r : result.samples) {
    if (!ArcIsFinite(r.arc) || !r.center_sensor.allFinite() || !r.center_base.allFinite() ||
        !std::isfinite(r.delta_d) || !std::isfinite(r.r_over_R) || !std::isfinite(r.weight)) {
      return "sample " + r.id;
    }
  }
  return "";
}

// The linear start of the refining solvers: the paper's method where translation groups
// exist, the closed form otherwise.
HandEyeSolution LinearStart(const Prepared& prep, double radius) {
  bool have_groups = false;
  {
    std::map<int, int> counts;
    for (size_t i = 0; i < prep.obs.size(); ++i) {
      if (prep.weights[i] > 0 && prep.obs[i].group >= 0)
        have_groups = ++counts[prep.obs[i].group] >= 2 || have_groups;
    }
  }
  try {
    if (have_groups) return SolvePaper(prep.obs, prep.weights, radius);
  } catch (const CalibrationError&) {
  }
  return SolveClosedForm(prep.obs, prep.weights, radius);
}

// The start, robust to gross outliers: least squares has no breakdown point, and three corrupt
// profiles of 30 (centres 200 mm off) turned the start, then the side search and the solve,
// into "the data do not show one sphere" (issue 20 #11). Samples whose centre under the start
// lies beyond max(5x the median distance, 2 mm) from its sphere centre are left out of the
// start, the worst first, at most a fifth, and only while the rest still determine a start.
// The samples' weights in the solve are not changed: the robust solve and the outlier check
// judge them from a start that is right.
HandEyeSolution StartSolution(const Prepared& prep, double radius,
                              std::vector<size_t>* left_out_samples = nullptr) {
  HandEyeSolution start = LinearStart(prep, radius);
  int used = 0;
  for (double w : prep.weights) used += w > 0;
  // The start's weights; the observations are copied (with their arc points) only when a
  // round leaves some out, which a session without gross outliers never does.
  std::vector<double> weights = prep.weights;
  int left_out = 0;
  for (int round = 0; round < 4; ++round) {
    std::vector<std::pair<double, size_t>> d;
    for (size_t i = 0; i < prep.obs.size(); ++i) {
      if (!(weights[i] > 0)) continue;
      const CenterObservation& o = prep.obs[i];
      d.emplace_back((o.base_from_flange * (start.flange_from_sensor * o.SensorCenter(radius)) -
                      start.sphere_center)
                         .norm(),
                     i);
    }
    if (d.size() < 5) break;
    std::vector<std::pair<double, size_t>> sorted = d;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(5.0 * sorted[sorted.size() / 2].first, 2.0);
    std::sort(d.rbegin(), d.rend());
    std::vector<double> next = weights;
    int dropped = 0;
    for (const auto& [distance, i] : d) {
      if (distance <= limit || 5 * (left_out + dropped + 1) > used) break;
      next[i] = 0.0;
      ++dropped;
    }
    if (dropped == 0) break;
    try {
      Prepared trimmed = prep;
      trimmed.weights = next;
      CheckMotion(trimmed, Method::kEiv, nullptr);
      start = LinearStart(trimmed, radius);
    } catch (const CalibrationError&) {
      break;
    }
    weights = std::move(next);
    left_out += dropped;
  }
  if (left_out_samples) {
    left_out_samples->clear();
    for (size_t i = 0; i < prep.obs.size(); ++i) {
      if (prep.weights[i] > 0 && !(weights[i] > 0)) left_out_samples->push_back(i);
    }
  }
  return start;
}

HandEyeSolution Solve(const Prepared& prep, double radius, const CalibrationOptions& options) {
  const Method m = options.method;
  if (m == Method::kPaper) return SolvePaper(prep.obs, prep.weights, radius);
  const HandEyeSolution start = StartSolution(prep, radius);
  if (m == Method::kClosedForm) return SolveClosedForm(prep.obs, prep.weights, radius);
  if (m == Method::kJoint) {
    PointFitOptions po;
    po.estimate_radius = options.estimate_radius;
    po.refine.cancel = options.cancel;
    po.refine.iterations = options.iterations;
    if (options.max_iterations > 0) po.refine.max_iterations = options.max_iterations;
    if (options.robust_loss) po.loss = *options.robust_loss;
    if (options.robust_scale_sigma > 0) {
      po.loss_scale_mm = options.robust_scale_sigma * po.point_sigma_mm;
    }
    return SolvePointFit(prep.obs, prep.weights, radius, start, po);
  }
  EivOptions eo;
  eo.robot_position_sigma_mm = options.robot_accuracy_mm;
  eo.robot_orientation_sigma_deg = options.robot_accuracy_deg;
  eo.estimate_radius = options.estimate_radius;
  eo.refine.cancel = options.cancel;
  eo.refine.iterations = options.iterations;
  if (options.max_iterations > 0) eo.refine.max_iterations = options.max_iterations;
  if (options.robust_loss) eo.loss = *options.robust_loss;
  if (options.robust_scale_sigma > 0) eo.loss_scale = options.robust_scale_sigma;
  return SolveEiv(prep.obs, prep.weights, radius, start, eo);
}

// Why samples are not used, counted per reason with the first example: "28 arc fits failed
// (x01: ...), 2 outside the r/R window"; and a hint when every arc is far smaller than R.
std::string WhyUnused(const CalibrationResult& result, double radius) {
  std::map<SampleStatus, std::pair<int, std::string>> count;
  int small = 0, arcs = 0;
  for (const SampleResult& s : result.samples) {
    if (s.arc.ok) {
      ++arcs;
      small += s.arc.radius < 0.05 * radius;
    }
    if (s.status == SampleStatus::kUsed) continue;
    auto& [n, first] = count[s.status];
    if (n++ == 0) first = s.id + ": " + s.reason;
  }
  std::string out;
  const std::pair<SampleStatus, const char*> names[] = {
      {SampleStatus::kFitFailed, "arc fits failed"},
      {SampleStatus::kOutsideWindow, "outside the r/R window"},
      {SampleStatus::kOperator, "rejected by the operator"},
      {SampleStatus::kSolveRejected, "left out by the solve"}};
  for (const auto& [status, name] : names) {
    const auto it = count.find(status);
    if (it == count.end()) continue;
    out += (out.empty() ? "" : ", ") + std::to_string(it->second.first) + " " + name + " (" +
           it->second.second.substr(0, 120) + ")";
  }
  if (arcs > 0 && small == arcs) {
    out += (out.empty() ? "" : "; ") +
           Fmt("every arc is below 5%% of the radius %.3f mm: check the units of the profiles "
               "(metres read as millimetres?) and sphere.radius",
               radius);
  }
  return out;
}

// Two outliers whose profiles fit each other's poses: the profile files were swapped (or the
// pairing of poses and profiles is off there). Each is told which sample its profile fits, as
// "the sphere centre is N sigma off" alone sends the operator to re-measure good data. A
// profile "fits" a pose when the centre it gives there is within 4x the RMS centre distance of
// the used samples (at least 0.1 mm) of the solution's sphere centre, the side as predicted.
void NameSwappedProfiles(const Prepared& prep, const HandEyeSolution& sol,
                         CalibrationResult* result) {
  const size_t n = prep.obs.size();
  const auto distance = [&](size_t pose, size_t profile) {
    CenterObservation o = prep.obs[profile];
    o.base_from_flange = prep.obs[pose].base_from_flange;
    o.side = PredictedSide(o, sol);
    return (o.base_from_flange * (sol.flange_from_sensor * o.SensorCenter(sol.sphere_radius)) -
            sol.sphere_center)
        .norm();
  };
  std::vector<size_t> outliers;
  double sum = 0.0;
  int used = 0;
  for (size_t i = 0; i < n; ++i) {
    if (prep.weights[i] > 0) {
      const double d = distance(i, i);
      sum += d * d;
      ++used;
    } else if (result->samples[i].reason.rfind("outlier", 0) == 0) {
      outliers.push_back(i);
    }
  }
  // Pairs are compared: beyond 200 outliers the data have a bigger problem than a swap.
  if (used == 0 || outliers.size() < 2 || outliers.size() > 200) return;
  const double fits = std::max(0.1, 4.0 * std::sqrt(sum / used));
  std::vector<bool> named(n, false);
  for (size_t a = 0; a < outliers.size(); ++a) {
    for (size_t b = a + 1; b < outliers.size(); ++b) {
      const size_t i = outliers[a], j = outliers[b];
      if (named[i] || named[j] || distance(i, j) > fits || distance(j, i) > fits) continue;
      named[i] = named[j] = true;
      SampleResult& si = result->samples[i];
      SampleResult& sj = result->samples[j];
      result->warnings.push_back("the profiles of samples " + si.id + " and " + sj.id +
                                 " look swapped: each fits the other's pose; check the pairing "
                                 "of poses and profile files");
      si.reason += "; its profile fits the pose of " + sj.id + " (swapped files?)";
      sj.reason += "; its profile fits the pose of " + si.id + " (swapped files?)";
    }
  }
}

// The median arc-fit RMS of the samples with an arc, mm (0 if none).
double MedianArcRms(const CalibrationResult& result) {
  std::vector<double> rms;
  for (const SampleResult& s : result.samples) {
    if (s.arc.ok) rms.push_back(s.arc.rms);
  }
  if (rms.empty()) return 0.0;
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  return rms[rms.size() / 2];
}

// For an outlier's reason: its arc fit, when it is far worse than the session's (an arc found
// in random points or in another object's profile: 16 of 300 points at 5x the noise).
std::string PoorArcNote(const ArcFit& arc, double median_rms) {
  if (!arc.ok || !(median_rms > 0) || arc.rms < 3.0 * median_rms) return "";
  return Fmt("; its arc fit is poor (RMS %.3f mm against the session's median %.3f mm, %.0f of ",
             arc.rms, median_rms, arc.arc_points) +
         std::to_string(arc.points) + " points on the arc): a corrupt or foreign profile?";
}

SideSearchOptions SearchOptions(const CalibrationOptions& options) {
  SideSearchOptions search;
  search.model.robot_sigma_mm = options.robot_accuracy_mm;
  search.model.robot_sigma_deg = options.robot_accuracy_deg;
  search.model.cancel = options.cancel;
  return search;
}

std::string SampleList(const std::vector<std::string>& ids, size_t shown = 3) {
  std::string out;
  for (size_t k = 0; k < ids.size() && k < shown; ++k) out += (k ? ", " : "") + ids[k];
  if (ids.size() > shown) out += " and " + std::to_string(ids.size() - shown) + " more";
  return out;
}

// The verdict and the diagnostics behind it (verdict.h), from the final sides and solution.
void Assess(const Prepared& prep, double radius, const CalibrationOptions& options,
            CalibrationResult* result) {
  const VerdictOptions& vo = options.verdict;
  Verdict& v = result->verdict;
  const size_t n = prep.obs.size();
  const MethodInfo& info = InfoOf(options.method);
  result->sigma_includes_robot = info.calibrated_sigma && result->has_std;
  // The centre model at the robot scale the residuals show.
  CentreModelOptions mo = SearchOptions(options).model;
  const CentreModel m =
      FitCentreModelAtDataScale(prep.obs, prep.weights, radius, result->solution, &mo);
  const double robot_sigma = mo.robot_sigma_mm;
  result->robot_sigma_from_data_mm = robot_sigma;
  // The sigma the influence is measured in: the result's where it has one.
  Eigen::Matrix<double, 6, 1> sigma = m.HandEyeSigma();
  if (result->has_std) {
    for (int k = 0; k < 3; ++k) {
      sigma[k] = std::max(sigma[k], result->std_rotation_deg[k]);
      sigma[3 + k] = std::max(sigma[3 + k], result->std_translation_mm[k]);
    }
  }
  result->judged_sigma = sigma;
  // Leave-one-out, linearised: d theta_i = (H - J_i^T W_i J_i)^-1 J_i^T W_i e_i.
  std::vector<std::pair<double, std::string>> influential;
  int used = 0;
  double chi2 = 0.0;
  std::vector<std::pair<double, size_t>> shifts;  // (linearised shift in sigma, sample).
  for (size_t i = 0; i < n; ++i) {
    if (!(prep.weights[i] > 0) || !m.ok) continue;
    ++used;
    chi2 += m.z[i];
    const CentreModel::Term& t = m.terms[i];
    const Eigen::Matrix<double, 9, 9> h = m.information - t.j.transpose() * t.w * t.j;
    const Eigen::Matrix<double, 9, 1> d = h.ldlt().solve(t.j.transpose() * t.w * t.e);
    double shift = 0.0;
    for (int k = 0; k < 6 && d.allFinite(); ++k) {
      const double value = std::abs(d[k]) * (k < 3 ? kRadToDeg : 1.0);
      shift = std::max(shift, value / std::max(sigma[k], 1e-9));
    }
    if (!d.allFinite()) shift = INFINITY;
    shifts.push_back({shift, i});
  }
  // The most influential samples are re-fitted without them (the centre model iterated to
  // convergence, robust weights and all): one linearised step misjudges a sample on which a
  // direction of the hand-eye rests. A sample without which the hand-eye is undetermined (a
  // singular step or information, or a re-fit whose sigma is 10x the model's) is undetermined:
  // the re-fit barely moves along a direction the data do not see, which would look like no
  // influence at all.
  std::sort(shifts.rbegin(), shifts.rend());
  const Eigen::Isometry3d& with_all = m.solution.flange_from_sensor;
  const Eigen::Matrix<double, 6, 1> full_sigma = m.HandEyeSigma();
  size_t refits = 0;
  for (size_t r = 0; r < shifts.size() && refits < kExactLeaveOneOut; ++r) {
    if (!std::isfinite(shifts[r].first) || shifts[r].first >= 1e6) continue;
    ++refits;
    ThrowIfCancelled(options);
    std::vector<double> without = prep.weights;
    without[shifts[r].second] = 0.0;
    const CentreModel loo = FitCentreModel(prep.obs, without, radius, m.solution, mo);
    if (!loo.ok) continue;
    // Without it the information is singular (its normalised smallest eigenvalue vanishes;
    // the covariance from it is then garbage, even zero), or its sigma grows tenfold.
    const Eigen::Matrix<double, 9, 1> scale =
        loo.information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> loo_eig(
        scale.asDiagonal() * loo.information * scale.asDiagonal());
    const Eigen::Matrix<double, 6, 1> loo_sigma = loo.HandEyeSigma();
    if (loo_eig.info() != Eigen::Success || !(loo_eig.eigenvalues().minCoeff() > 1e-9) ||
        !loo_sigma.allFinite() || (loo_sigma.array() > 10.0 * full_sigma.array()).any()) {
      shifts[r].first = INFINITY;
      continue;
    }
    const double shift = MoveOf(with_all, loo.solution.flange_from_sensor, sigma).sigmas;
    if (std::isfinite(shift)) shifts[r].first = shift;
  }
  for (const auto& [shift, i] : shifts) {
    result->samples[i].influence_sigma = std::isfinite(shift) ? std::min(shift, 1e6) : 1e6;
    if (shift > vo.influence_warn_sigma) influential.push_back({shift, result->samples[i].id});
  }
  result->chi2 = chi2;
  result->chi2_dof = std::max(1, 3 * used - 9);
  if (m.ok && used > 0) result->checks.push_back("influence");
  if (m.ok && used > 4) result->checks.push_back("chi^2");
  std::sort(influential.rbegin(), influential.rend());
  std::vector<std::string> fail_ids, warn_ids;
  for (const auto& [shift, id] : influential) {
    (shift > vo.influence_fail_sigma ? fail_ids : warn_ids).push_back(id);
  }
  if (!fail_ids.empty()) {
    v.Add(VerdictLevel::kFail,
          "leaving out " + SampleList(fail_ids) +
              (influential.front().first >= 1e6
                   ? std::string(" leaves the hand-eye undetermined: the result rests on ")
                   : Fmt(" moves the hand-eye by %.1f sigma: the result rests on ",
                         influential.front().first)) +
              (fail_ids.size() == 1 ? "one sample" : "a few samples") +
              "; re-measure it, reject it, or add poses at other orientations");
  } else if (!warn_ids.empty()) {
    v.Add(VerdictLevel::kWarn,
          Fmt("leaving out one sample moves the hand-eye by up to %.1f sigma (",
              influential.front().first) +
              SampleList(warn_ids) + "): add poses at other orientations to steady it");
  }
  // The chi^2 test of the centres' scatter against the model at the robust scale: heavy
  // tails (a few centres far off the rest) where the model says Gaussian.
  const double chi2_limit = Chi2Quantile(result->chi2_dof, vo.chi2_level);
  if (used > 4 && chi2 > chi2_limit) {
    // Name the samples that contribute most.
    std::vector<std::pair<double, std::string>> share;
    for (size_t i = 0; i < n; ++i) {
      if (prep.weights[i] > 0 && m.ok) share.push_back({m.z[i], result->samples[i].id});
    }
    std::sort(share.rbegin(), share.rend());
    std::string worst;
    for (size_t k = 0; k < share.size() && k < 3; ++k) {
      worst += (k ? ", " : "") + share[k].second + Fmt(" %.0f", share[k].first);
    }
    v.Add(VerdictLevel::kFail,
          Fmt("the sphere centres scatter inconsistently with one sphere seen through one "
              "hand-eye (chi^2 %.0f for %.0f dof, %.0f at the limit",
              chi2, result->chi2_dof, chi2_limit) +
              Fmt(" of %.1f%%; largest: ", 100.0 * vo.chi2_level) + worst +
              "): check those samples' sides, poses and profiles, and the radius");
  }
  // Do the earlier and the later samples of the session agree (a sensor bumped, a sphere
  // knocked part-way through the measuring program)? A test per cause: the later part's
  // hand-eye alone moved (the sphere where it was), or its sphere centre alone. One cause is
  // tested with fewer degrees of freedom than both at once, so with more power (a 1 mm / 0.2 deg
  // bump passed 2 of 50 seeds tested as one 9-parameter move, 1 so). The hand-eye is tested
  // with a free offset per orientation (holds whatever the robot's error per orientation) and
  // with the robot's error at one orientation shared at the data's scale (stronger where that
  // model holds). Each test is at the level over its splits (Bonferroni, conservative:
  // neighbouring splits share most samples); the three are not corrected for, so a good cell
  // warns at most 3% of the time (none of the 250 good seeds of the README's table did). Fails
  // at the chi^2 level, warns at 99%.
  std::vector<SplitTest> split_tests;
  for (const SplitMoves moves : {SplitMoves::kHandEye, SplitMoves::kSphere}) {
    for (const double shared : {static_cast<double>(INFINITY), robot_sigma}) {
      // A sphere moved at a change of orientation is the robot's error there, which real
      // robots make alike at one orientation beyond the shared model (3 of 20 correlated-robot
      // good cells warned): the sphere is tested with free offsets only.
      if (moves == SplitMoves::kSphere && std::isfinite(shared)) continue;
      split_tests.push_back(
          TestSplits(m, prep.obs, prep.weights, shared, vo.chi2_level, 64, moves, 1));
    }
  }
  auto worst_above = [&](double level) -> const SplitTest* {
    const SplitTest* worst = nullptr;
    for (const SplitTest& t : split_tests) {
      if (!t.ok || !(t.chi2 > t.LimitAt(level))) continue;
      if (!worst || t.chi2 / t.LimitAt(level) > worst->chi2 / worst->LimitAt(level)) worst = &t;
    }
    return worst;
  };
  if (std::any_of(split_tests.begin(), split_tests.end(),
                  [](const SplitTest& t) { return t.ok; })) {
    result->checks.push_back("split");
  }
  const SplitTest* split = worst_above(vo.chi2_level);
  VerdictLevel split_level = VerdictLevel::kFail;
  if (!split) {
    split = worst_above(0.99);
    split_level = VerdictLevel::kWarn;
  }
  if (split) {
    const double shown_level = split_level == VerdictLevel::kFail ? vo.chi2_level : 0.99;
    size_t before = split->first_later;
    while (before > 0 && !(prep.weights[--before] > 0)) {
    }
    const double deg = 180.0 / 3.14159265358979323846;
    // The two causes are told apart poorly (within one orientation a hand-eye translation moves
    // every centre alike, as a sphere moved would): the move is named as tested, the question
    // asked is of both.
    const bool sensor = split->moves == SplitMoves::kHandEye;
    v.Add(split_level,
          "the samples from " + result->samples[split->first_later].id + " on and those up to " +
              result->samples[before].id + " do not fit one hand-eye and one sphere" +
              Fmt(" (chi^2 %.0f for %.0f dof, ", split->chi2, split->dof) +
              Fmt("%.0f at the limit of %.1f%% over ", split->LimitAt(shown_level),
                  100.0 * shown_level) +
              std::to_string(split->splits) + " splits; as a move of the later part's " +
              (sensor ? Fmt("hand-eye alone: %.2f mm / %.3f deg", split->delta.segment<3>(3).norm(),
                            split->delta.head<3>().norm() * deg)
                      : Fmt("sphere centre alone: %.2f mm", split->delta.tail<3>().norm())) +
              "): was the sensor or the sphere moved during the session? calibrate each part "
              "alone, or re-measure");
  }
  // The robot's scale against what the operator stated.
  if (robot_sigma > 3.0 * options.robot_accuracy_mm) {
    v.Add(VerdictLevel::kWarn,
          Fmt("the sphere centres scatter like a robot error of %.2f mm per pose, %.0fx the "
              "stated robot accuracy of ",
              robot_sigma, robot_sigma / options.robot_accuracy_mm) +
              Fmt("%.3f mm: the 1 sigma has been scaled to it; if the robot is that accurate, "
                  "check the poses, the sides and the radius",
                  options.robot_accuracy_mm));
  }
  // The radius the data give, as a diagnostic even when R is certified.
  if (!info.as_published) {
    try {
      EivOptions eo;
      eo.robot_position_sigma_mm = options.robot_accuracy_mm;
      eo.robot_orientation_sigma_deg = options.robot_accuracy_deg;
      eo.estimate_radius = true;
      eo.refine.cancel = options.cancel;
      if (info.method == Method::kEiv && result->solution.variance_factor > 0) {
        // At the robot scale the solve found, one re-linearisation: the radius and its sigma
        // agree with a full variance-component solve to 1e-5 mm, in a third of the iterations
        // (96 -> 35 at 3000 samples).
        eo.robot_position_sigma_mm *= result->solution.variance_factor;
        eo.robot_orientation_sigma_deg *= result->solution.variance_factor;
        eo.estimate_variance = false;
        eo.outer_iterations = 0;
        // The scale is the solve's under its loss: the same loss here.
        if (options.robust_loss) eo.loss = *options.robust_loss;
        if (options.robust_scale_sigma > 0) eo.loss_scale = options.robust_scale_sigma;
      }
      const HandEyeSolution r = SolveEiv(prep.obs, prep.weights, radius, result->solution, eo);
      if (r.covariance.rows() >= 10 && std::isfinite(r.covariance(9, 9))) {
        result->radius_from_data_mm = r.sphere_radius;
        result->radius_from_data_sigma_mm = std::sqrt(std::max(0.0, r.covariance(9, 9)));
      }
    } catch (const CalibrationError&) {
    }
  }
  if (result->radius_from_data_sigma_mm > 0) {
    result->checks.push_back("radius");
    const double diff = result->radius_from_data_mm - radius;
    const double z = std::abs(diff) / result->radius_from_data_sigma_mm;
    const std::string what =
        Fmt("the data give a sphere radius of %.3f +- %.3f mm where the certified one is ",
            result->radius_from_data_mm, result->radius_from_data_sigma_mm) +
        Fmt("%.3f mm (%.1f sigma): check sphere.radius in session.json and the profile scale "
            "(units, sensor calibration)",
            radius, z);
    if (std::abs(diff) > vo.radius_floor_mm && z > vo.radius_fail_sigma) {
      v.Add(VerdictLevel::kFail, what);
    } else if (std::abs(diff) > vo.radius_floor_mm && z > vo.radius_warn_sigma) {
      v.Add(VerdictLevel::kWarn, what);
    }
  }
  // The 1 sigma against the operator's target, or against 1 mm / 0.2 deg.
  if (result->has_std) {
    result->checks.push_back("1 sigma");
    const double st = result->std_translation_mm.maxCoeff();
    const double sr = result->std_rotation_deg.maxCoeff();
    const bool target = options.target_mm > 0 || options.target_deg > 0;
    const double tmm = options.target_mm > 0 ? options.target_mm : 1.0;
    const double tdeg = options.target_deg > 0 ? options.target_deg : 0.2;
    if (st > 5.0 || sr > 1.0) {
      v.Add(VerdictLevel::kFail,
            Fmt("the 1 sigma is %.2f mm / %.2f deg: the data do not determine the hand-eye; "
                "add samples at more orientations, with planes further from the centre",
                st, sr));
    } else if (st > tmm || sr > tdeg) {
      v.Add(target ? VerdictLevel::kFail : VerdictLevel::kWarn,
            Fmt("the 1 sigma is %.3f mm / %.3f deg, above the ", st, sr) +
                (target ? Fmt("target of %.3f mm / %.3f deg", tmm, tdeg)
                        : std::string("1 mm / 0.2 deg a tool frame needs")) +
                ": add samples at more orientations, with planes further from the centre");
    }
  } else if (options.target_mm > 0 || options.target_deg > 0) {
    v.Add(VerdictLevel::kFail, "the method " + result->method +
                                   " reports no uncertainty, so the target cannot be checked; "
                                   "use the default method eiv");
  }
  if (!result->sigma_includes_robot) {
    v.Add(VerdictLevel::kWarn,
          "the method " + result->method +
              (result->has_std ? " gives a 1 sigma of the sensor noise only (not the robot's error)"
                               : " reports no uncertainty") +
              "; the default method eiv gives a calibrated one");
  }
  // Samples the solve left out, and sides it could not decide.
  std::vector<std::string> ambiguous, kept_ambiguous;
  for (size_t i = 0; i < n; ++i) {
    const SampleResult& s = result->samples[i];
    if (s.status == SampleStatus::kSolveRejected && s.side_ambiguous) ambiguous.push_back(s.id);
    if (s.status == SampleStatus::kUsed && s.side_ambiguous &&
        s.side_flip_shift_sigma > vo.influence_fail_sigma) {
      kept_ambiguous.push_back(s.id);
    }
  }
  if (!kept_ambiguous.empty()) {
    v.Add(VerdictLevel::kFail,
          "the side of " + SampleList(kept_ambiguous) +
              " cannot be decided from the data and changes the result by more than 3 sigma: "
              "set it with --side ID=+ or ID=-, or re-measure with the plane further from the "
              "centre");
  }
  std::vector<std::string> outliers;
  for (const SampleResult& s : result->samples) {
    if (s.status == SampleStatus::kSolveRejected && s.reason.rfind("outlier", 0) == 0) {
      outliers.push_back(s.id);
    }
  }
  if (!outliers.empty()) {
    v.Add(VerdictLevel::kWarn,
          std::to_string(outliers.size()) + " sample" + (outliers.size() > 1 ? "s" : "") +
              " set aside as outliers, far outside the noise of the others (" +
              SampleList(outliers) + "): re-measure them or check their poses and profiles");
  }
  if (!ambiguous.empty()) {
    v.Add(VerdictLevel::kWarn,
          std::to_string(ambiguous.size()) + " sample" + (ambiguous.size() > 1 ? "s" : "") +
              " left out because the side is ambiguous (" + SampleList(ambiguous) +
              "): set the side with --side ID=+ or ID=- to use them");
  }
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const MethodInfo* info = &InfoOf(method);
  if (window) {
    const auto& w = *window;
    if (!(w[0] >= 0.0 && w[1] <= 1.0 && w[0] < w[1])) {
      return fail("window: expected 0 <= LO < HI <= 1");
    }
  }
  if (!(robot_accuracy_mm > 0 && robot_accuracy_mm < 100))
    return fail("robot-accuracy: mm must be in (0, 100)");
  if (!(robot_accuracy_deg > 0 && robot_accuracy_deg < 10))
    return fail("robot-accuracy: deg must be in (0, 10)");
  if (!(group_tolerance_deg > 0 && group_tolerance_deg < 10))
    return fail("group tolerance: expected (0, 10) deg");
  if (!(robust_scale_sigma >= 0 && robust_scale_sigma <= 100))
    return fail("robust-scale: expected 0 (the method's own) to 100 sigmas");
  if (!(max_iterations >= 0 && max_iterations <= 100000))
    return fail("max-iterations: expected 0 (the method's own) to 100000");
  if (estimate_radius && !info->can_estimate_radius)
    return fail("estimate-radius: not available with the " + info->name + " method");
  if (!(window_probe >= 0 && window_probe <= 0.5))
    return fail("window probe: expected 0 (none) to 0.5 of r/R");
  if (!(target_mm >= 0 && target_mm < 1000 && target_deg >= 0 && target_deg < 90)) {
    return fail("target: expected MM,DEG with 0 <= MM < 1000 and 0 <= DEG < 90 (0: none)");
  }
  if (!verdict.IsValid(error)) return false;
  return arc.IsValid(error);
}

bool Decisions::operator==(const Decisions& o) const {
  return method == o.method && window == o.window && estimate_radius == o.estimate_radius &&
         robust_loss == o.robust_loss && robust_scale_sigma == o.robust_scale_sigma &&
         robot_accuracy_mm == o.robot_accuracy_mm && robot_accuracy_deg == o.robot_accuracy_deg &&
         operator_rejected == o.operator_rejected && side_overrides == o.side_overrides &&
         target_mm == o.target_mm && target_deg == o.target_deg;
}

std::optional<std::array<double, 2>> ParseWindowSpec(const std::string& text) {
  if (text == "none") return std::nullopt;
  if (text == "paper") return std::array<double, 2>{0.6, 0.92};
  const size_t comma = text.find(',');
  double lo = 0, hi = 0;
  try {
    size_t a = 0, b = 0;
    if (comma == std::string::npos) throw std::invalid_argument("");
    lo = std::stod(text.substr(0, comma), &a);
    hi = std::stod(text.substr(comma + 1), &b);
    if (a != comma || b != text.size() - comma - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw InputError("--window: '" + text + "' is not LO,HI (e.g. 0.6,0.92), paper or none");
  }
  if (!(lo >= 0 && hi <= 1 && lo < hi)) {
    throw InputError("--window: '" + text + "': expected 0 <= LO < HI <= 1");
  }
  return std::array<double, 2>{lo, hi};
}

std::string SampleStatusName(SampleStatus status) {
  return status == SampleStatus::kUsed ? "used" : "rejected";
}

bool CalibrationResult::IsSolutionUsable() const {
  return used >= 4 && solution.flange_from_sensor.matrix().allFinite() &&
         solution.sphere_center.allFinite();
}

std::vector<std::string> EffectiveGroups(const Session& session, double tolerance_deg) {
  std::vector<std::string> names(session.samples.size());
  std::vector<std::pair<Eigen::Matrix3d, std::string>> clusters;
  for (size_t i = 0; i < session.samples.size(); ++i) {
    const Sample& s = session.samples[i];
    if (!s.group.empty()) {
      names[i] = s.group;
      continue;
    }
    const Eigen::Matrix3d r = s.base_from_flange.linear();
    for (const auto& [cr, name] : clusters) {
      if (RotationAngleDeg(cr, r) < tolerance_deg) {
        names[i] = name;
        break;
      }
    }
    if (names[i].empty()) {
      clusters.emplace_back(r, "g" + std::to_string(clusters.size() + 1));
      names[i] = clusters.back().second;
    }
  }
  return names;
}

Eigen::Matrix3d SampleCircleCovariance(const Session& session, const ArcFit& fit) {
  Eigen::Matrix3d cov = fit.covariance;
  if (session.profile_axes[0] > session.profile_axes[1]) {
    Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
    p(0, 1) = p(1, 0) = p(2, 2) = 1.0;
    cov = p * cov * p.transpose();
  }
  return cov;
}

std::vector<ArcFit> FitArcs(const Session& session, const ArcFitOptions& options) {
  // Each sample's fit is its own (FitArc is deterministic and thread-safe): on up to 4 threads,
  // a thread for every 4 samples at least (fewer do not pay for a thread).
  const size_t n = session.samples.size();
  std::vector<ArcFit> fits(n);
  RethrowFirst(ParallelFor(n, n < 8 ? 1 : std::min<size_t>(4, n / 4), [&](size_t i) {
    fits[i] = FitArc(session.samples[i].profile, session.sphere_radius_mm, options);
  }));
  return fits;
}

namespace {

// The narrowest widening of the window that makes the session solvable, as advice; r/R taken
// against `ratio_radius` (the radius the window was applied at).
std::string SuggestWindow(const Session& session, const std::vector<ArcFit>& arcs,
                          const CalibrationOptions& options, double ratio_radius) {
  const double lo = (*options.window)[0], hi = (*options.window)[1];
  std::vector<double> below = {lo}, above = {hi};
  for (size_t i = 0; i < arcs.size(); ++i) {
    if (!arcs[i].ok) continue;
    const double q = arcs[i].radius / ratio_radius;
    if (q < lo) below.push_back(std::floor(q * 100.0) / 100.0);
    if (q > hi) above.push_back(std::min(1.0, std::ceil(q * 100.0) / 100.0));
  }
  std::sort(below.rbegin(), below.rend());
  std::sort(above.begin(), above.end());
  below.erase(std::unique(below.begin(), below.end()), below.end());
  above.erase(std::unique(above.begin(), above.end()), above.end());
  // Candidates in order of how far they widen the window.
  std::vector<std::pair<double, std::array<double, 2>>> candidates;
  for (double l : below) {
    for (double h : above) {
      if (l == lo && h == hi) continue;
      candidates.push_back({(lo - l) + (h - hi), {l, h}});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  CalibrationOptions trial = options;
  trial.iterations = nullptr;  // Progress counts the solve asked for, not these trials.
  int attempts = 0;
  for (const auto& [width, window] : candidates) {
    if (++attempts > 40) break;
    ThrowIfCancelled(options);
    trial.window = window;
    try {
      CalibrateImpl(session, arcs, trial, false, false, ratio_radius);
      return Fmt("--window %.2f,%.2f would keep it solvable", window[0], window[1]);
    } catch (const CalibrationError&) {
    }
  }
  return "no wider window keeps it solvable; try --window none";
}

}  // namespace

Eigen::Matrix<double, 6, 1> WindowDifferenceSigma(const Eigen::Matrix<double, 6, 1>& sigma,
                                                  int used, int probe_used, int common) {
  // Samples of equal weight: one sample's variance is used * sigma^2, and the difference of the
  // estimates from sets A and B has (1/|A| + 1/|B| - 2 |A and B| / (|A| |B|)) times it (for
  // A inside B: 1/|A| - 1/|B|, Cov_small - Cov_large).
  const double a = std::max(1, used), b = std::max(1, probe_used);
  const double c = std::clamp(common, 0, std::min(used, probe_used));
  const double factor = 1.0 / a + 1.0 / b - 2.0 * c / (a * b);
  // The floor: the difference one sample of the larger set makes, 1 / (n (n - 1)).
  const double n = std::max(a, b);
  const double floor = 1.0 / (n * std::max(1.0, n - 1.0));
  return sigma * std::sqrt(a * std::max(factor, floor));
}

double WindowShiftLimitSigma(double level, int probes) {
  const int m = 6 * std::max(probes, 1);
  return NormalQuantile(1.0 - (1.0 - level) / (2.0 * m));
}

namespace {

// The result's stability under the r/R window (issue 15: moving the upper bound from 0.92 to
// 0.97 moved a hand-eye by 65 mm and flipped a side, unannounced): each bound moved by
// options.window_probe up and down and the result re-solved; the largest move of the hand-eye
// in the 1 sigma of the difference of the two (nested) solves goes to the result and, above
// its limit, to the verdict.
void AssessWindow(const Session& session, const std::vector<ArcFit>& arcs,
                  const CalibrationOptions& options, CalibrationResult* result) {
  const double ratio_radius = result->ratio_radius_mm;
  // The result's 1 sigma where it includes the robot's error (eiv), else the centre model's (a
  // sensor-noise-only sigma would make every move look large).
  Eigen::Matrix<double, 6, 1> sigma = result->judged_sigma;
  if (result->sigma_includes_robot) sigma << result->std_rotation_deg, result->std_translation_mm;
  if (!options.window || !(options.window_probe > 0) || !sigma.allFinite() ||
      !(sigma.minCoeff() > 0))
    return;
  const std::array<double, 2> window = *options.window;
  const Eigen::Isometry3d& base = result->solution.flange_from_sensor;
  double worst = 0.0, worst_in_result = 0.0;
  int solved = 0;
  std::string what;
  std::vector<std::string> unsolvable;  // Probes with too few samples to solve.
  for (int b = 0; b < 2; ++b) {
    for (double step : {-options.window_probe, options.window_probe}) {
      std::array<double, 2> moved = window;
      moved[b] = std::clamp(moved[b] + step, 0.0, 1.0);
      if (moved[b] == window[b] || !(moved[0] < moved[1])) continue;
      ThrowIfCancelled(options);
      CalibrationOptions trial = options;
      trial.window = moved;
      trial.iterations = nullptr;  // The window's probes are not the solve's iterations.
      CalibrationResult r;
      try {
        r = CalibrateImpl(session, arcs, trial, false, false, ratio_radius);
      } catch (const CalibrationError&) {
        // Not solvable with that bound: judged by the others, and said. A narrowing probe
        // (lower up, upper down) removes samples; a widening one adds them.
        const bool narrows = (b == 0) == (step > 0);
        unsolvable.push_back(std::string(b == 0 ? "lower" : "upper") +
                             Fmt(" bound %.3f", moved[b]) + (narrows ? "" : " (adds samples)"));
        continue;
      }
      ++solved;
      // The move's yardstick: the difference of the two sample sets at the result's scale (a
      // probe's own sigma would grow with the samples it admits that do not fit).
      int probe_used = 0, common = 0;
      for (size_t i = 0; i < r.samples.size() && i < result->samples.size(); ++i) {
        const bool in_probe = r.samples[i].status == SampleStatus::kUsed;
        probe_used += in_probe;
        common += in_probe && result->samples[i].status == SampleStatus::kUsed;
      }
      const Eigen::Matrix<double, 6, 1> difference =
          WindowDifferenceSigma(sigma, result->used, probe_used, common);
      const HandEyeMove move = MoveOf(base, r.solution.flange_from_sensor, difference);
      const double shift = move.sigmas;
      worst_in_result =
          std::max(worst_in_result, MoveOf(base, r.solution.flange_from_sensor, sigma).sigmas);
      const Eigen::Vector3d& dw = move.rotation_deg;
      const Eigen::Vector3d& dt = move.translation_mm;
      int sides = 0;
      for (size_t i = 0; i < r.samples.size() && i < result->samples.size(); ++i) {
        sides += r.samples[i].status == SampleStatus::kUsed &&
                 result->samples[i].status == SampleStatus::kUsed &&
                 r.samples[i].side != result->samples[i].side;
      }
      if (shift > worst || what.empty()) {
        worst = shift;
        what = std::string(b == 0 ? "lower" : "upper") +
               Fmt(" bound %.3f -> %.3f: %.2f mm / ", window[b], moved[b], dt.norm()) +
               Fmt("%.3f deg", dw.norm()) + Fmt(", %d samples in, ", probe_used - common) +
               Fmt("%d out", result->used - common) +
               (sides > 0
                    ? ", " + std::to_string(sides) + (sides > 1 ? " sides change" : " side changes")
                    : std::string());
      }
    }
  }
  if (what.empty()) {
    if (!unsolvable.empty()) {
      result->verdict.Add(VerdictLevel::kWarn,
                          "the r/R window's stability could not be judged: with a bound moved by " +
                              Fmt("%.2f", options.window_probe) +
                              " no solve succeeds; widen the window or add samples inside it");
    }
    return;
  }
  result->checks.push_back("r/R window");
  result->window_shift_sigma = std::min(worst, 1e6);
  result->window_shift_result_sigma = std::min(worst_in_result, 1e6);
  result->window_shift = what;
  if (!unsolvable.empty()) {
    std::string list;
    // One probe at a time: "lower bound 0.950 or upper bound 0.940", never read as one window.
    for (const std::string& u : unsolvable) list += (list.empty() ? "" : " or ") + u;
    result->window_shift += " (not solvable with the " + list + ")";
    result->verdict.Add(VerdictLevel::kWarn,
                        "with the r/R window's " + list +
                            " no solve succeeds: the result rests on the samples near that "
                            "bound; widen the window or add samples inside it");
  }
  // Each of the six parameters of each probe is a normal deviate of the difference when the
  // window does not matter: the limits are the verdict's levels (fail at chi2_level, warn at
  // 99%), Bonferroni-corrected over the 6 x probes compared.
  const VerdictOptions& vo = options.verdict;
  const double warn_limit = WindowShiftLimitSigma(0.99, solved);
  const double fail_limit = WindowShiftLimitSigma(vo.chi2_level, solved);
  if (worst > warn_limit) {
    const bool fail = worst > fail_limit;
    result->verdict.Add(
        fail ? VerdictLevel::kFail : VerdictLevel::kWarn,
        Fmt("moving the r/R window's bound by %.2f moves the hand-eye by %.1f sigma of the "
            "difference (",
            options.window_probe, worst) +
            what +
            Fmt("; %.1f sigma at the limit of %.1f%% over ", fail ? fail_limit : warn_limit,
                100.0 * (fail ? vo.chi2_level : 0.99)) +
            std::to_string(6 * solved) +
            " parameter moves): the result depends on the window; use no window (the default "
            "weighting), or add samples with planes well inside it");
  }
}

// The samples whose side of the r/R window differs between `result` and r/R taken against
// `radius_mm` (only samples the window judged: used, set aside by the solve, or outside it).
std::vector<std::string> WindowCrossings(const CalibrationResult& result, double radius_mm) {
  std::vector<std::string> ids;
  if (!result.window) return ids;
  const auto [lo, hi] = *result.window;
  for (const SampleResult& s : result.samples) {
    if (!s.arc.ok || s.status == SampleStatus::kOperator || s.status == SampleStatus::kFitFailed) {
      continue;
    }
    const double q = s.arc.radius / radius_mm;
    const bool inside = q >= lo && q <= hi;
    if (inside != (s.status != SampleStatus::kOutsideWindow)) ids.push_back(s.id);
  }
  return ids;
}

}  // namespace

CalibrationResult CalibrateFromArcs(const Session& session, const std::vector<ArcFit>& arcs,
                                    const CalibrationOptions& options) {
  CalibrationResult result = CalibrateImpl(session, arcs, options, true);
  // An estimated radius is the R of every r/R: the window is applied again at it when that
  // moves a sample across a bound (once; what still crosses is said).
  if (options.estimate_radius && std::isfinite(result.solution.sphere_radius) &&
      result.solution.sphere_radius > 0) {
    const double estimated = result.solution.sphere_radius;
    const std::vector<std::string> crossing = WindowCrossings(result, estimated);
    if (!crossing.empty()) {
      try {
        result = CalibrateImpl(session, arcs, options, true, true, estimated);
      } catch (const CalibrationError& e) {
        // Not solvable with the window at the estimate: the result at the certified R stands,
        // its r/R taken against that R, and says so.
        ThrowIfCancelled(options);
        result.warnings.push_back(
            "the r/R window is applied at the certified R: at the estimated " +
            Fmt("%.3f mm it moves ", estimated) + SampleList(crossing) +
            " across a bound and the solve fails (" + e.what() + ")");
        AssessWindow(session, arcs, options, &result);
        return result;
      }
      const std::vector<std::string> still = WindowCrossings(result, result.solution.sphere_radius);
      if (!still.empty()) {
        result.warnings.push_back(
            "the r/R window was applied at R = " + Fmt("%.3f mm", result.ratio_radius_mm) +
            "; at the radius estimated with it, " +
            Fmt("%.3f mm, ", result.solution.sphere_radius) + SampleList(still) +
            " would be on the other side of a bound");
      }
    } else {
      result.ratio_radius_mm = estimated;
      for (SampleResult& s : result.samples) {
        if (s.arc.ok && s.r_over_R > 0) s.r_over_R = s.arc.radius / estimated;
        if (s.status == SampleStatus::kOutsideWindow && result.window) {
          s.reason = OutsideWindowReason(s.r_over_R, *result.window);
        }
      }
    }
  }
  AssessWindow(session, arcs, options, &result);
  return result;
}

CalibrationResult CalibrateImpl(const Session& session, const std::vector<ArcFit>& arcs,
                                const CalibrationOptions& options, bool advise, bool assess,
                                double ratio_radius_mm) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options: " + error);
  const bool as_published = InfoOf(options.method).as_published;
  const double radius = session.sphere_radius_mm;
  const double ratio_radius = ratio_radius_mm > 0 ? ratio_radius_mm : radius;
  CalibrationResult result;
  result.method = MethodName(options.method);
  result.robust_loss = LossDescription(options);
  result.window = options.window;
  result.ratio_radius_mm = ratio_radius;

  Prepared prep;
  prep.groups = EffectiveGroups(session, options.group_tolerance_deg);
  std::map<std::string, int> group_index;
  std::map<std::string, int> group_count;
  for (const auto& g : prep.groups) ++group_count[g];
  const size_t n = session.samples.size();
  prep.obs.resize(n);
  prep.weights.assign(n, 0.0);
  prep.side_given.assign(n, false);
  result.samples.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = session.samples[i];
    const ArcFit& fit = arcs[i];
    SampleResult& sr = result.samples[i];
    sr.id = s.id;
    sr.group = prep.groups[i];
    sr.arc = fit;
    CenterObservation& o = prep.obs[i];
    o.base_from_flange = s.base_from_flange;
    o.normal_axis = session.NormalAxis();
    if (group_count[sr.group] >= 2) {
      auto [it, inserted] = group_index.emplace(sr.group, static_cast<int>(group_index.size()));
      o.group = it->second;
    }
    if (!fit.ok) {
      sr.status = SampleStatus::kFitFailed;
      sr.reason = fit.reason;
      continue;
    }
    if (!ArcIsFinite(fit)) {
      // A numerical fault upstream: set the sample aside rather than let the NaN travel.
      sr.arc = ArcFit();
      sr.arc.points = fit.points;
      sr.arc.reason = "arc fit failed: non-finite centre, radius or RMS (numerical fault)";
      sr.status = SampleStatus::kFitFailed;
      sr.reason = sr.arc.reason;
      continue;
    }
    sr.r_over_R = fit.radius / ratio_radius;
    o.circle_center = session.SensorPoint(fit.center);
    o.circle_radius = fit.radius;
    // The arc fit's covariance is in profile-column order; the model wants increasing axis
    // order of the two in-plane axes.
    const Eigen::Matrix3d cov = SampleCircleCovariance(session, fit);
    if (!cov.allFinite()) {
      sr.arc.ok = false;
      sr.arc.reason = "arc fit failed: its covariance is not finite (numerical fault)";
      sr.status = SampleStatus::kFitFailed;
      sr.reason = sr.arc.reason;
      sr.r_over_R = 0.0;
      continue;
    }
    o.circle_covariance = cov;
    o.side = s.side.value_or(1);
    prep.side_given[i] = s.side.has_value();
    if (auto it = options.side_overrides.find(s.id); it != options.side_overrides.end()) {
      o.side = it->second;
      prep.side_given[i] = true;
      sr.side_from_operator = true;
    }
    for (int idx : fit.inliers) o.points.push_back(session.SensorPoint(s.profile[idx]));
    if (options.operator_rejected.count(s.id)) {
      sr.status = SampleStatus::kOperator;
      sr.reason = "operator";
      continue;
    }
    if (options.window &&
        (sr.r_over_R < (*options.window)[0] || sr.r_over_R > (*options.window)[1])) {
      sr.status = SampleStatus::kOutsideWindow;
      sr.reason = OutsideWindowReason(sr.r_over_R, *options.window);
      continue;
    }
    prep.weights[i] = 1.0;
  }

  HandEyeSolution sol;
  std::vector<size_t> suspects;  // Left out of the start (StartSolution).
  try {
    ThrowIfCancelled(options);
    CheckMotion(prep, options.method, &result.warnings, WhyUnused(result, radius));
    InferInitialSides(&prep.obs, prep.weights, prep.side_given, radius, &result.warnings);
    ThrowIfCancelled(options);
    // Samples far off under a robust start (corrupt profiles, a pose of another program) stay
    // out of the side search and the solve until the outlier check below judges them against
    // the solution: one such centre 200 mm off can keep the solve from converging.
    const HandEyeSolution start = StartSolution(prep, radius, &suspects);
    if (!as_published) {
      for (size_t i : suspects) prep.weights[i] = 0.0;
    }
    // The global side search before the first refining solve: a wrong pattern can keep it
    // from converging at all.
    const SideSearchResult first =
        SearchSides(prep.obs, prep.weights, prep.side_given, radius, start, [&] {
          SideSearchOptions first_search = SearchOptions(options);
          first_search.max_flip_refit_samples = -1;  // Its sides only: judged after the solve.
          return first_search;
        }());
    for (size_t i = 0; i < n; ++i) prep.obs[i].side = first.sides[i];
    ThrowIfCancelled(options);
    sol = Solve(prep, radius, options);
  } catch (const CalibrationError& e) {
    if (!options.window || !advise) throw;
    throw CalibrationError(std::string(e.what()) + "; the r/R window " +
                           Fmt("[%.2f, %.2f]", (*options.window)[0], (*options.window)[1]) +
                           " leaves " +
                           std::to_string(std::count_if(prep.weights.begin(), prep.weights.end(),
                                                        [](double w) { return w > 0; })) +
                           " samples; " + SuggestWindow(session, arcs, options, ratio_radius));
  }
  const double median_rms = MedianArcRms(result);
  const auto outlier_reason = [&](size_t i, double z) {
    return Fmt("outlier: its sphere centre is %.0f sigma from the solution (the robust "
               "solve set it aside); re-measure it or check its pose and profile",
               std::sqrt(z)) +
           PoorArcNote(result.samples[i].arc, median_rms);
  };
  const auto outlier_limit = [](const std::vector<double>& weights) {
    const int used = static_cast<int>(
        std::count_if(weights.begin(), weights.end(), [](double w) { return w > 0; }));
    return std::max(100.0, Chi2Quantile(3, 1.0 - 0.001 / std::max(1, used)));
  };
  // The samples left out of the start come back if they fit the solution, with the side it
  // predicts (the side search below then settles it, and judges its ambiguity); the others are
  // outliers.
  if (!suspects.empty() && !as_published) {
    ThrowIfCancelled(options);
    Prepared with = prep;
    for (size_t i : suspects) {
      with.weights[i] = 1.0;
      if (!with.side_given[i]) with.obs[i].side = PredictedSide(with.obs[i], sol);
    }
    CentreModelOptions mo = SearchOptions(options).model;
    const CentreModel m = FitCentreModelAtDataScale(with.obs, with.weights, radius, sol, &mo);
    const double limit = outlier_limit(with.weights);
    bool readmitted = false;
    for (size_t i : suspects) {
      if (m.ok && m.z[i] <= limit) {
        prep.weights[i] = 1.0;
        prep.obs[i].side = with.obs[i].side;
        readmitted = true;
      } else {
        SampleResult& sr = result.samples[i];
        sr.status = SampleStatus::kSolveRejected;
        sr.reason = m.ok ? outlier_reason(i, m.z[i])
                         : "outlier: far from the others under a robust start, and the centre "
                           "model could not judge it; re-measure it or check its pose and "
                           "profile" +
                               PoorArcNote(sr.arc, median_rms);
      }
    }
    if (readmitted) {
      try {
        ThrowIfCancelled(options);
        sol = Solve(prep, radius, options);
      } catch (const CalibrationError&) {
        for (size_t i : suspects) {
          if (result.samples[i].status == SampleStatus::kSolveRejected) continue;
          prep.weights[i] = 0.0;
          result.samples[i].status = SampleStatus::kSolveRejected;
          result.samples[i].reason =
              "outlier: far from the others under a robust start, and the solve failed with "
              "it" +
              PoorArcNote(result.samples[i].arc, median_rms);
        }
      }
    }
  }
  // Sides settle against the solution: a global search with the centre model, the solve
  // repeated while it changes a side (signs.h).
  const SideSearchOptions search = SearchOptions(options);
  SideSearchResult sides;
  for (int round = 0; round < 4; ++round) {
    ThrowIfCancelled(options);
    sides = SearchSides(prep.obs, prep.weights, prep.side_given, radius, sol, search);
    if (sides.changed == 0) break;
    for (size_t i = 0; i < n; ++i) prep.obs[i].side = sides.sides[i];
    ThrowIfCancelled(options);
    sol = Solve(prep, radius, options);
  }
  // Samples whose side the data cannot decide are left out rather than guessed, when the rest
  // can still give a calibration.
  std::vector<size_t> ambiguous;
  for (size_t i = 0; i < n; ++i) {
    if (sides.ambiguous.size() == n && sides.ambiguous[i]) ambiguous.push_back(i);
  }
  if (!ambiguous.empty() && !options.keep_ambiguous_sides) {
    Prepared without = prep;
    for (size_t i : ambiguous) without.weights[i] = 0.0;
    try {
      CheckMotion(without, options.method, nullptr);
      ThrowIfCancelled(options);
      const HandEyeSolution s = Solve(without, radius, options);
      prep = without;
      sol = s;
      for (size_t i : ambiguous) {
        SampleResult& sr = result.samples[i];
        sr.status = SampleStatus::kSolveRejected;
        sr.reason = Fmt("side ambiguous: both sides fit within the noise and the choice moves "
                        "the hand-eye by %.1f sigma; set it with --side ",
                        sides.flip_shift_sigma[i]) +
                    sr.id + "=+ or " + sr.id + "=-";
      }
    } catch (const CalibrationError&) {
      result.warnings.push_back(std::to_string(ambiguous.size()) +
                                " samples have ambiguous sides but are needed for a solution");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (sides.flip_shift_sigma.size() == n) {
      result.samples[i].side_flip_shift_sigma = sides.flip_shift_sigma[i];
    }
    if (sides.ambiguous.size() == n) result.samples[i].side_ambiguous = sides.ambiguous[i];
  }
  // A sample whose centre lies far outside the noise of the others (a shifted profile, a pose
  // of another program) is set aside and named rather than allowed to bend the result: whitened
  // squared residual of the centre model above the chi^2_3 quantile at 1 - 0.001 / n and above
  // 100 (10 sigma: a weak cell's single poses reach 5 sigma from the robot error alone),
  // at most a fifth of the used samples, the worst first, re-solved after each.
  if (!as_published) {
    for (int round = 0; round < 100; ++round) {  // Ends at a fifth of the samples.
      ThrowIfCancelled(options);
      CentreModelOptions mo = SearchOptions(options).model;
      const CentreModel m = FitCentreModelAtDataScale(prep.obs, prep.weights, radius, sol, &mo);
      if (!m.ok) break;
      int used_now = 0, rejected_before = 0;
      for (size_t i = 0; i < n; ++i) {
        used_now += prep.weights[i] > 0;
        rejected_before += result.samples[i].reason.rfind("outlier", 0) == 0;
      }
      const double limit = outlier_limit(prep.weights);
      // Every sample beyond the limit at once (the model is robust: one outlier barely moves
      // another's residual), the worst first, within the cap: one re-solve per round, not per
      // outlier (10^5 samples).
      std::vector<size_t> over;
      for (size_t i = 0; i < n; ++i) {
        if (prep.weights[i] > 0 && m.z[i] > limit) over.push_back(i);
      }
      std::sort(over.begin(), over.end(), [&](size_t a, size_t b) { return m.z[a] > m.z[b]; });
      size_t take = 0;
      while (take < over.size() && 5 * (rejected_before + static_cast<int>(take) + 1) <=
                                       used_now - static_cast<int>(take)) {
        ++take;
      }
      if (take == 0) break;
      over.resize(take);
      Prepared without = prep;
      for (size_t i : over) without.weights[i] = 0.0;
      try {
        CheckMotion(without, options.method, nullptr);
        ThrowIfCancelled(options);
        const HandEyeSolution s2 = Solve(without, radius, options);
        prep = without;
        sol = s2;
        for (size_t i : over) {
          SampleResult& sr = result.samples[i];
          sr.status = SampleStatus::kSolveRejected;
          sr.reason = outlier_reason(i, m.z[i]);
        }
      } catch (const CalibrationError&) {
        if (over.size() == 1) break;
        // Without all of them the rest do not determine a solution: the worst alone, next round.
        Prepared one = prep;
        one.weights[over.front()] = 0.0;
        try {
          CheckMotion(one, options.method, nullptr);
          const HandEyeSolution s3 = Solve(one, radius, options);
          prep = one;
          sol = s3;
          SampleResult& sr = result.samples[over.front()];
          sr.status = SampleStatus::kSolveRejected;
          sr.reason = outlier_reason(over.front(), m.z[over.front()]);
        } catch (const CalibrationError&) {
          break;
        }
      }
    }
  }
  NameSwappedProfiles(prep, sol, &result);
  result.solution = sol;

  // Evaluation against the final solution, for every sample with an arc.
  std::vector<Eigen::Vector3d> centers(n, Eigen::Vector3d::Zero());
  std::vector<bool> used(n, false);
  for (size_t i = 0; i < n; ++i) {
    SampleResult& sr = result.samples[i];
    if (!sr.arc.ok) continue;
    CenterObservation& o = prep.obs[i];
    if (!(prep.weights[i] > 0) && !prep.side_given[i]) o.side = PredictedSide(o, sol);
    sr.side = o.side;
    sr.side_inferred = !prep.side_given[i];
    sr.center_sensor = o.SensorCenter(sol.sphere_radius);
    centers[i] = o.base_from_flange * (sol.flange_from_sensor * sr.center_sensor);
    sr.center_base = centers[i];
    used[i] = prep.weights[i] > 0;
    sr.weight = prep.weights[i];
    if (used[i]) ++result.used;
    if (prep.side_given[i] && used[i] && PredictedSide(o, sol) != o.side) {
      if (PlaneDepth(radius, o.circle_radius) > 1.0) {
        result.warnings.push_back("sample " + sr.id + ": the recorded side '" +
                                  (o.side > 0 ? "+" : "-") + "' disagrees with the solution");
      }
    }
  }
  result.groups = ComputeGroupStats(centers, prep.groups, used);
  const std::vector<double> dd = ComputeDeltaD(centers, prep.groups, result.groups);
  for (size_t i = 0; i < n; ++i) result.samples[i].delta_d = result.samples[i].arc.ok ? dd[i] : 0.0;
  result.between_groups = ComputeBetweenGroups(result.groups);

  const Eigen::MatrixXd& cov = sol.covariance;
  if (cov.rows() >= 9 && cov.allFinite()) {
    result.has_std = true;
    for (int k = 0; k < 3; ++k) {
      result.std_rotation_deg[k] = std::sqrt(std::max(0.0, cov(k, k))) * kRadToDeg;
      result.std_translation_mm[k] = std::sqrt(std::max(0.0, cov(3 + k, 3 + k)));
      result.std_center_mm[k] = std::sqrt(std::max(0.0, cov(6 + k, 6 + k)));
    }
    if (cov.rows() >= 10) result.std_radius_mm = std::sqrt(std::max(0.0, cov(9, 9)));
  }
  for (const auto& w : sol.warnings) result.warnings.push_back(w);
  AddConsistencyWarnings(&result);
  CheckGrossInconsistency(result, radius);
  if (!result.IsSolutionUsable()) throw CalibrationError("the solver returned no finite solution");
  const std::string fault = FirstNonFinite(result);
  if (!fault.empty()) {
    throw CalibrationError("a non-finite value appeared in " + fault + " (numerical fault)");
  }
  ThrowIfCancelled(options);
  if (assess) Assess(prep, radius, options, &result);
  return result;
}

CalibrationResult Calibrate(const Session& session, const CalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options: " + error);
  return CalibrateFromArcs(session, FitArcs(session, options.arc), options);
}

std::string CalibrationResult::BriefReport(PoseConvention convention,
                                           const std::string& units) const {
  std::ostringstream out;
  out << "verdict: " << verdict.Headline() << "\n";
  for (size_t k = 1; k < verdict.reasons.size(); ++k) out << "  " << verdict.reasons[k] << "\n";
  const double to_mm = units == "m" ? 1000.0 : 1.0;
  const std::vector<double> values = ValuesFromPose(convention, solution.flange_from_sensor, to_mm);
  const std::vector<std::string> names = PoseValueNames(convention);
  const std::vector<std::string> value_units = PoseValueUnits(convention, units);
  out << "flange_from_sensor (" << PoseConventionName(convention) << ", method " << method
      << (robust_loss.empty() ? "" : ", robust loss " + robust_loss) << "):\n";
  for (size_t k = 0; k < values.size(); ++k) {
    char line[128];
    std::snprintf(line, sizeof(line), "  %-3s %14.6f %s", names[k].c_str(), values[k],
                  value_units[k].c_str());
    out << line;
    if (has_std && k < 3 && convention != PoseConvention::kMatrix) {
      char s[64];
      std::snprintf(s, sizeof(s), "  +- %.4f %s (1 sigma%s)", std_translation_mm[k] / to_mm,
                    units.c_str(), sigma_includes_robot ? "" : ", sensor noise only");
      out << s;
    }
    out << "\n";
  }
  if (has_std) {
    out << Fmt("  rotation std about flange x y z: %.4f %.4f %.4f deg (1 sigma",
               std_rotation_deg[0], std_rotation_deg[1], std_rotation_deg[2])
        << (sigma_includes_robot ? ")\n" : ", sensor noise only)\n");
  } else {
    out << "  (this method reports no uncertainty; the default method eiv does)\n";
  }
  out << Fmt("sphere centre (base): %.4f %.4f %.4f mm", solution.sphere_center[0],
             solution.sphere_center[1], solution.sphere_center[2])
      << Fmt(", radius %.4f mm\n", solution.sphere_radius);
  int rejected = 0;
  for (const auto& s : samples) rejected += s.status != SampleStatus::kUsed;
  out << "samples: " << used << " used, " << rejected << " rejected\n";
  if (window && window_shift_sigma >= 0) {
    out << Fmt("r/R window [%.2f, %.2f]: ", (*window)[0], (*window)[1])
        << Fmt("moving a bound moves the hand-eye by at most %.1f sigma of the difference (",
               window_shift_sigma)
        << window_shift << ")\n";
  }
  out << "consistency (paper eq. 12-13; not accuracy):\n";
  // Translation groups listed, single-pose samples counted, the 3 worst pairs of groups.
  std::map<std::string, bool> is_group;
  int singles = 0;
  for (const auto& g : groups) {
    is_group[g.name] = g.used > 1;
    if (g.used > 1) {
      out << "  group " << g.name << ": " << g.used << " used" << Fmt(", sigma %.4f mm", g.sigma)
          << "\n";
    } else {
      ++singles;
    }
  }
  if (singles > 0) {
    out << "  " << singles << " single-pose sample" << (singles > 1 ? "s" : "")
        << " (no group sigma)\n";
  }
  double max_dd = 0.0, sum_dd = 0.0;
  int count = 0;
  for (const auto& s : samples) {
    if (s.status != SampleStatus::kUsed) continue;
    max_dd = std::max(max_dd, s.delta_d);
    sum_dd += s.delta_d;
    ++count;
  }
  if (count > 0) out << Fmt("  dD per sample: mean %.4f mm, max %.4f mm\n", sum_dd / count, max_dd);
  std::vector<const BetweenGroups*> pairs;
  for (const auto& b : between_groups) {
    if (is_group[b.a] && is_group[b.b]) pairs.push_back(&b);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const BetweenGroups* a, const BetweenGroups* b) {
    return a->delta_d > b->delta_d;
  });
  for (size_t k = 0; k < pairs.size() && k < 3; ++k) {
    out << "  dD " << pairs[k]->a << "-" << pairs[k]->b << Fmt(": %.4f mm\n", pairs[k]->delta_d);
  }
  if (pairs.size() > 3) out << "  ... " << pairs.size() - 3 << " more pairs of groups, smaller\n";
  for (const auto& s : samples) {
    if (s.status != SampleStatus::kUsed) out << "rejected " << s.id << ": " << s.reason << "\n";
  }
  for (const auto& w : warnings) out << "warning: " << w << "\n";
  return out.str();
}

}  // namespace spherecal
