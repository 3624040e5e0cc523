// The study behind the README's verify table (issue 18): for each seed, a reference from a
// calibration of a simulated paper cell (its result.json), then short verify sessions at random
// orientations of the same cell, with the hand-eye as calibrated and moved by 0.5 mm / 0.1 deg.
// Prints how often each is called still valid / moved / inconclusive, and how often the
// estimated change is within 2 sigma of the true one (every component).
//   spherecal_verify_study [SEEDS=50] [POSES=5] [v] [sphere-moved]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/calibration.h"
#include "core/result_io.h"
#include "core/signs.h"
#include "core/simulator.h"
#include "core/verify.h"

using namespace spherecal;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 50;
  const int poses = argc > 2 ? std::atoi(argv[2]) : 5;
  bool verbose = false;
  VerifyOptions options;
  for (int a = 3; a < argc; ++a) {
    verbose |= std::strcmp(argv[a], "v") == 0;
    // "sphere-moved": the centre free, as `verify --sphere-moved`.
    options.sphere_moved |= std::strcmp(argv[a], "sphere-moved") == 0;
  }
  struct Row {
    const char* name;
    double mm, deg;
    int valid = 0, moved = 0, inconclusive = 0, failed = 0, within = 0, count = 0;
  };
  Row rows[] = {{"unmoved", 0.0, 0.0},
                {"moved 0.5 mm / 0.1 deg", 0.5, 0.1},
                {"moved 0.2 mm / 0.04 deg", 0.2, 0.04},
                {"moved 1 mm / 0.2 deg", 1.0, 0.2}};
  for (int k = 0; k < seeds; ++k) {
    SimulatorOptions cal;
    cal.seed = 3001 + static_cast<unsigned>(k);
    const SimulatedSession calibration = Simulate(cal);
    const CalibrationResult old = Calibrate(calibration.session, CalibrationOptions());
    const ReferenceHandEye reference = ReferenceFromJson(ResultToJson(calibration.session, old),
                                                         calibration.session, "result.json");
    for (Row& row : rows) {
      SimulatorOptions o;
      o.preset = "verify";
      o.seed = 5001 + static_cast<unsigned>(k);
      o.extra_orientations = poses;
      o.move_mm = row.mm;
      o.move_deg = row.deg;
      const SimulatedSession check = Simulate(o);
      ++row.count;
      VerifyResult v;
      try {
        v = Verify(check.session, reference, options);
      } catch (const std::exception& e) {
        ++row.failed;
        if (verbose) std::printf("seed %d %s: %s\n", k, row.name, e.what());
        continue;
      }
      if (v.level == VerifyLevel::kStillValid) ++row.valid;
      if (v.level == VerifyLevel::kMoved) ++row.moved;
      if (v.level == VerifyLevel::kInconclusive) ++row.inconclusive;
      const HandEyeMove truth =
          MoveOf(reference.flange_from_sensor, check.truth.flange_from_sensor, v.change_sigma);
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        inside &=
            std::abs(v.change.rotation_deg[a] - truth.rotation_deg[a]) <= 2.0 * v.change_sigma[a];
        inside &= std::abs(v.change.translation_mm[a] - truth.translation_mm[a]) <=
                  2.0 * v.change_sigma[3 + a];
      }
      row.within += inside ? 1 : 0;
      if (verbose) {
        std::printf(
            "seed %d %-24s chi2 %6.1f/%4.1f  change %.3f mm %.4f deg (true %.3f %.4f) "
            "sigma poses %.3f %.4f power %.2f %s%s\n",
            k, row.name, v.chi2, v.limit, v.change.translation_mm.norm(),
            v.change.rotation_deg.norm(), truth.translation_mm.norm(), truth.rotation_deg.norm(),
            v.change_sigma_poses.tail<3>().maxCoeff(), v.change_sigma_poses.head<3>().maxCoeff(),
            v.power, VerifyLevelName(v.level).c_str(), inside ? "" : "  (change outside 2 sigma)");
      }
    }
  }
  std::printf(
      "| hand-eye | still valid | moved | inconclusive | no result | change within 2 sigma |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | %d / %d | %d | %d | %d | %d / %d |\n", r.name, r.valid, r.count, r.moved,
                r.inconclusive, r.failed, r.within, r.count - r.failed);
  }
  return 0;
}
