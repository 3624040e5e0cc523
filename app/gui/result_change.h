// What a new result changed against the one before it (issue 19 #2: moving an r/R bound from
// 0.92 to 0.97 moved a hand-eye by 65 mm and flipped an inferred side without a word). The
// window announces every inferred side that changed and every move of the hand-eye larger than
// kResultJumpSigma of the previous result's 1 sigma, in the status bar and the Review panel.
#pragma once

#include <string>
#include <vector>

#include "core/calibration.h"

namespace spherecal {

// A move of the hand-eye above this many of the previous result's 1 sigma is announced.
constexpr double kResultJumpSigma = 3.0;

struct ResultChange {
  struct Side {
    int index = 0;  // Session order.
    std::string id;
    int before = 0, after = 0;  // +1 / -1.
  };
  // The decisions that changed (DescribeChange), e.g. "r/R window [0.6, 0.92] -> [0.6, 0.97]";
  // may be empty.
  std::string decision;
  // The largest move of the six hand-eye parameters in the previous result's 1 sigma (its
  // std where that includes the robot's error, else the sigma its influence was judged in);
  // -1 when the previous result has no sigma.
  double shift_sigma = -1.0;
  double translation_mm = 0.0, rotation_deg = 0.0;  // Norms of the move.
  // Samples used in both results whose side the search (not the operator) changed.
  std::vector<Side> sides;

  bool jumped() const { return shift_sigma > kResultJumpSigma; }
  // Something the operator must be told.
  bool announce() const { return jumped() || !sides.empty(); }
  // One line: "r/R window ... -> ...: the hand-eye moved 65.2 mm / 1.204° (12.3σ of the
  // previous result); side of x04 changed + -> −" (empty when nothing is to be announced).
  std::string Text() const;
};

// `after` against `before` (results of the same session, in session order).
ResultChange CompareResults(const CalibrationResult& before, const CalibrationResult& after);

}  // namespace spherecal
