// The per-sample diagnosis against the simulator's truth (issue 19): good cells get (almost) no
// line, each injected fault names its samples with the right cause and leaves the others alone.
// The rates printed here are README's.
#include "core/diagnosis.h"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/hand_eye.h"
#include "core/result_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

// Seeds per measurement: 20, or SPHERECAL_DIAGNOSIS_SEEDS (README's rates: 200).
int Seeds() {
  const char* env = std::getenv("SPHERECAL_DIAGNOSIS_SEEDS");
  return env != nullptr && std::atoi(env) > 0 ? std::atoi(env) : 20;
}

// Counts over seeds: the faulty samples diagnosed with the expected kind, and the good samples
// diagnosed with any problem.
struct Rates {
  int faulty = 0, detected = 0, good = 0, false_alarms = 0;
  std::string examples;  // A few faulty samples' lines, and every false alarm.
  double detection() const { return faulty > 0 ? static_cast<double>(detected) / faulty : 0.0; }
  double false_alarm() const { return good > 0 ? static_cast<double>(false_alarms) / good : 0.0; }
};

std::string Stats(const SampleDiagnosis& d) {
  char b[160];
  std::snprintf(b, sizeof(b), " {noise %.2f, S %.0f%% F %.0f, W %.0f%% F %.0f, q %.1f}",
                d.noise_ratio, 100 * d.s_share, d.s_f, 100 * d.w_share, d.w_f, d.centre_q);
  return b;
}

// What a fault did: the faulty samples (indices), and those it touched too little to count
// either way.
struct Injected {
  Injected(std::set<size_t> f = {}, std::set<size_t> i = {})  // NOLINT: from a set of faulty.
      : faulty(std::move(f)), ignored(std::move(i)) {}
  std::set<size_t> faulty, ignored;
};

// One simulated cell per seed: `inject` changes the session and says which samples are faulty,
// whose diagnosis must be one of `expected`; every other sample (but those ignored) is good,
// and a good sample diagnosed with a problem is a false alarm.
Rates Measure(const std::string& name, const std::function<SimulatorOptions(unsigned)>& options,
              const std::function<Injected(SimulatedSession*, unsigned)>& inject,
              const std::set<DiagnosisKind>& expected, bool cell_wide = false) {
  Rates rates;
  const int seeds = Seeds();
  for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
    SimulatedSession sim = Simulate(options(seed));
    const Injected injected = inject(&sim, seed);
    const std::set<size_t>& faulty = injected.faulty;
    const CalibrationResult result = Calibrate(sim.session, CalibrationOptions());
    const std::vector<SampleDiagnosis> d = DiagnoseSamples(sim.session, result);
    for (size_t i = 0; i < d.size(); ++i) {
      const std::string line = "seed " + std::to_string(seed) + " " + result.samples[i].id + " [" +
                               DiagnosisKindName(d[i].kind) + "] " + d[i].text + Stats(d[i]) + "\n";
      if (injected.ignored.count(i)) continue;
      if (faulty.count(i)) {
        ++rates.faulty;
        const bool ok = expected.count(d[i].kind) > 0;
        rates.detected += ok;
        if (!ok || rates.faulty <= 2) rates.examples += (ok ? "  " : "  MISSED ") + line;
      } else {
        ++rates.good;
        // A fault of the whole cell (a radius) moves every sample: there, only another cause
        // named is a false alarm.
        const bool alarm = d[i].problem && !(cell_wide && expected.count(d[i].kind));
        rates.false_alarms += alarm;
        if (alarm) rates.examples += "  FALSE ALARM " + line;
      }
    }
  }
  std::printf(
      "%s: detected %d of %d faulty samples (%.1f%%), false alarms %d of %d good (%.2f%%)\n%s",
      name.c_str(), rates.detected, rates.faulty, 100.0 * rates.detection(), rates.false_alarms,
      rates.good, 100.0 * rates.false_alarm(), rates.examples.c_str());
  return rates;
}

