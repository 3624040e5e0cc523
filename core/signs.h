// The sides s of the samples (METHOD.md section 2: on which side of the laser plane the sphere
// centre lies) where neither session.json nor the operator gives them, and the robust centre
// model the search scores them with. A wrong side moves a sample's sphere centre by 2h (h the
// plane's distance from the centre); where h is small the data barely tell the two apart and a
// local search settles on the wrong pattern (issue 15: a real cell, 7 mm off with exit 0). The
// search here is global: whole-pattern, group and single flips scored by a re-fit, and an
// exhaustive search over the samples the noise cannot decide.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/hand_eye.h"

namespace spherecal {

struct CentreModelOptions {
  double robot_sigma_mm = 0.05;   // Robot position error per pose, mm. Default 0.05.
  double robot_sigma_deg = 0.01;  // Robot orientation error per pose, deg. Default 0.01.
  double cauchy_sigma = 3.0;      // Cauchy loss scale on the whitened residual, sigmas. Default 3.
  int iterations = 10;            // Gauss-Newton iterations at most. Default 10.
  // Polled at every iteration (so within the side search too): when it reads true the fit
  // throws SolveCancelled. Must outlive the call. Default none.
  const std::atomic<bool>* cancel = nullptr;
};

// The centre model: every used sample's sphere centre in the base frame,
//   x_i = R_m,i (Exp(w) R0 p_i(s_i) + T) + t_m,i,
// is the one centre c up to its covariance C_i (the arc fit's, propagated, plus the robot's
// position and orientation error acting on the lever arm). Fitted by iteratively re-weighted
// Gauss-Newton on sum_i rho(z_i), z_i = (x_i - c)^T C_i^-1 (x_i - c), rho the Cauchy loss.
// Parameters theta = [w (rad, about the flange axes), T (mm), c (mm)]; the radius is fixed.
struct CentreModel {
  bool ok = false;
  HandEyeSolution solution;  // flange_from_sensor, sphere_center, sphere_radius.
  double cost = INFINITY;    // sum_i rho(z_i) over the used samples.
  std::vector<double> z;     // z_i per observation (0 when not used).
  // The information matrix sum J_i^T W_i J_i at the solution (robust weights included).
  Eigen::Matrix<double, 9, 9> information = Eigen::Matrix<double, 9, 9>::Zero();
  // One sample's term at the solution: e_i (mm), J_i = d e_i / d theta, W_i (robust weight
  // times C_i^-1).
  struct Term {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 3, 9> j = Eigen::Matrix<double, 3, 9>::Zero();
    Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
  };
  std::vector<Term> terms;  // Per observation (zero for unused ones).
  // 1 sigma of the six hand-eye parameters (rotation deg about the flange axes, translation
  // mm) from the information matrix.
  Eigen::Matrix<double, 6, 1> HandEyeSigma() const;
};

// Fits the centre model from `start` (its flange_from_sensor and sphere_center).
CentreModel FitCentreModel(const std::vector<CenterObservation>& obs,
                           const std::vector<double>& weights, double sphere_radius,
                           const HandEyeSolution& start, const CentreModelOptions& options);

// The robot's per-pose position sigma the residuals of `model` show, mm: the prior scaled
// by the median whitened residual against its expectation, never below the prior.
double RobustRobotSigma(const CentreModel& model, const CentreModelOptions& options);

// FitCentreModel at `options`' prior, then again at the robot scale its residuals show
// (RobustRobotSigma, the orientation sigma scaled alike); `options` is set to that scale.
CentreModel FitCentreModelAtDataScale(const std::vector<CenterObservation>& obs,
                                      const std::vector<double>& weights, double sphere_radius,
                                      const HandEyeSolution& start, CentreModelOptions* options);

// The split test of a centre model: do the used samples before and from some point of the
// session order agree on one hand-eye and one sphere? A sensor bumped on the flange, or a sphere
// knocked, part-way through the measuring program moves the parameters of the later samples.
// Real robots err alike at poses of one flange orientation, which the centre model does not
// model, so the test adds an error shared by each group (obs.group), sigma `shared_sigma_mm`
// per axis: W_g = (C_g + s^2 1 1^T)^-1 over the group's stacked centres (Woodbury), a sample
// alone at its orientation W' = (C_i + s^2 I)^-1. With s = infinity every group has a free
// offset (the test then holds whatever the robot's error per orientation, and the samples alone
// at their orientation carry nothing). For every split k scanned, Rao's score test
// of theta + delta for the samples from k on, at the model's theta:
//   g = d/d delta of the cost, H, A, B the information of theta, delta and across,
//   chi2_k = g'^T V^+ g',  g' = g - B H^-1 g_theta,  V = A - B H^-1 B^T
//   (chi^2 with rank V degrees of freedom when nothing moved),
//   delta = -V^+ g'  (the later part's parameters minus the earlier part's, linearised),
// V^+ (and H^+) the pseudo-inverses over the directions the data determine. The splits scanned
// leave at least a tenth of the used samples (and 4) on each side, at most `max_splits` of them
// evenly spaced; the limit is Bonferroni-corrected over them. When there are more splits than
// that, the split reported is refined to where the statistic peaks between the scanned
// neighbours of the best scanned one (every split there evaluated; with max_splits 1 the middle
// split alone); the test (chi2 against limit) stays the one over the splits scanned.
// What the later part may change: everything (9), the hand-eye only (6: a sensor bumped, the
// sphere where it was), the sphere centre only (3: the sphere knocked).
enum class SplitMoves { kAll, kHandEye, kSphere };

struct SplitTest {
  bool ok = false;  // False when too few samples or no model.
  // Index of the first observation of the later part, at the split where the statistic peaks
  // (refined between the scanned splits, see above).
  size_t first_later = 0;
  double chi2 = 0.0;  // The largest chi2 / limit over the splits scanned: the test's statistic.
  double peak_chi2 = 0.0;  // The statistic at first_later (>= chi2; equal without refinement).
  int dof = 0;             // Its degrees of freedom (9 unless a part lacks orientations).
  double limit = 0.0;      // chi^2 quantile at the level asked, over the splits scanned.
  int splits = 0;          // Splits scanned.
  int family = 1;          // Tests sharing the level with this one (Bonferroni, with the splits).
  SplitMoves moves = SplitMoves::kAll;  // What the later part was let change.
  // Later minus earlier at first_later: hand-eye rotation (rad, about the flange axes),
  // translation (mm), sphere centre (mm).
  Eigen::Matrix<double, 9, 1> delta = Eigen::Matrix<double, 9, 1>::Zero();
  // The limit at `level` for this split's dof, the splits scanned and the family.
  double LimitAt(double level) const;
};

SplitTest TestSplits(const CentreModel& model, const std::vector<CenterObservation>& obs,
                     const std::vector<double>& weights, double shared_sigma_mm, double level,
                     int max_splits = 64, SplitMoves moves = SplitMoves::kAll, int family = 1);

// The move from `base` to `moved` of a hand-eye: rotation (deg, the rotation vector of
// moved * base^-1), translation (mm), and the largest of the six in `sigma` (rotation deg,
// translation mm).
struct HandEyeMove {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  double sigmas = 0.0;
};
HandEyeMove MoveOf(const Eigen::Isometry3d& base, const Eigen::Isometry3d& moved,
                   const Eigen::Matrix<double, 6, 1>& sigma);

// Sign of the normal component of the sphere centre that `solution` predicts for `o`.
int PredictedSide(const CenterObservation& o, const HandEyeSolution& solution);

// First guess of every free side (side_fixed false) from the motion alone: within each
// translation group by the rigidity of its motion, across groups by the rotation stage's fit,
// lone samples from a preliminary solution. Throws CalibrationError when the sides given
// mirror the frame. Adds a warning when the lone samples' sides do not settle.
void InferInitialSides(std::vector<CenterObservation>* obs, const std::vector<double>& weights,
                       const std::vector<bool>& side_fixed, double sphere_radius,
                       std::vector<std::string>* warnings);

struct SideSearchOptions {
  CentreModelOptions model;  // The model the patterns are scored with. Defaults of it.
  // Samples the noise cannot decide that are searched exhaustively (2^N re-fits). Default 10.
  int max_exhaustive = 10;
  // Candidates re-fitted per round (the others are scored at the fixed solution). Default 16.
  int refits_per_round = 16;
  int max_moves = 30;  // Improving moves at most. Default 30.
  // Group flips re-fitted per round; with more groups, those best at the fixed solution.
  // Default 24.
  int max_group_refits = 24;
  // More free samples than this: the search runs on an even subsample of this size and the
  // other sides follow its solution (0: never). Default 2000.
  int max_search_samples = 2000;
  // A sample is "side ambiguous" when both of its sides fit within this whitened squared
  // residual (chi^2 with 3 dof at 99%) and the choice moves the hand-eye by more than
  // ambiguous_shift_sigma of its 1 sigma. Defaults 11.34 and 1.
  double both_fit_chi2 = 11.34;
  double ambiguous_shift_sigma = 1.0;
  // The ambiguity of a side is judged by a re-fit with it flipped where the one-step estimate of
  // the flip's shift is within a factor two of mattering, for at most 20 samples and at most
  // this many used samples summed over those re-fits (the one-step estimate stands for the
  // rest: it is the closer the more samples share the fit). 0: the estimate alone; negative:
  // no ambiguity judged at all (ambiguous and flip_shift_sigma stay empty). Default 20000.
  int max_flip_refit_samples = 20000;
};

struct SideSearchResult {
  std::vector<int> sides;       // Per observation; the fixed ones unchanged.
  std::vector<bool> ambiguous;  // Per observation: side ambiguous (never a fixed one).
  // Per observation: how far flipping the side moves the hand-eye, in its sigmas (max over the
  // six parameters); 0 for fixed or unused samples.
  std::vector<double> flip_shift_sigma;
  int changed = 0;    // Sides that differ from the start.
  CentreModel model;  // The centre model at the chosen sides.
};

// Searches the free sides of the used samples for the pattern with the lowest robust cost of
// the centre model: every whole-pattern move (all +, all -, every side flipped), every group flip
// and every single flip (best first, re-fitted), then every pattern of the samples both of whose
// sides fit.
SideSearchResult SearchSides(const std::vector<CenterObservation>& obs,
                             const std::vector<double>& weights,
                             const std::vector<bool>& side_fixed, double sphere_radius,
                             const HandEyeSolution& start, const SideSearchOptions& options);

}  // namespace spherecal
