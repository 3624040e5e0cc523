// Accuracy and uncertainty-coverage study on simulated sessions: for each noise regime and
// method, calibrates N seeds and prints the RMS error of the hand-eye translation (mm) and
// rotation (deg) against the simulator's truth, and how often each component of the true error
// falls inside the reported +-1 sigma. Usage: spherecal_accuracy_study [N] [methods...]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/calibration.h"
#include "core/error.h"
#include "core/simulator.h"

using namespace spherecal;

struct Regime {
  const char* name;
  double sensor, repeat, error, orient;
  int extra;
};

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 30;
  std::vector<std::string> methods;
  for (int i = 2; i < argc; ++i) methods.push_back(argv[i]);
  if (methods.empty()) methods = {"paper", "joint", "eiv"};
  const Regime regimes[] = {
      {"default", 0.02, 0.015, 0.08, 0.005, 0},
      {"robot-dominated", 0.01, 0.03, 0.25, 0.01, 0},
      {"sensor-dominated", 0.08, 0.002, 0.005, 0.0005, 0},
      {"default+6 extra orientations", 0.02, 0.015, 0.08, 0.005, 6},
  };
  for (const Regime& g : regimes) {
    for (const std::string& m : methods) {
      double se_t = 0, se_r = 0;
      int inside_t = 0, inside_r = 0, count = 0, failed = 0;
      for (int seed = 1; seed <= n; ++seed) {
        SimulatorOptions o;
        o.seed = 1000 + seed;
        o.sensor_noise_mm = g.sensor;
        o.robot_repeatability_mm = g.repeat;
        o.robot_error_mm = g.error;
        o.robot_orientation_error_deg = g.orient;
        o.extra_orientations = g.extra;
        const SimulatedSession s = Simulate(o);
        CalibrationOptions c;
        c.method = m;
        CalibrationResult r;
        try {
          r = Calibrate(s.session, c);
        } catch (const std::exception& e) {
          ++failed;
          continue;
        }
        const Eigen::Isometry3d& est = r.solution.flange_from_sensor;
        const Eigen::Vector3d dt = est.translation() - s.truth.flange_from_sensor.translation();
        const Eigen::AngleAxisd aa(est.linear() * s.truth.flange_from_sensor.linear().transpose());
        const Eigen::Vector3d dr = aa.axis() * aa.angle() * 180.0 / M_PI;
        se_t += dt.squaredNorm();
        se_r += dr.squaredNorm();
        for (int k = 0; k < 3; ++k) {
          inside_t += std::abs(dt[k]) <= r.std_translation_mm[k];
          inside_r += std::abs(dr[k]) <= r.std_rotation_deg[k];
        }
        ++count;
      }
      std::printf("%-30s %-12s n=%3d fail=%d  |dt| rms %.4f mm  |dr| rms %.4f deg  coverage t %.0f%% r %.0f%%\n",
                  g.name, m.c_str(), count, failed, std::sqrt(se_t / std::max(1, count)),
                  std::sqrt(se_r / std::max(1, count)), 100.0 * inside_t / std::max(1, 3 * count),
                  100.0 * inside_r / std::max(1, 3 * count));
      std::fflush(stdout);
    }
  }
  return 0;
}