SimulatorOptions Paper(unsigned seed) {
  SimulatorOptions o;
  o.seed = 7000 + seed;
  return o;
}

Injected Nothing(SimulatedSession*, unsigned) { return {}; }

TEST(DiagnosisTest, StudentTQuantileMatchesTables) {
  EXPECT_NEAR(StudentTQuantile(10, 0.975), 2.228, 0.01);
  EXPECT_NEAR(StudentTQuantile(30, 0.9995), 3.646, 0.02);
  EXPECT_NEAR(StudentTQuantile(8, 0.9995), 5.041, 0.06);
  EXPECT_NEAR(StudentTQuantile(1e6, 0.9995), 3.291, 0.001);
}

// Good cells: the paper's, and with six single poses at other orientations. Each of the six
// tests has a false-alarm rate of 10⁻³ by construction (less with the floors).
TEST(DiagnosisTest, GoodCellsAreAlmostNeverDiagnosed) {
  const Rates paper = Measure("good paper cell", Paper, Nothing, {});
  EXPECT_LE(paper.false_alarm(), 0.01);
  const Rates extra = Measure("good paper cell + 6 single poses",
                              [](unsigned seed) {
                                SimulatorOptions o = Paper(seed);
                                o.extra_orientations = 6;
                                return o;
                              },
                              Nothing, {});
  EXPECT_LE(extra.false_alarm(), 0.01);
  const Rates near = Measure("good near-centre cell",
                             [](unsigned seed) {
                               SimulatorOptions o = Paper(seed);
                               o.preset = "near-centre";
                               return o;
                             },
                             Nothing, {});
  EXPECT_LE(near.false_alarm(), 0.02);
}

// A side recorded wrong in session.json (the plane at least 0.4 R from the centre, so that the
// two sides are 28 mm apart): "side problem".
TEST(DiagnosisTest, AWrongRecordedSideIsASideProblem) {
  const Rates r = Measure(
      "wrong recorded side",
      [](unsigned seed) {
        SimulatorOptions o = Paper(seed);
        o.record_side = true;
        return o;
      },
      [](SimulatedSession* sim, unsigned seed) {
        std::mt19937 rng(seed);
        std::set<size_t> faulty;
        const double radius = sim->truth.sphere_radius_mm;
        while (faulty.size() < 2) {
          const size_t i = rng() % sim->session.samples.size();
          Sample& s = sim->session.samples[i];
          const Eigen::Isometry3d base_from_sensor =
              sim->truth.actual_base_from_flange[i] * sim->truth.flange_from_sensor;
          const double h = std::abs(
              (base_from_sensor.inverse() * sim->truth.sphere_center)[sim->session.NormalAxis()]);
          if (h < 0.4 * radius || faulty.count(i)) continue;
          s.side = -*s.side;
          faulty.insert(i);
        }
        return faulty;
      },
      {DiagnosisKind::kSide});
  EXPECT_GE(r.detection(), 0.9);
  EXPECT_LE(r.false_alarm(), 0.01);
}

// Two poses off by 0.5, 1 or 3 mm in a random direction (a mistyped or unreached pose).
TEST(DiagnosisTest, APoseOffByHalfAMillimetreOrMoreIsAPoseProblem) {
  for (const double mm : {0.5, 1.0, 3.0}) {
    const Rates r = Measure("pose off by " + std::to_string(mm).substr(0, 3) + " mm", Paper,
                            [mm](SimulatedSession* sim, unsigned seed) {
                              std::mt19937 rng(100 + seed);
                              std::normal_distribution<double> gauss;
                              std::set<size_t> faulty;
                              while (faulty.size() < 2)
                                faulty.insert(rng() % sim->session.samples.size());
                              for (size_t i : faulty) {
                                const Eigen::Vector3d dir(gauss(rng), gauss(rng), gauss(rng));
                                sim->session.samples[i].base_from_flange.translation() +=
                                    mm * dir.normalized();
                              }
                              return faulty;
                            },
                            {DiagnosisKind::kPose});
    EXPECT_GE(r.detection(), 0.9);
    EXPECT_LE(r.false_alarm(), 0.01);
  }
}

