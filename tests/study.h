// Monte-Carlo study on simulated sessions: accuracy of the hand-eye against the simulator's
// truth and coverage of the reported 1-sigma uncertainty. Used by the coverage test and by the
// accuracy-study program whose output is the README's table.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/calibration.h"
#include "core/simulator.h"

namespace spherecal {

struct NoiseRegime {
  std::string name;
  double sensor_noise_mm, robot_repeatability_mm, robot_error_mm, robot_orientation_error_deg;
  int extra_orientations;
};

// The regimes of the README's table.
inline std::vector<NoiseRegime> StudyRegimes() {
  return {
      {"default", 0.02, 0.015, 0.08, 0.005, 0},
      {"robot-dominated", 0.01, 0.03, 0.25, 0.01, 0},
      {"sensor-dominated", 0.08, 0.002, 0.005, 0.0005, 0},
      {"default + 6 arbitrary poses", 0.02, 0.015, 0.08, 0.005, 6},
  };
}

struct StudyResult {
  int sessions = 0, failed = 0;
  double rms_translation_mm = 0.0, rms_rotation_deg = 0.0;     // RMS of the error vector norms.
  double coverage_translation = 0.0, coverage_rotation = 0.0;  // Fraction of components in 1 sigma.
};

// Calibrates `sessions` seeds (first_seed, first_seed + 1, ...) of a regime with a method.
inline StudyResult RunStudy(const NoiseRegime& g, const std::string& method, int sessions,
                            unsigned first_seed = 1001) {
  StudyResult out;
  double se_t = 0, se_r = 0;
  int inside_t = 0, inside_r = 0;
  for (int k = 0; k < sessions; ++k) {
    SimulatorOptions o;
    o.seed = first_seed + static_cast<unsigned>(k);
    o.sensor_noise_mm = g.sensor_noise_mm;
    o.robot_repeatability_mm = g.robot_repeatability_mm;
    o.robot_error_mm = g.robot_error_mm;
    o.robot_orientation_error_deg = g.robot_orientation_error_deg;
    o.extra_orientations = g.extra_orientations;
    const SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.method = ParseMethod(method, "method");
    CalibrationResult r;
    try {
      r = Calibrate(s.session, c);
    } catch (const std::exception&) {
      ++out.failed;
      continue;
    }
    const Eigen::Isometry3d& est = r.solution.flange_from_sensor;
    const Eigen::Vector3d dt = est.translation() - s.truth.flange_from_sensor.translation();
    const Eigen::AngleAxisd aa(est.linear() * s.truth.flange_from_sensor.linear().transpose());
    const Eigen::Vector3d dr = aa.axis() * aa.angle() * 180.0 / 3.14159265358979323846;
    se_t += dt.squaredNorm();
    se_r += dr.squaredNorm();
    for (int i = 0; i < 3; ++i) {
      inside_t += r.has_std && std::abs(dt[i]) <= r.std_translation_mm[i];
      inside_r += r.has_std && std::abs(dr[i]) <= r.std_rotation_deg[i];
    }
    ++out.sessions;
  }
  const int n = std::max(1, out.sessions);
  out.rms_translation_mm = std::sqrt(se_t / n);
  out.rms_rotation_deg = std::sqrt(se_r / n);
  out.coverage_translation = static_cast<double>(inside_t) / (3 * n);
  out.coverage_rotation = static_cast<double>(inside_r) / (3 * n);
  return out;
}

}  // namespace spherecal
