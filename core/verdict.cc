#include "core/verdict.h"

#include <algorithm>
#include <cmath>

namespace spherecal {

std::string VerdictLevelName(VerdictLevel level) {
  switch (level) {
    case VerdictLevel::kPass:
      return "pass";
    case VerdictLevel::kWarn:
      return "warn";
    case VerdictLevel::kFail:
      return "fail";
  }
  return "fail";
}

void Verdict::Add(VerdictLevel at_least, const std::string& reason) {
  // Failures before warnings, each in the order found.
  if (at_least == VerdictLevel::kFail) {
    auto it = std::find_if(reasons.begin(), reasons.end(),
                           [](const std::string& r) { return r.rfind("fail: ", 0) != 0; });
    reasons.insert(it, "fail: " + reason);
  } else {
    reasons.push_back("warn: " + reason);
  }
  level = std::max(level, at_least);
}

std::string Verdict::Headline() const {
  std::string name = VerdictLevelName(level);
  std::transform(name.begin(), name.end(), name.begin(), ::toupper);
  if (reasons.empty()) return name;
  std::string first = reasons.front();
  // Reasons carry a "fail: " or "warn: " prefix (Add); one read from a file may not.
  if (first.rfind("fail: ", 0) == 0 || first.rfind("warn: ", 0) == 0) first = first.substr(6);
  std::string out = name + ": " + first;
  if (reasons.size() > 1) out += " (+" + std::to_string(reasons.size() - 1) + " more)";
  return out;
}

bool VerdictOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(influence_warn_sigma > 0 && influence_fail_sigma >= influence_warn_sigma))
    return fail("influence limits: expected 0 < warn <= fail");
  if (!(radius_warn_sigma > 0 && radius_fail_sigma >= radius_warn_sigma && radius_floor_mm >= 0))
    return fail("radius limits: expected 0 < warn <= fail, floor >= 0");
  if (!(chi2_level > 0.5 && chi2_level < 1)) return fail("chi2 level: expected (0.5, 1)");
  return true;
}

double NormalQuantile(double p) {
  // Acklam's rational approximation's central and tail forms (|error| < 1e-8).
  double z;
  {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    if (p > 0.97575) {
      const double q = std::sqrt(-2 * std::log(1 - p));
      z = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
          ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else if (p < 0.02425) {
      const double q = std::sqrt(-2 * std::log(p));
      z = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
          ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else {
      const double q = p - 0.5, r = q * q;
      z = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
          (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    }
  }
  return z;
}

double Chi2Quantile(double dof, double level) {
  const double z = NormalQuantile(level);
  const double k = 2.0 / (9.0 * dof);
  const double t = 1.0 - k + z * std::sqrt(k);
  return dof * t * t * t;
}

}  // namespace spherecal
