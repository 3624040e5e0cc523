// The flags that choose how to calibrate, one definition for every command that calibrates
// (calibrate, report, gui --screenshot): --method, --window, --estimate-radius,
// --robot-accuracy, --robust-loss, --robust-scale, --max-iterations, --reject, --side, --target
// and --review. A flag not given leaves the options it is applied to as they were.
#pragma once

#include <string>

#include "core/calibration.h"
#include "core/session.h"

namespace CLI {
class App;
}

namespace spherecal {

struct CalibrationFlags {
  std::string method;            // --method NAME (core/methods.h); empty: not given.
  std::string window;            // --window LO,HI | paper | none; empty: not given.
  bool estimate_radius = false;  // --estimate-radius (turns it on).
  std::string robot_accuracy;    // --robot-accuracy MM,DEG; empty: not given.
  std::string robust_loss;       // --robust-loss huber|cauchy|none; empty: not given.
  double robust_scale = 0.0;     // --robust-scale SIGMAS; 0: not given.
  int max_iterations = 0;        // --max-iterations N; 0: not given.
  std::string reject;            // --reject ID,ID,...; empty: none.
  std::string sides;             // --side ID=+,ID=-,...; empty: none.
  std::string target;            // --target MM,DEG; empty: not given.
  std::string review;            // --review review.json; empty: not given.

  // True when no flag was given.
  bool Empty() const;
};

// Registers the flags on `app` (--review excludes the decision flags it holds).
void AddCalibrationOptions(CLI::App* app, CalibrationFlags* flags);

// `base` with the flags given applied, checked against `session` (the ids of --reject and
// --side, --review's file): InputError naming the flag (or the file and its field) otherwise.
// --review replaces base's decisions first; the flags it does not exclude (--side, --target,
// --max-iterations) then apply on top.
CalibrationOptions ApplyCalibrationFlags(const CalibrationFlags& flags, const Session& session,
                                         CalibrationOptions base);

// The flags' own checks, before any file is read (a bad --window or --method fails at once).
void CheckCalibrationFlags(const CalibrationFlags& flags);

}  // namespace spherecal
