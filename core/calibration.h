// The calibration pipeline: profiles -> arcs -> sphere-centre observations -> signs -> hand-eye
// -> evaluation. The CLI, the report and the window all call these same functions.
#pragma once

#include <array>
#include <atomic>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/arc_fit.h"
#include "core/evaluation.h"
#include "core/hand_eye.h"
#include "core/methods.h"
#include "core/session.h"
#include "core/verdict.h"

namespace spherecal {

// What the operator decides: the calibrate flags, the window's controls and review.json
// (core/review_io.h) are these fields; CalibrationOptions adds how the pipeline runs.
struct Decisions {
  // The solver (core/methods.h): eiv (errors-in-variables on sphere centres, see README),
  // paper (the paper's two-stage method), joint (point-level fit, METHOD.md section 6),
  // closed_form (METHOD.md section 7, no refinement). Default eiv.
  Method method = Method::kEiv;
  // Hard r/R window [lo, hi]: samples outside are rejected. Default none (samples are weighted
  // by their sensitivity instead).
  std::optional<std::array<double, 2>> window;
  bool estimate_radius = false;  // Estimate R (certified value as start). Default false.
  // Robust loss of the refining solvers; none: the method's own (eiv: huber at 3 sigma of the
  // whitened centre residuals; joint: cauchy at 5 sigma of the 0.02 mm point noise, 0.1 mm).
  // paper and closed_form are linear: no loss. Default none.
  std::optional<RobustLoss> robust_loss;
  // Where the loss starts to down-weight, in standard deviations of a residual (eiv: of the
  // whitened centre residuals; joint: of 0.02 mm point noise); 0: the method's own (eiv 3,
  // joint 5). Default 0.
  double robust_scale_sigma = 0.0;
  double robot_accuracy_mm = 0.05;          // Robot position error prior, mm. Default 0.05.
  double robot_accuracy_deg = 0.01;         // Robot orientation error prior, deg. Default 0.01.
  std::set<std::string> operator_rejected;  // Sample ids rejected by the operator. Default none.
  // Sides set by the operator (+1 / -1 by sample id); they override session.json's and are
  // never changed by the search. Default none.
  std::map<std::string, int> side_overrides;
  // The operator's 1 sigma target (translation mm, rotation deg); 0: none set, then a 1 sigma
  // above 1 mm or 0.2 deg is a warning. Above a target set, the verdict fails. Default 0, 0.
  double target_mm = 0.0;
  double target_deg = 0.0;

  bool operator==(const Decisions& o) const;
  bool operator!=(const Decisions& o) const { return !(*this == o); }
};

struct CalibrationOptions : Decisions {
  CalibrationOptions() = default;
  // The pipeline's defaults with the operator's decisions `d`.
  explicit CalibrationOptions(const Decisions& d) : Decisions(d) {}

  // With a window, each of its bounds is moved by this much up and down and the result
  // re-solved, to judge its stability under the window (a move above the verdict's influence
  // limits warns / fails); 0: not judged. Default 0.05.
  double window_probe = 0.05;
  // Iterations the refining solver may take per pass before the solve counts as not converged
  // (CalibrationError, exit 3); 0: the method's own (eiv 50, joint 100). Default 0.
  int max_iterations = 0;
  // Samples whose flange orientations differ by less than this form one translation group when
  // session.json names no groups, deg. Default 0.5 (real cells drift by up to 0.08 deg).
  double group_tolerance_deg = 0.5;
  // Samples whose side the data cannot decide (both sides fit, and the choice moves the
  // hand-eye by more than its 1 sigma) are left out of the solve unless this is set.
  // Default false.
  bool keep_ambiguous_sides = false;
  ArcFitOptions arc;       // Arc fitting. Defaults of ArcFitOptions.
  VerdictOptions verdict;  // The verdict's limits. Defaults of VerdictOptions.
  // When set, another thread may store true to stop CalibrateFromArcs early (between stages
  // and at every Ceres iteration); it then throws SolveCancelled. The flag must outlive the
  // call. Default none.
  const std::atomic<bool>* cancel = nullptr;
  // When set, incremented at every iteration of the refining solver (progress). Default none.
  std::atomic<int>* iterations = nullptr;

