#include "app/gui/ab_compare.h"

#include <algorithm>
#include <cmath>

#include "core/signs.h"
#include "views/style.h"

namespace spherecal {

namespace {
bool Positive(const HandEyeVector& v) { return v.allFinite() && v.minCoeff() > 0; }
}  // namespace

const char* DifferenceName(int k) {
  static const char* const kNames[] = {"Δθx", "Δθy", "Δθz", "Δx", "Δy", "Δz"};
  return k >= 0 && k < 6 ? kNames[k] : "";
}

const char* DifferenceUnit(int k) { return k < 3 ? "deg" : "mm"; }

HandEyeVector HandEyeSigma(const CalibrationResult& r) {
  HandEyeVector sigma = r.judged_sigma;
  if (r.has_std && (r.sigma_includes_robot || !Positive(sigma))) {
    sigma << r.std_rotation_deg, r.std_translation_mm;
  }
  return Positive(sigma) ? sigma : HandEyeVector::Zero();
}

bool SameModel(const Decisions& a, const Decisions& b) {
  return a.method == b.method && a.estimate_radius == b.estimate_radius &&
         a.robust_loss == b.robust_loss && a.robust_scale_sigma == b.robust_scale_sigma &&
         a.robot_accuracy_mm == b.robot_accuracy_mm && a.robot_accuracy_deg == b.robot_accuracy_deg;
}

AbComparison CompareAb(const CalibrationResult& a, const Decisions& decisions_a,
                       const CalibrationResult& b, const Decisions& decisions_b) {
  AbComparison c;
  const HandEyeMove move =
      MoveOf(a.solution.flange_from_sensor, b.solution.flange_from_sensor, HandEyeVector::Ones());
  c.delta << move.rotation_deg, move.translation_mm;
  for (size_t i = 0; i < std::min(a.samples.size(), b.samples.size()); ++i) {
    c.common +=
        a.samples[i].status == SampleStatus::kUsed && b.samples[i].status == SampleStatus::kUsed;
  }
  for (const SampleResult& s : a.samples) c.used_a += s.status == SampleStatus::kUsed;
  for (const SampleResult& s : b.samples) c.used_b += s.status == SampleStatus::kUsed;
  c.limit_sigma = WindowShiftLimitSigma(0.99, 1);
  const HandEyeVector sa = HandEyeSigma(a), sb = HandEyeSigma(b);
  if (SameModel(decisions_a, decisions_b) && Positive(sa) && c.common > 0) {
    c.basis = DifferenceSigma::kShared;
    c.sigma = WindowDifferenceSigma(sa, c.used_a, c.used_b, c.common);
  } else if (Positive(sa) && Positive(sb)) {
    c.basis = DifferenceSigma::kIndependent;
    c.sigma = (sa.array().square() + sb.array().square()).sqrt().matrix();
  }
  if (c.basis == DifferenceSigma::kNone) return c;
  c.ratio = (c.delta.array().abs() / c.sigma.array()).matrix();
  c.largest_ratio = c.ratio.maxCoeff(&c.largest);
  return c;
}

std::string AbComparison::Summary() const {
  if (basis == DifferenceSigma::kNone) {
    return "no σ of B − A: A or B has no uncertainty (closed_form), so no significance";
  }
  const std::string value = Format("%s %+.*f %s", DifferenceName(largest), largest < 3 ? 4 : 3,
                                   delta[largest], DifferenceUnit(largest));
  if (significant()) {
    return Format("significant: %s is %.2fσ (limit %.2fσ: 99%% over the 6 parameters)",
                  value.c_str(), largest_ratio, limit_sigma);
  }
  return Format("not significant: the largest, %s, is %.2fσ (limit %.2fσ)", value.c_str(),
                largest_ratio, limit_sigma);
}

std::string AbComparison::BasisText() const {
  switch (basis) {
    case DifferenceSigma::kShared:
      return Format(
          "σ of B − A: same model, A and B share %d of their %d and %d used samples; the σ of "
          "the difference of the sample sets, at A's 1σ (core WindowDifferenceSigma)",
          common, used_a, used_b);
    case DifferenceSigma::kIndependent:
      return "σ of B − A: another method or options, A's and B's 1σ taken as independent, "
             "√(σA² + σB²) (they share the data, so the real σ is smaller: a significant "
             "difference is real)";
    case DifferenceSigma::kNone:
      break;
  }
  return "σ of B − A: none (A or B reports no uncertainty)";
}

}  // namespace spherecal
