// Per-sample diagnosis (issue 19): one plain line per sample saying what is most likely wrong
// with it, or nothing when it is fine. Built from what the calibration already computed (the
// result's arc fits with their inliers and covariance, ΔD, sides, influence, the radius the
// data give, the statuses and reasons) plus the profile points of the session; it changes no
// result. The window shows it (Review panel, the Samples table's tooltip) and samples.csv
// carries it as its last column.
//
// The tests, in the order they are tried (the first that holds names the sample):
//  1. no arc: the arc fit failed ("no arc: 9 points on the arc (< 12)").
//  2. not on the sphere: the arc's RMS (without the shape of test 3 where that one is
//     significant) against the session's noise (the median arc RMS): RMS² / noise² above the
//     chi² quantile with n - 3 (n - 4) dof at 1 - false_alarm, divided by its dof, AND RMS
//     above noise_ratio times the noise. The ratio is a floor for real sensors, whose noise
//     varies with range and incidence: the test alone at 10⁻³ would already name a 300-point
//     arc 1.2× noisier than the median.
//  3. S- or W-shaped residuals: the residuals r_k = |p_k - c| - r against the angle τ_k
//     around the fitted centre (from the arc's middle) are regressed on what a circle absorbs
//     {1, cos τ, sin τ} and on one shape more: sin 2τ (odd about the middle: S) or cos 2τ
//     (even: W). These are the two components an ellipse leaves after a circle is fitted to
//     it, i.e. a sensor whose two profile axes are scaled differently or skewed (with the
//     arc's middle along a sensor axis a scale difference is W, a skew S; elsewhere they mix).
//     A U (the profile flatter or rounder than a circle) cannot remain: a free circle's radius
//     absorbs it, so a wrong radius or a uniform sensor scale is diagnosed from the centre
//     (test 5). Each shape is an F-test of the fit's improvement against the arc's own noise,
//     F = (RSS0 - RSS1) / (RSS1 / (n - 4)) above the F(1, n - 4) quantile at 1 - false_alarm
//     (t² with StudentTQuantile; 11.5 for 100 dof), AND the shape explains at least
//     shape_min_share of the residual variance (a floor: the F-test alone finds a 0.003 mm
//     shape in 700 points of 0.02 mm noise). The larger significant shape is named; tried
//     before test 2 (a shape inflates the RMS too).
//  Tests 4-6 judge the sphere centre: its offset d from a robust reference (CentreOffsets:
//  like ΔD, against a median) against the centres' scatter s, the larger of the robot's
//  per-pose sigma the solve measured (robot_sigma_from_data_mm) and a robust scale of the
//  offsets of the used samples alike (in groups, or alone at their orientation: median d /
//  1.538, the median of a chi with 3 dof), plus the sample's own centre variance C_i from its
//  arc fit (large where the plane is near the centre): q = 3 d² / (3 s² + tr C_i), significant
//  above the chi² quantile with 3 dof at 1 - false_alarm (16.3 at 10⁻³); the line gives
//  sqrt(q) as "Nσ".
//  4. side problem: significant, and the centre with the other side fits within the noise
//     (q below the chi² quantile with 3 dof at 99%, 11.3).
//  5. radius or sensor scale: the verdict's radius check at least warns (the data's radius
//     differs from the one used by more than VerdictOptions::radius_warn_sigma and
//     radius_floor_mm), every centre is moved along its plane normal to the depth the data's
//     radius gives (PlaneDepth), and then the sample's offset before the move is significant
//     against the scatter after it while its offset after it is within the noise (q below
//     the 99% quantile) or half what it was. (A wrong radius moves most centres: the scatter
//     before the move is the fault's own.)
//  6. pose problem: significant otherwise ("arc fits to 0.020 mm but ΔD 3.1 mm").
//  7. side ambiguous: the solve left it out for it, or kept it with a flip above the verdict's
//     fail limit (influence_fail_sigma).
//  8. the result rests on it: leaving it out moves the hand-eye by more than the verdict's
//     influence_fail_sigma (3).
//  9. outside the r/R window; 10. operator-rejected (also prefixed to any line above when the
//     operator rejected the sample).
// Every test has the per-sample false-alarm rate `false_alarm` (10⁻³) on a good cell, before
// the floors (which lower it); the rates measured on simulated cells are in README.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration.h"
#include "core/session.h"

