// Prints the README's verdict table: per simulated cell, good or faulty, how often the verdict
// is pass / warn / fail, and the worst translation error a result that did not fail had.
// Usage: spherecal_verdict_study [SEEDS=20] [v: one line per seed | w: with the paper's r/R
// window, and the window's stability (window_shift_sigma) per cell]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include "core/calibration.h"
#include "core/simulator.h"
using namespace spherecal;
struct Case {
  std::string name;
  SimulatorOptions o;
  bool good;
  int wrong_sides = 0;
};
int main(int argc, char** argv) {
  int n = argc > 1 ? atoi(argv[1]) : 20;
  const bool windowed = argc > 2 && std::string(argv[2]) == "w";
  bool verbose = argc > 2 && !windowed;
  std::vector<Case> cases;
  auto add = [&](std::string name, bool good, auto f, int ws = 0) {
    Case c;
    c.name = name;
    c.good = good;
    f(c.o);
    c.wrong_sides = ws;
    cases.push_back(c);
  };
  add("paper default", true, [](SimulatorOptions&) {});
  add("robot-dominated", true, [](SimulatorOptions& o) {
    o.sensor_noise_mm = 0.01;
    o.robot_repeatability_mm = 0.03;
    o.robot_error_mm = 0.25;
    o.robot_orientation_error_deg = 0.01;
  });
  add("sensor-dominated", true, [](SimulatorOptions& o) {
    o.sensor_noise_mm = 0.08;
    o.robot_repeatability_mm = 0.002;
    o.robot_error_mm = 0.005;
    o.robot_orientation_error_deg = 0.0005;
  });
  add("+6 arbitrary", true, [](SimulatorOptions& o) { o.extra_orientations = 6; });
  add("near-centre 0.5mm", true, [](SimulatorOptions& o) {
    o.preset = "near-centre";
    o.steps_per_group = 6;
    o.robot_error_mm = 0.5;
  });
  add("near-centre 0.08mm", true, [](SimulatorOptions& o) {
    o.preset = "near-centre";
    o.steps_per_group = 6;
  });
  add("radius +3%", false, [](SimulatorOptions& o) { o.radius_error = 0.03; });
  add("near-c radius +3%", false, [](SimulatorOptions& o) {
    o.preset = "near-centre";
    o.steps_per_group = 6;
    o.robot_error_mm = 0.5;
    o.radius_error = 0.03;
  });
  add("scale +0.5%", false, [](SimulatorOptions& o) { o.profile_scale_error = 0.005; });
  add("bump 1mm 0.2deg", false, [](SimulatorOptions& o) {
    o.bump_mm = 1.0;
    o.bump_deg = 0.2;
  });
  add(
      "3 wrong sides given", false,
      [](SimulatorOptions& o) {
        o.extra_orientations = 6;
        o.record_side = true;
      },
      3);
  printf(
      "| case | seeds | pass | warn | fail | exit-3 | trans err mm median | worst err not failed "
      "|\n");
  for (const Case& c : cases) {
    std::map<std::string, int> levels;
    int errors = 0;
    double worst = 0;
    std::vector<double> errs;
    std::map<std::string, int> reasons;
    std::vector<double> shifts, in_result;
    for (int seed = 1; seed <= n; ++seed) {
      SimulatorOptions o = c.o;
      o.seed = 1000 + seed;
      SimulatedSession s = Simulate(o);
      if (c.wrong_sides) {
        for (int k = 0; k < c.wrong_sides; ++k) {
          auto& smp = s.session.samples[5 + 7 * k];
          smp.side = -*smp.side;
        }
      }
      try {
        CalibrationOptions options;
        if (windowed) options.window = ParseWindowSpec("paper");
        CalibrationResult r = Calibrate(s.session, options);
        if (r.window_shift_sigma >= 0) shifts.push_back(r.window_shift_sigma);
        if (r.window_shift_result_sigma >= 0) in_result.push_back(r.window_shift_result_sigma);
        double e =
            (r.solution.flange_from_sensor.translation() - s.truth.flange_from_sensor.translation())
                .norm();
        errs.push_back(e);
        std::string l = VerdictLevelName(r.verdict.level);
        levels[l]++;
        if (l != "fail") worst = std::max(worst, e);
        for (auto& x : r.verdict.reasons) reasons[x.substr(0, 40)]++;
        if (verbose)
          printf("  %s seed %d %s err %.2f chi2 %.0f/%.0f robot %.3f eiv %.3f R %.3f+-%.3f\n",
                 c.name.c_str(), seed, l.c_str(), e, r.chi2, r.chi2_dof, r.robot_sigma_from_data_mm,
                 r.solution.variance_factor * 0.05, r.radius_from_data_mm,
                 r.radius_from_data_sigma_mm);
      } catch (std::exception& e) {
        errors++;
        if (verbose) printf("  seed %d: %s\n", seed, e.what());
      }
    }
    std::sort(errs.begin(), errs.end());
    printf("| %s | %d | %d | %d | %d | %d | %.2f | %.2f |\n", c.name.c_str(), n, levels["pass"],
           levels["warn"], levels["fail"], errors, errs.empty() ? 0 : errs[errs.size() / 2], worst);
    if (!shifts.empty()) {
      std::sort(shifts.begin(), shifts.end());
      std::sort(in_result.begin(), in_result.end());
      printf(
          "      window shift, sigma of the difference: median %.2f, max %.2f; in the result's "
          "sigma: median %.2f, max %.2f\n",
          shifts[shifts.size() / 2], shifts.back(), in_result[in_result.size() / 2],
          in_result.back());
    }
    for (auto& [r, k] : reasons) printf("      %3d  %s\n", k, r.c_str());
  }
}
