#include "app/gui/result_change.h"

#include <algorithm>

#include "app/gui/ab_compare.h"
#include "core/signs.h"
#include "views/style.h"

namespace spherecal {

ResultChange CompareResults(const CalibrationResult& before, const CalibrationResult& after) {
  ResultChange c;
  // As the window's stability check (AssessWindow): in the result's 1 sigma where it includes
  // the robot's error, else in the sigma the verdict judged the result in (a sensor-noise-only
  // sigma would make every move look large).
  const HandEyeVector sigma = HandEyeSigma(before);
  const HandEyeMove move =
      MoveOf(before.solution.flange_from_sensor, after.solution.flange_from_sensor, sigma);
  c.translation_mm = move.translation_mm.norm();
  c.rotation_deg = move.rotation_deg.norm();
  if (sigma.allFinite() && sigma.minCoeff() > 0) c.shift_sigma = std::min(move.sigmas, 1e6);
  const size_t n = std::min(before.samples.size(), after.samples.size());
  for (size_t i = 0; i < n; ++i) {
    const SampleResult& a = before.samples[i];
    const SampleResult& b = after.samples[i];
    if (a.status != SampleStatus::kUsed || b.status != SampleStatus::kUsed) continue;
    if (a.side == 0 || b.side == 0 || a.side == b.side || b.side_from_operator) continue;
    c.sides.push_back({static_cast<int>(i), b.id, a.side, b.side});
  }
  return c;
}

std::string ResultChange::Text() const {
  if (!announce()) return "";
  std::string out = decision.empty() ? "" : decision + ": ";
  if (jumped()) {
    out += Format("the hand-eye moved %.3f mm / %.3f° (%.1fσ of the previous result)",
                  translation_mm, rotation_deg, shift_sigma);
  }
  if (!sides.empty()) {
    out += jumped() ? "; " : "";
    std::string list;
    for (size_t k = 0; k < sides.size() && k < 4; ++k) {
      list += (k ? ", " : "") + sides[k].id + " " + (sides[k].before > 0 ? "+" : "−") + " → " +
              (sides[k].after > 0 ? "+" : "−");
    }
    if (sides.size() > 4) list += Format(" and %zu more", sides.size() - 4);
    out += (sides.size() == 1 ? "inferred side changed: " : "inferred sides changed: ") + list;
  }
  return out;
}

}  // namespace spherecal