// The samples a wrong radius (or sensor scale) moves by more than 0.5 mm (faulty), by
// 0.2-0.5 mm (ignored): the depth of their centre at the radius used (from their arc) against
// the true depth of their plane. (Every sample moves by at least the radius error, 0.17 mm.)
Injected MovedByTheRadius(const SimulatedSession& sim) {
  Injected moved;
  const Session& s = sim.session;
  for (size_t i = 0; i < s.samples.size(); ++i) {
    const ArcFit fit = FitArc(s.samples[i].profile, s.sphere_radius_mm);
    if (!fit.ok) continue;
    const Eigen::Isometry3d base_from_sensor =
        sim.truth.actual_base_from_flange[i] * sim.truth.flange_from_sensor;
    const double h =
        std::abs((base_from_sensor.inverse() * sim.truth.sphere_center)[s.NormalAxis()]);
    const double by = std::abs(PlaneDepth(s.sphere_radius_mm, fit.radius) - h);
    if (by > 0.5) {
      moved.faulty.insert(i);
    } else if (by > 0.2) {
      moved.ignored.insert(i);
    }
  }
  return moved;
}

TEST(DiagnosisTest, AWrongRadiusOrSensorScaleIsNamedWhereItMovesTheCentre) {
  for (const bool scale : {false, true}) {
    const Rates r = Measure(
        scale ? "sensor scale +0.5%" : "radius +0.5%",
        [scale](unsigned seed) {
          SimulatorOptions o = Paper(seed);
          (scale ? o.profile_scale_error : o.radius_error) = 0.005;
          return o;
        },
        [](SimulatedSession* sim, unsigned) { return MovedByTheRadius(*sim); },
        {DiagnosisKind::kRadius}, true);
    EXPECT_GE(r.detection(), 0.9);
    EXPECT_LE(r.false_alarm(), 0.02);
  }
}

// A sensor whose profile axes are skewed or scaled differently (1%), on every fifth sample.
// Truth: what the distortion leaves of the profile after a circle fit, seen in the noise-free
// twin of the cell (same seed): a sample is faulty where that RMS a gives the F-test a signal
// m a² / σ² of 30 or more (m points, σ the 0.02 mm noise); the others are distorted below what
// their own noise can show (the small arcs at the sweeps' ends: a 1% scale leaves 0.002 mm on
// an 11 mm circle) and are ignored.
TEST(DiagnosisTest, SkewOrScaleBetweenTheSensorAxesIsAResidualShape) {
  for (const bool skew : {true, false}) {
    int hidden = 0;
    const auto distort = [skew](std::vector<Eigen::Vector2d>* profile) {
      for (Eigen::Vector2d& p : *profile) {
        if (skew) {
          p.x() += 0.01 * p.y();
        } else {
          p.x() *= 1.01;
        }
      }
    };
    const Rates r = Measure(
        skew ? "skew 1% between the profile axes" : "scale 1% between the profile axes", Paper,
        [&](SimulatedSession* sim, unsigned seed) {
          SimulatorOptions o = Paper(seed);
          o.noise_free = true;
          SimulatedSession twin = Simulate(o);
          Injected injected;
          for (size_t i = 0; i < sim->session.samples.size(); i += 5) {
            distort(&sim->session.samples[i].profile);
            distort(&twin.session.samples[i].profile);
            const ArcFit clean = FitArc(twin.session.samples[i].profile, 34.75);
            const double signal = clean.arc_points * clean.rms * clean.rms / (0.02 * 0.02);
            if (clean.ok && signal >= 30) {
              injected.faulty.insert(i);
            } else {
              injected.ignored.insert(i);
              ++hidden;
            }
          }
          return injected;
        },
        {DiagnosisKind::kSShape, DiagnosisKind::kWShape});
    std::printf("  (%d distorted samples below their noise, ignored)\n", hidden);
    EXPECT_GE(r.faulty, 40);
    EXPECT_GE(r.detection(), 0.9);
    EXPECT_LE(r.false_alarm(), 0.01);
  }
}

