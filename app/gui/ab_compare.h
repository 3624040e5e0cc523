// A/B comparison of two solves of one session (issue 19): the operator pins a result as A, and
// every later result is B. What B changed against A, per hand-eye parameter, in the 1 sigma of
// that difference, and whether it is significant.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/calibration.h"

namespace spherecal {

// The six parameters of a comparison, in this order: rotation about the flange axes x, y, z
// (deg), then translation along them (mm); the order of CalibrationResult::judged_sigma.
using HandEyeVector = Eigen::Matrix<double, 6, 1>;

// How the 1 sigma of B - A was obtained.
enum class DifferenceSigma {
  kNone,    // A or B has no 1 sigma (closed_form, or no judged sigma): no significance.
  kShared,  // Same model, sample sets that share samples: WindowDifferenceSigma at A's 1 sigma.
  kIndependent,  // Another model (method, options): sqrt(sigma_A^2 + sigma_B^2).
};

struct AbComparison {
  // B - A: the rotation of B against A about the flange axes (the rotation vector of
  // R_B R_A^T, deg, as core/signs.h MoveOf), and t_B - t_A (mm, flange frame).
  HandEyeVector delta = HandEyeVector::Zero();
  // The 1 sigma of each component of delta (0 with kNone).
  HandEyeVector sigma = HandEyeVector::Zero();
  DifferenceSigma basis = DifferenceSigma::kNone;
  int used_a = 0, used_b = 0;  // Samples each solve used.
  int common = 0;              // Used by both.
  // |delta| / sigma, per component (0 with kNone), and the largest of them with its index.
  HandEyeVector ratio = HandEyeVector::Zero();
  double largest_ratio = 0.0;
  int largest = 0;
  // The limit above which a component's |delta| / sigma is significant: the two-sided normal
  // quantile at 99%, Bonferroni-corrected over the 6 parameters (WindowShiftLimitSigma(0.99,
  // 1), 3.14).
  double limit_sigma = 0.0;

  bool significant() const {
    return basis != DifferenceSigma::kNone && largest_ratio > limit_sigma;
  }
  // "Δty +0.412 mm is 5.3σ (limit 3.14σ, 99% over the 6 parameters): significant", or
  // "not significant: at most 1.2σ (Δty) of 3.14σ"; "no σ: ..." with kNone.
  std::string Summary() const;
  // How sigma was computed, one sentence, e.g. "σ of B − A: A and B share 29 used samples of 30
  // and 29, same method and options (core WindowDifferenceSigma at A's 1σ)".
  std::string BasisText() const;
};

// Component names of a HandEyeVector: "Δθx", "Δθy", "Δθz", "Δx", "Δy", "Δz"; units "deg" or
// "mm".
const char* DifferenceName(int k);
const char* DifferenceUnit(int k);

// The 1 sigma a move of `r`'s hand-eye is measured in (rotation deg, then translation mm): its
// std where that includes the robot's error (or where no other was judged), else judged_sigma,
// the centre model's at the data's robot scale; zero where neither exists.
HandEyeVector HandEyeSigma(const CalibrationResult& r);

// True when `a` and `b` solve the same model, so that only the samples (window, rejections) or
// sides differ: the same method, radius estimation, robust loss and scale, and robot accuracy.
bool SameModel(const Decisions& a, const Decisions& b);

// B against A: results of one session (in session order) and the decisions each was solved for.
// With the same model (SameModel) the two estimates share the samples used by both, and the
// difference's sigma is that of the sample sets (WindowDifferenceSigma at A's 1 sigma); with
// another model they are taken as independent (their real difference's sigma is smaller, as
// they share the data: a difference found significant is so).
AbComparison CompareAb(const CalibrationResult& a, const Decisions& decisions_a,
                       const CalibrationResult& b, const Decisions& decisions_b);

}  // namespace spherecal
