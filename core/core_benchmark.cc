// Google Benchmarks of the core. Build in Release; run build/<dir>/core/spherecal_core_benchmark.
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "core/arc_fit.h"
#include "core/base_cloud.h"
#include "core/calibration.h"
#include "core/plan.h"
#include "core/result_io.h"
#include "core/simulator.h"
#include "core/verify.h"

namespace spherecal {
namespace {

constexpr double kSphereRadius = 34.75;

// A realistic 752-point laser profile: the plane cuts the sphere in a circle of radius 28 mm,
// the sensor sees the near side over 130° (points equally spaced along the scan line, noise
// 0.02 mm in depth), `table_fraction` of the points lie on a table line 35 mm under the centre on
// both sides of the sphere, and `outlier_fraction` are spurious points spread over the field of
// view, in scan order.
std::vector<Eigen::Vector2d> MakeProfile(double table_fraction, double outlier_fraction) {
  constexpr int kPoints = 752;
  constexpr double kPi = 3.14159265358979323846;
  const double cy = 12.0, cz = 180.0, r = 28.0;
  const double half_width = r * std::sin(65.0 * kPi / 180.0);
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int table = static_cast<int>(std::lround(table_fraction * kPoints));
  const int outliers = static_cast<int>(std::lround(outlier_fraction * kPoints));
  const int arc = kPoints - table - outliers;
  std::vector<Eigen::Vector2d> p;
  p.reserve(kPoints);
  const int left = table / 2;
  for (int i = 0; i < left; ++i) {  // table, left of the sphere's shadow
    p.emplace_back(cy - 95.0 + 55.0 * i / left, cz - 35.0 + noise(rng));
  }
  int placed = 0;  // spurious returns (reflections, dust) interleaved with the arc
  for (int i = 0; i < arc; ++i) {
    const double y = cy - half_width + 2.0 * half_width * i / (arc - 1);
    p.emplace_back(y, cz + std::sqrt(r * r - (y - cy) * (y - cy)) + noise(rng));
    for (; placed < outliers && placed * arc <= i * outliers; ++placed) {
      p.emplace_back(cy + 40.0 * (u(rng) - 0.5), cz - 10.0 + 45.0 * u(rng));
    }
  }
  const int right = table - left;
  for (int i = 0; i < right; ++i) {  // table, right of the shadow
    p.emplace_back(cy + 40.0 + 55.0 * i / right, cz - 35.0 + noise(rng));
  }
  return p;
}

void BM_FitArc(benchmark::State& state) {
  const std::vector<Eigen::Vector2d> profile = MakeProfile(0.0, 0.05);
  for (auto _ : state) {
    ArcFit fit = FitArc(profile, kSphereRadius);
    benchmark::DoNotOptimize(fit);
    if (!fit.ok) {
      state.SkipWithError("fit failed");
    }
  }
  state.counters["points"] = static_cast<double>(profile.size());
}
BENCHMARK(BM_FitArc)->Unit(benchmark::kMicrosecond);

// 40% of the points on a table plane, plus 5% outliers.
void BM_FitArcTablePlane(benchmark::State& state) {
  const std::vector<Eigen::Vector2d> profile = MakeProfile(0.40, 0.05);
  for (auto _ : state) {
    ArcFit fit = FitArc(profile, kSphereRadius);
    benchmark::DoNotOptimize(fit);
    if (!fit.ok) {
      state.SkipWithError("fit failed");
    }
  }
  state.counters["points"] = static_cast<double>(profile.size());
}
BENCHMARK(BM_FitArcTablePlane)->Unit(benchmark::kMicrosecond);

// The failure path: a profile of the table alone (no sphere), every fallback attempt runs.
void BM_FitArcTableOnly(benchmark::State& state) {
  std::vector<Eigen::Vector2d> profile;
  profile.reserve(752);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int i = 0; i < 752; ++i) {
    profile.emplace_back(-60.0 + 0.16 * i, 145.0 + noise(rng));
  }
  for (auto _ : state) {
    ArcFit fit = FitArc(profile, kSphereRadius);
    benchmark::DoNotOptimize(fit);
    if (fit.ok) {
      state.SkipWithError("a line taken for an arc");
    }
  }
}
BENCHMARK(BM_FitArcTableOnly)->Unit(benchmark::kMicrosecond);

// spherecal verify in-process (issue 18: <= 0.1 s): N check poses against the reference of a
// calibrated paper cell (arc fits, side search, test, change estimate).
void BM_Verify(benchmark::State& state) {
  const SimulatedSession cal = Simulate(SimulatorOptions());
  const ReferenceHandEye reference = ReferenceFromJson(
      ResultToJson(cal.session, Calibrate(cal.session, CalibrationOptions())), cal.session, "r");
  SimulatorOptions o;
  o.preset = "verify";
  o.extra_orientations = static_cast<int>(state.range(0));
  const SimulatedSession check = Simulate(o);
  for (auto _ : state) benchmark::DoNotOptimize(Verify(check.session, reference));
}
BENCHMARK(BM_Verify)->Arg(5)->Arg(12)->Arg(30)->Unit(benchmark::kMillisecond);

// spherecal plan in-process (issue 18: N = 30 from 10^4 candidates <= 2 s): the simulated paper
// cell, N poses (casting every candidate through the sensor model, the greedy design and the
// predicted 1 sigma).
void BM_Plan(benchmark::State& state) {
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions o;
  o.samples = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(MakePlan(cell, o));
}
BENCHMARK(BM_Plan)->Arg(12)->Arg(30)->Unit(benchmark::kMillisecond);

// The base-frame cloud of a calibrated paper cell (30 profiles, ~9300 arc points mapped and a
// sphere fitted to them), as the window computes it after every solve.
void BM_BaseCloud(benchmark::State& state) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  for (auto _ : state) benchmark::DoNotOptimize(ComputeBaseCloud(s.session, r));
}
BENCHMARK(BM_BaseCloud)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spherecal

BENCHMARK_MAIN();