// A reflective or dirty patch: two samples' points with 0.06 mm more noise.
TEST(DiagnosisTest, ANoisyArcIsNotOnTheSphere) {
  const Rates r = Measure("arc 3x noisier", Paper,
                          [](SimulatedSession* sim, unsigned seed) {
                            std::mt19937 rng(200 + seed);
                            std::normal_distribution<double> gauss;
                            std::set<size_t> faulty;
                            while (faulty.size() < 2)
                              faulty.insert(rng() % sim->session.samples.size());
                            for (size_t i : faulty) {
                              for (Eigen::Vector2d& p : sim->session.samples[i].profile) {
                                p += 0.06 * Eigen::Vector2d(gauss(rng), gauss(rng));
                              }
                            }
                            return faulty;
                          },
                          {DiagnosisKind::kNotOnSphere});
  EXPECT_GE(r.detection(), 0.9);
  EXPECT_LE(r.false_alarm(), 0.01);
}

TEST(DiagnosisTest, DecisionsAndFailedFitsAreSaid) {
  SimulatedSession sim = Simulate(Paper(1));
  sim.session.samples[3].profile.resize(5);
  CalibrationOptions o;
  o.operator_rejected = {sim.session.samples[0].id};
  o.window = std::array<double, 2>{0.6, 0.92};
  const CalibrationResult r = Calibrate(sim.session, o);
  const std::vector<SampleDiagnosis> d = DiagnoseSamples(sim.session, r);
  EXPECT_EQ(d[0].text, "operator-rejected");
  EXPECT_EQ(d[0].kind, DiagnosisKind::kOperator);
  EXPECT_EQ(d[3].text, "no arc: 5 points (< 12)");
  int window = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (r.samples[i].status != SampleStatus::kOutsideWindow) continue;
    ++window;
    EXPECT_EQ(d[i].kind, DiagnosisKind::kOutsideWindow);
    EXPECT_EQ(d[i].text, "outside the r/R window (" + r.samples[i].reason + ")");
    EXPECT_FALSE(d[i].problem);
  }
  EXPECT_GT(window, 0);
}

// samples.csv's last column is the diagnosis, quoted (its commas and quotes kept), on every
// row, also where the arc fit failed.
TEST(DiagnosisTest, SamplesCsvEndsWithTheDiagnosis) {
  SimulatedSession sim = Simulate(Paper(2));
  sim.session.samples[4].base_from_flange.translation() += Eigen::Vector3d(0, 0, 4.0);
  sim.session.samples[7].profile.resize(5);
  const CalibrationResult r = Calibrate(sim.session, CalibrationOptions());
  const std::vector<SampleDiagnosis> d = DiagnoseSamples(sim.session, r);
  ASSERT_EQ(d[4].kind, DiagnosisKind::kPose) << d[4].text;
  const std::string csv = ResultToSamplesCsv(sim.session, r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(line.size() - 26), ",influence_sigma,diagnosis");
  for (size_t i = 0; std::getline(in, line); ++i) {
    ASSERT_LT(i, d.size());
    std::string quoted = "\"";
    for (char c : d[i].text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    quoted += "\"";
    EXPECT_EQ(line.substr(line.size() - quoted.size()), quoted) << line;
    EXPECT_EQ(line[line.size() - quoted.size() - 1], ',') << line;
    // The columns before it, as many as the header's (commas outside quotes).
    int commas = 0;
    bool inside = false;
    for (char c : line) {
      if (c == '"') inside = !inside;
      commas += c == ',' && !inside;
    }
    EXPECT_EQ(commas, 20) << line;
  }
  EXPECT_NE(csv.find(",\"no arc: 5 points (< 12)\"\n"), std::string::npos);
}

}  // namespace
}  // namespace spherecal
