// Benchmarks of the calibration stages on simulated sessions (the README's speed table).
#include <benchmark/benchmark.h>

#include <map>

#include "core/calibration.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

struct Prepared {
  SimulatedSession sim;
  std::vector<ArcFit> arcs;
};

// A default-noise session of the paper's cell with `steps` translation steps per group
// (3 groups: 3 * steps samples), arcs fitted once.
const Prepared& Session(int steps) {
  static std::map<int, Prepared> cache;
  auto it = cache.find(steps);
  if (it == cache.end()) {
    SimulatorOptions o;
    o.steps_per_group = steps;
    Prepared p;
    p.sim = Simulate(o);
    p.arcs = FitArcs(p.sim.session, ArcFitOptions());
    it = cache.emplace(steps, std::move(p)).first;
  }
  return it->second;
}

void BM_FitArcs30Profiles(benchmark::State& state) {
  const Prepared& p = Session(10);
  for (auto _ : state) benchmark::DoNotOptimize(FitArcs(p.sim.session, ArcFitOptions()));
}
BENCHMARK(BM_FitArcs30Profiles)->Unit(benchmark::kMicrosecond);

// Stages 2-5 (centres, signs, solve, evaluation) from fitted arcs, per method; the argument is
// the number of translation steps per group (samples = 3 x argument).
void BM_CalibrateFromArcs(benchmark::State& state, const std::string& method) {
  const Prepared& p = Session(static_cast<int>(state.range(0)));
  CalibrationOptions options;
  options.method = ParseMethod(method, "method");
  for (auto _ : state) benchmark::DoNotOptimize(CalibrateFromArcs(p.sim.session, p.arcs, options));
  state.SetComplexityN(3 * state.range(0));
}
BENCHMARK_CAPTURE(BM_CalibrateFromArcs, paper, std::string("paper"))
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CalibrateFromArcs, eiv, std::string("eiv"))
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();
BENCHMARK_CAPTURE(BM_CalibrateFromArcs, joint, std::string("joint"))
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);

// The whole pipeline including the arc fits, 30 samples.
void BM_Calibrate30(benchmark::State& state) {
  const Prepared& p = Session(10);
  for (auto _ : state) benchmark::DoNotOptimize(Calibrate(p.sim.session, CalibrationOptions()));
}
BENCHMARK(BM_Calibrate30)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spherecal
