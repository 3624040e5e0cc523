// A verdict on every result (issue 15): pass, warn or fail, with the reasons, each naming the
// samples or the quantity and what to do. Computed by the calibration from its own data; the
// tests measure it on the simulator (good cells pass, faulty ones do not, README).
#pragma once

#include <string>
#include <vector>

namespace spherecal {

enum class VerdictLevel { kPass, kWarn, kFail };

// "pass", "warn" or "fail".
std::string VerdictLevelName(VerdictLevel level);

struct Verdict {
  VerdictLevel level = VerdictLevel::kPass;
  std::vector<std::string> reasons;  // Worst first; empty on a pass.

  // Raises the level to at least `level` and adds the reason.
  void Add(VerdictLevel at_least, const std::string& reason);
  // "PASS", "WARN: <first reason> (+N more)" or "FAIL: ...": one line for a terminal.
  std::string Headline() const;
};

struct VerdictOptions {
  // (The operator's 1 sigma target is a decision: Decisions::target_mm / target_deg.)
  // Leaving one sample out may move the hand-eye by this many sigma before a warning / a
  // failure. Defaults 2 and 3.
  double influence_warn_sigma = 2.0;
  double influence_fail_sigma = 3.0;
  // The radius the data give may differ from the certified one by this many sigma (and more
  // than radius_floor_mm) before a warning / a failure. Defaults 2, 3 and 0.01 mm.
  double radius_warn_sigma = 2.0;
  double radius_fail_sigma = 3.0;
  double radius_floor_mm = 0.01;
  // Level of the chi^2 test of the centres' scatter against the model. Default 0.999.
  double chi2_level = 0.999;

  // True if every field is in range; otherwise false and *error names the field.
  bool IsValid(std::string* error) const;
};

// Quantile of the standard normal distribution at probability p in (0, 1) (Acklam's rational
// approximation, relative error below 1.2e-9).
double NormalQuantile(double p);

// Upper quantile of chi^2 with `dof` degrees of freedom at probability `level` (Wilson-Hilferty;
// within 1% for dof >= 3 at the levels used here).
double Chi2Quantile(double dof, double level);

}  // namespace spherecal