  // True if every field is in range; otherwise false and *error names the field.
  bool IsValid(std::string* error) const;
};

// Parses a window spec: "LO,HI" (e.g. "0.6,0.92"), "paper" ([0.6, 0.92]) or "none" (nullopt).
// Throws InputError naming --window otherwise.
std::optional<std::array<double, 2>> ParseWindowSpec(const std::string& text);

// kSolveRejected: set aside by the solve itself (side ambiguous, or a centre far outside the
// noise); the reason says which.
enum class SampleStatus { kUsed, kOutsideWindow, kOperator, kFitFailed, kSolveRejected };

// "used" or "rejected" (FORMAT.md's status field).
std::string SampleStatusName(SampleStatus status);

struct SampleResult {
  std::string id;
  std::string group;  // The group used (given or inferred).
  SampleStatus status = SampleStatus::kUsed;
  std::string reason;  // Empty when used.
  ArcFit arc;
  // r / R, R the sphere radius of the result (CalibrationResult::ratio_radius_mm: the estimated
  // one when the radius is estimated, else the certified one).
  double r_over_R = 0.0;
  int side = 0;                     // Sign s chosen (+1/-1), 0 if no arc.
  bool side_inferred = false;       // True when spherecal chose it (no "side" in session.json).
  bool side_from_operator = false;  // True when the operator set it (--side, review.json).
  bool side_ambiguous = false;      // Both sides fit and the choice matters (see options).
  // How far flipping this sample's side would move the hand-eye, in its 1 sigma (centre
  // model, max over the six parameters); 0 when the side is fixed or the sample unused.
  double side_flip_shift_sigma = 0.0;
  Eigen::Vector3d center_sensor = Eigen::Vector3d::Zero();  // p_i, sensor frame, mm.
  Eigen::Vector3d center_base = Eigen::Vector3d::Zero();    // x_i, base frame, mm.
  double delta_d = 0.0;  // Eq. 13 against the final solution's group mean, mm.
  double weight = 0.0;   // Relative weight in the solve (0 when not used).
  // How far leaving this sample out moves the hand-eye, in its 1 sigma (max over the six
  // parameters; the centre model, linearised, re-fitted without it for the five most
  // influential samples); 0 when not used.
  double influence_sigma = 0.0;
};

struct CalibrationResult {
  std::string method;
  // The robust loss used, e.g. "huber at 3 sigma"; empty for the linear methods.
  std::string robust_loss;
  std::optional<std::array<double, 2>> window;
  HandEyeSolution solution;
  bool has_std = false;
  Eigen::Vector3d std_translation_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_rotation_deg = Eigen::Vector3d::Zero();  // About the flange axes.
  Eigen::Vector3d std_center_mm = Eigen::Vector3d::Zero();
  double std_radius_mm = 0.0;
  // The radius every sample's r_over_R and the r/R window are taken against, mm: the estimated
  // one when the radius is estimated (the window is then applied again at it when that moves a
  // sample across a bound), else the certified one.
  double ratio_radius_mm = 0.0;
  std::vector<SampleResult> samples;  // In session order.
  std::vector<GroupStats> groups;     // Eq. 11-12 over used samples.
  std::vector<BetweenGroups> between_groups;
  std::vector<std::string> warnings;
  int used = 0;
  Verdict verdict;  // Pass, warn or fail, with the reasons (verdict.h).
  // Diagnostics behind the verdict. The radius the data give (an estimate even when R is not
  // estimated) and its 1 sigma, mm (0: not computed); the robot's per-pose position sigma the
  // centres show, mm; chi^2 of the centres against the model at that sigma, and its dof.
  double radius_from_data_mm = 0.0;
  double radius_from_data_sigma_mm = 0.0;
  double robot_sigma_from_data_mm = 0.0;
  double chi2 = 0.0;
  double chi2_dof = 0.0;
  // The 1 sigma the leave-one-out influence is measured in (and the window's stability, for a
  // method whose sigma is the sensor noise only): rotation deg about the flange axes, then
  // translation mm; the result's, or the centre model's at the data's robot scale where larger.
  // Zero when not assessed.
  Eigen::Matrix<double, 6, 1> judged_sigma = Eigen::Matrix<double, 6, 1>::Zero();
  // With a window: the largest move of the hand-eye (max over the six parameters) when one
  // bound of the window moves by window_probe, in the 1 sigma of the difference between the two
  // solves (WindowDifferenceSigma: they share most samples), and that move (e.g. "upper bound
  // 0.920 -> 0.970: 0.41 mm / 0.052 deg, 3 samples in, 0 out, 1 side changes"); -1 when not
  // judged.
  double window_shift_sigma = -1.0;
  std::string window_shift;
  // The same largest move in the result's own 1 sigma (judged_sigma for a method whose sigma is
  // the sensor noise only); -1 when not judged. Not written to result.json.
  double window_shift_result_sigma = -1.0;
  // The verdict's checks that ran (e.g. "influence", "chi^2", "split", "radius", "1 sigma",
  // "r/R window"): a check lacking here could not be made (too few samples, no model).
  std::vector<std::string> checks;
  // True when the method's sigma includes the robot's error (eiv); false: sensor noise only.
  bool sigma_includes_robot = false;