namespace spherecal {

struct DiagnosisOptions {
  // Per-sample false-alarm rate of each statistical test (tests 2-6). Default 0.001.
  double false_alarm = 1e-3;
  // Test 2: the arc's RMS must also exceed this many times the session's noise. Default 2.
  double noise_ratio = 2.0;
  // Test 3: the shape must explain at least this fraction of the arc's residual sum of
  // squares. Default 0.1.
  double shape_min_share = 0.1;
  // Test 4: "fits within the noise" is q below the chi² quantile (3 dof) at this. Default 0.99.
  double fits_level = 0.99;
  // Tests 5, 7, 8: the verdict's limits (radius_warn_sigma, radius_floor_mm,
  // influence_fail_sigma). Defaults of VerdictOptions.
  VerdictOptions verdict;
};

enum class DiagnosisKind {
  kNone,
  kNoArc,
  kNotOnSphere,
  kSShape,
  kWShape,
  kSide,
  kRadius,
  kPose,
  kSideAmbiguous,
  kInfluence,
  kOutsideWindow,
  kOperator,
};

// "none", "no arc", "not on the sphere", "S-shaped", "W-shaped", "side", "radius or scale",
// "pose", "side ambiguous", "influence", "outside window", "operator".
std::string DiagnosisKindName(DiagnosisKind kind);

struct SampleDiagnosis {
  DiagnosisKind kind = DiagnosisKind::kNone;
  // The line, UTF-8; empty when the sample is fine (kNone). E.g. "arc fits to 0.020 mm but its
  // centre is 2.97 mm off its group's median (ΔD 2.98 mm, 59σ of the centres' scatter) → pose
  // problem (its pose, or which profile goes with it)".
  std::string text;
  // True for a problem with the data (kinds kNotOnSphere to kInfluence), false for a fine
  // sample and for a decision (window, operator) or a failed fit alone.
  bool problem = false;
  bool operator_rejected = false;
  // The statistics behind it (0 where not computed):
  double noise_ratio = 0.0;     // Arc RMS / the session's noise.
  double s_share = 0.0;         // Share of the arc's residual sum of squares the S shape explains.
  double w_share = 0.0;         // Same for the W shape.
  double s_f = 0.0, w_f = 0.0;  // Their F statistics (1, n - 4 dof).
  double centre_q = 0.0;        // q of the centre (chi² with 3 dof when fine).
  double offset_mm = 0.0;       // Its offset d, mm.
  double flipped_q = 0.0;       // q of the centre with the other side.
};

// The centres of the samples against robust references: each sample's centre against the
// coordinate-wise median of the used centres of its group (a group of two or more used
// samples, as ΔD takes it), or of all used centres for a sample alone at its orientation. A
// median, not ΔD's mean: one bad centre used in a group of ten would move the mean, and with
// it every other sample of the group, by a tenth of its error.
struct CentreOffsets {
  std::vector<Eigen::Vector3d> reference;  // Per sample, base frame, mm.
  std::vector<double> offset_mm;           // Per sample: |centre - reference|, mm (0: no arc).
  double group_sigma_mm = 0.0;             // Scatter per axis of the used samples in groups, mm.
  double lone_sigma_mm = 0.0;  // Same for the used samples alone (3 or more; else the former).
};

// The session-wide yardsticks of the tests, computed once per result.
struct DiagnosisScale {
  double arc_noise_mm = 0.0;  // Median arc RMS of the samples with an arc, mm.
  CentreOffsets centres;      // The result's centres.
  // The data's radius minus the one used when the verdict's radius check warns, else 0, mm.
  double radius_shift_mm = 0.0;
  // The centres moved along their plane normals to the depth the data's radius gives
  // (test 5); empty when radius_shift_mm is 0.
  CentreOffsets radius_corrected;
};

DiagnosisScale ComputeDiagnosisScale(const Session& session, const CalibrationResult& result,
                                     const DiagnosisOptions& options = DiagnosisOptions());

// The diagnosis of sample `index` (session order; result.samples must match session.samples).
// Costs O(points of that sample). Thread-safe.
SampleDiagnosis DiagnoseSample(const Session& session, const CalibrationResult& result,
                               const DiagnosisScale& scale, size_t index,
                               const DiagnosisOptions& options = DiagnosisOptions());

// Every sample's diagnosis, in session order.
std::vector<SampleDiagnosis> DiagnoseSamples(const Session& session,
                                             const CalibrationResult& result,
                                             const DiagnosisOptions& options = DiagnosisOptions());

// Upper quantile of Student's t with `dof` degrees of freedom at probability p in (0.5, 1)
// (Cornish-Fisher expansion to 1/dof³ about the normal quantile; within 1% for dof >= 8 at the
// levels used here).
double StudentTQuantile(double dof, double p);

}  // namespace spherecal
