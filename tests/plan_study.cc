// The study behind the README's plan table (issue 18): a plan of N poses for the simulated
// paper cell (from its start pose, with the true hand-eye as the approximate one), and the
// paper's plan with N poses; each simulated over many seeds (default noise) and calibrated with
// the default method. Prints the RMS error per component against the truth next to the
// predicted 1 sigma.
//   spherecal_plan_study [SEEDS=50] [SAMPLES=30] [FIRST_SEED=7001] [v]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/calibration.h"
#include "core/plan.h"
#include "core/signs.h"
#include "core/simulator.h"

using namespace spherecal;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 50;
  const int samples = argc > 2 ? std::atoi(argv[2]) : 30;
  const unsigned first_seed = argc > 3 ? static_cast<unsigned>(std::atoi(argv[3])) : 7001;
  const bool verbose = argc > 4;
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions po;
  po.samples = samples;
  const auto t0 = std::chrono::steady_clock::now();
  const Plan plan = MakePlan(cell, po);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("plan of %d poses from %d feasible candidates in %.2f s\n", samples,
              plan.feasible_candidates, seconds);
  const std::vector<PlannedPose> paper = PaperPlan(cell, po, samples);
  struct Row {
    const char* name;
    std::vector<PlannedPose> poses;
    Eigen::Matrix<double, 6, 1> predicted;
    Eigen::Matrix<double, 6, 1> sq = Eigen::Matrix<double, 6, 1>::Zero();
    int ok = 0;
  };
  Row rows[] = {{"plan", plan.poses, plan.predicted_std},
                {"paper's plan", paper, plan.paper_plan_std}};
  for (Row& row : rows) {
    for (int k = 0; k < seeds; ++k) {
      SimulatorOptions o;
      o.preset = "given";
      o.seed = first_seed + static_cast<unsigned>(k);
      for (const PlannedPose& p : row.poses) {
        o.given_poses.push_back(p.base_from_flange);
        o.given_ids.push_back(p.id);
        o.given_groups.push_back(p.group);
      }
      const SimulatedSession s = Simulate(o);
      CalibrationResult r;
      try {
        r = Calibrate(s.session, CalibrationOptions());
      } catch (const std::exception& e) {
        std::printf("%s seed %d: %s\n", row.name, k, e.what());
        continue;
      }
      const HandEyeMove e = MoveOf(s.truth.flange_from_sensor, r.solution.flange_from_sensor,
                                   Eigen::Matrix<double, 6, 1>::Ones());
      if (verbose) {
        std::printf("%s seed %u: %.3f mm %.4f deg, verdict %s\n", row.name, o.seed,
                    e.translation_mm.norm(), e.rotation_deg.norm(),
                    VerdictLevelName(r.verdict.level).c_str());
      }
      for (int a = 0; a < 3; ++a) {
        row.sq[a] += e.rotation_deg[a] * e.rotation_deg[a];
        row.sq[3 + a] += e.translation_mm[a] * e.translation_mm[a];
      }
      ++row.ok;
    }
  }
  std::printf("| plan (N = %d) | | tx | ty | tz | rx | ry | rz | |t| RMS | |r| RMS |\n", samples);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    Eigen::Matrix<double, 6, 1> rms = (row.sq / std::max(1, row.ok)).cwiseSqrt();
    std::printf(
        "| %s | RMS error | %.3f | %.3f | %.3f | %.4f | %.4f | %.4f | %.3f mm | %.4f deg |\n",
        row.name, rms[3], rms[4], rms[5], rms[0], rms[1], rms[2], rms.tail<3>().norm(),
        rms.head<3>().norm());
    std::printf(
        "| | predicted 1σ | %.3f | %.3f | %.3f | %.4f | %.4f | %.4f | %.3f mm | %.4f deg |\n",
        row.predicted[3], row.predicted[4], row.predicted[5], row.predicted[0], row.predicted[1],
        row.predicted[2], row.predicted.tail<3>().norm(), row.predicted.head<3>().norm());
  }
  return 0;
}