  // True when the hand-eye is finite and was computed from enough samples.
  bool IsSolutionUsable() const;
  // A few lines for a terminal: the hand-eye in `convention` +- std, counts, warnings.
  std::string BriefReport(PoseConvention convention, const std::string& units) const;
};

// Group of each sample: session.json's "group" where given, otherwise clusters of flange
// orientation within tolerance_deg (named "g1", "g2", ...).
std::vector<std::string> EffectiveGroups(const Session& session, double tolerance_deg);

// The covariance of an arc fit of `session` (circle centre u, v and radius r, mm^2;
// ArcFit::covariance), with u, v along the two in-plane sensor axes in increasing axis order
// (CenterObservation::circle_covariance).
Eigen::Matrix3d SampleCircleCovariance(const Session& session, const ArcFit& fit);

// The 1 sigma of the difference between an estimate of 1 sigma `sigma` from `used` samples and
// one from `probe_used` samples, `common` of them shared, per parameter, at the same scale:
// sigma * sqrt(used (1/used + 1/probe_used - 2 common / (used probe_used))), samples counted
// alike (for one set inside the other: Cov_small - Cov_large). Never below the difference one
// sample of the larger set makes, n of them: sigma * sqrt(used / (n (n - 1))) (for the result
// with one sample fewer: sigma / sqrt(used - 1)); a floor where the two sets are the same and
// only a side or the solver moved.
Eigen::Matrix<double, 6, 1> WindowDifferenceSigma(const Eigen::Matrix<double, 6, 1>& sigma,
                                                  int used, int probe_used, int common);

// The limit of the window's stability (window_shift_sigma) at `level` when `probes` moved
// windows were solved: the two-sided normal quantile Bonferroni-corrected over the 6 x probes
// parameter moves compared, e.g. 3.53 at 99% and 4.10 at 99.9% for 4 probes.
double WindowShiftLimitSigma(double level, int probes);

// Stage 1, cached by the window: one arc fit per sample.
std::vector<ArcFit> FitArcs(const Session& session, const ArcFitOptions& options);

// Stages 2-5 from existing arc fits (fast: what the window recomputes on a slider move).
// Throws CalibrationError when the data cannot give a calibration, InputError on bad options.
CalibrationResult CalibrateFromArcs(const Session& session, const std::vector<ArcFit>& arcs,
                                    const CalibrationOptions& options);

// The whole pipeline.
CalibrationResult Calibrate(const Session& session, const CalibrationOptions& options);

}  // namespace spherecal
