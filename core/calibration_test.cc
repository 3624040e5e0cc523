// The calibration pipeline against the simulator's ground truth.
#include "core/calibration.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/result_io.h"
#include "core/result_read.h"
#include "core/signs.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct Errors {
  Eigen::Vector3d translation_mm;  // Estimated minus true translation.
  Eigen::Vector3d rotation_deg;    // Rotation vector of R_est R_true^T (flange axes).
  double center_mm;
};

Errors Compare(const CalibrationResult& r, const SimulationTruth& t) {
  Errors e;
  const Eigen::Isometry3d& est = r.solution.flange_from_sensor;
  e.translation_mm = est.translation() - t.flange_from_sensor.translation();
  const Eigen::AngleAxisd aa(est.linear() * t.flange_from_sensor.linear().transpose());
  e.rotation_deg = aa.axis() * aa.angle() * kRadToDeg;
  e.center_mm = (r.solution.sphere_center - t.sphere_center).norm();
  return e;
}

SimulatorOptions NoiseFree() {
  SimulatorOptions o;
  o.noise_free = true;
  return o;
}

CalibrationOptions Method(const std::string& m) {
  CalibrationOptions c;
  c.method = ParseMethod(m, "method");
  return c;
}

// Recursively: every number in the JSON is finite (nlohmann writes NaN as null, so check the
// values before they are written too).
void ExpectFinite(const nlohmann::json& j, const std::string& where = "") {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  }
  if (j.is_array() || j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      ExpectFinite(*it, where + "/" + (j.is_object() ? it.key() : ""));
  }
}

TEST(CalibrationTest, NoiseFreeExactRecoveryEveryMethodAndConvention) {
  for (const std::string method : {"eiv", "paper", "joint", "closed_form"}) {
    for (PoseConvention convention : AllPoseConventions()) {
      SimulatorOptions o = NoiseFree();
      o.convention = convention;
      const SimulatedSession s = Simulate(o);
      const CalibrationResult r = Calibrate(s.session, Method(method));
      const Errors e = Compare(r, s.truth);
      EXPECT_LT(e.translation_mm.norm(), 1e-6) << method << " " << PoseConventionName(convention);
      EXPECT_LT(e.rotation_deg.norm(), 1e-6) << method << " " << PoseConventionName(convention);
      EXPECT_LT(e.center_mm, 1e-6) << method;
      EXPECT_EQ(r.used, 30);
    }
  }
}

TEST(CalibrationTest, NoiseFreeExactRecoveryEveryUnitAndAxisChoice) {
  const std::vector<std::array<int, 2>> axes = {{1, 2}, {2, 1}, {0, 2}, {2, 0}, {0, 1}, {1, 0}};
  for (const std::string method : {"eiv", "paper", "joint", "closed_form"}) {
    for (const std::string units : {"mm", "m"}) {
      for (const auto& a : axes) {
        SimulatorOptions o = NoiseFree();
        o.units = units;
        o.profile_axes = a;
        o.convention = PoseConvention::kXyzRotvec;
        const SimulatedSession s = Simulate(o);
        const CalibrationResult r = Calibrate(s.session, Method(method));
        const Errors e = Compare(r, s.truth);
        EXPECT_LT(e.translation_mm.norm(), 1e-6) << method << " " << units << " " << a[0] << a[1];
        EXPECT_LT(e.rotation_deg.norm(), 1e-6) << method << " " << units << " " << a[0] << a[1];
      }
    }
  }
}

TEST(CalibrationTest, NoiseFreeArbitraryPosesOnly) {
  // Only single samples at random orientations: no translation groups, no recorded sides.
  SimulatorOptions o = NoiseFree();
  o.extra_orientations = 20;
  SimulatedSession s = Simulate(o);
  s.session.samples.erase(s.session.samples.begin(), s.session.samples.begin() + 30);
  for (const std::string method : {"eiv", "joint", "closed_form"}) {
    const CalibrationResult r = Calibrate(s.session, Method(method));
    const Errors e = Compare(r, s.truth);
    EXPECT_LT(e.translation_mm.norm(), 1e-6) << method;
    EXPECT_LT(e.rotation_deg.norm(), 1e-6) << method;
  }
  EXPECT_THROW(Calibrate(s.session, Method("paper")), CalibrationError);
}

TEST(CalibrationTest, InferredSidesMatchTheTruth) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SimulatorOptions o;
    o.seed = seed;
    o.extra_orientations = 4;
    const SimulatedSession s = Simulate(o);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    for (size_t i = 0; i < r.samples.size(); ++i) {
      const SampleResult& sr = r.samples[i];
      EXPECT_TRUE(sr.side_inferred);
      // Where the plane passes within 0.5 mm of the centre the side does not matter.
      if (std::abs(sr.center_sensor.x()) > 0.5) {
        EXPECT_EQ(sr.side, s.truth.sides[i]) << "seed " << seed << " sample " << sr.id;
      }
    }
  }
}

TEST(CalibrationTest, RecordedSidesAreUsedAndMirroredSidesAreCaught) {
  SimulatorOptions o;
  o.record_side = true;
  SimulatedSession s = Simulate(o);
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  for (const auto& sr : r.samples) EXPECT_FALSE(sr.side_inferred);
  EXPECT_LT(Compare(r, s.truth).translation_mm.norm(), 1.5);
  for (Sample& smp : s.session.samples) smp.side = -*smp.side;
  for (const std::string method : {"eiv", "paper"}) {
    try {
      Calibrate(s.session, Method(method));
      ADD_FAILURE() << method << ": mirrored sides not caught";
    } catch (const CalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find("mirrored"), std::string::npos) << e.what();
    }
  }
}

// Tolerances from the accuracy study (README): default noise, the eiv method's RMS errors are
// about 0.3 mm and 0.06 deg; 4x that bounds every seed here.
TEST(CalibrationTest, DefaultNoiseWithinTolerance) {
  for (unsigned seed : {11u, 12u, 13u, 14u, 15u}) {
    SimulatorOptions o;
    o.seed = seed;
    const SimulatedSession s = Simulate(o);
    for (const std::string method : {"eiv", "paper"}) {
      const CalibrationResult r = Calibrate(s.session, Method(method));
      const Errors e = Compare(r, s.truth);
      EXPECT_LT(e.translation_mm.norm(), 1.2) << method << " seed " << seed;
      EXPECT_LT(e.rotation_deg.norm(), 0.25) << method << " seed " << seed;
      EXPECT_LT(e.center_mm, 1.2) << method << " seed " << seed;
    }
  }
}

TEST(CalibrationTest, OutliersAndBackgroundAreAbsorbed) {
  SimulatorOptions o;
  o.seed = 21;
  o.outlier_fraction = 0.05;
  o.background = true;
  const SimulatedSession s = Simulate(o);
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  const Errors e = Compare(r, s.truth);
  EXPECT_LT(e.translation_mm.norm(), 1.2);
  EXPECT_LT(e.rotation_deg.norm(), 0.25);
  for (const auto& sr : r.samples) {
    if (sr.arc.ok) {
      EXPECT_LT(sr.arc.rms, 0.05) << sr.id;  // The table and spurious points are out.
    }
  }
}

TEST(CalibrationTest, EstimateRadiusRecoversTheRadius) {
  SimulatedSession s = Simulate(NoiseFree());
  s.session.sphere_radius_mm = 34.9;  // A wrong certificate.
  CalibrationOptions c;
  c.estimate_radius = true;
  const CalibrationResult r = Calibrate(s.session, c);
  EXPECT_NEAR(r.solution.sphere_radius, 34.75, 1e-6);
  EXPECT_LT(Compare(r, s.truth).translation_mm.norm(), 1e-5);
}

// An estimated radius is the R of every r/R, and the r/R window is applied at it: with the
// certificate 3% too large, samples the certified R puts inside the window's upper bound are
// outside at the true one; each sample's status follows the estimated R (checked against the
// simulator's true R), and the result says which radius r/R is taken against.
TEST(CalibrationTest, EstimatedRadiusIsTheROfRoverRAndOfTheWindow) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    SimulatedSession s = Simulate(so);
    const double true_radius = s.session.sphere_radius_mm;
    s.session.sphere_radius_mm = true_radius * 1.03;
    // The upper bound just below a sample's true r/R (within 3% of it: inside at the certified
    // R), the lower one well below every plane.
    double hi = 0.0;
    for (const ArcFit& a : FitArcs(s.session, ArcFitOptions())) {
      const double q = a.radius / true_radius;
      if (a.ok && q < 0.95 && q > hi) hi = q;
    }
    hi -= 0.01;
    const double lo = 0.3;
    CalibrationOptions c;
    c.estimate_radius = true;
    c.window = std::array<double, 2>{lo, hi};
    const CalibrationResult r = Calibrate(s.session, c);
    EXPECT_NEAR(r.solution.sphere_radius, true_radius, 0.05);
    // Applied again at the first estimate, the result re-estimates it within its noise.
    EXPECT_NEAR(r.ratio_radius_mm, r.solution.sphere_radius, 0.02);
    int crossed = 0;
    for (const SampleResult& sr : r.samples) {
      if (!sr.arc.ok) continue;
      const double q_true = sr.arc.radius / true_radius;
      const double q_certified = sr.arc.radius / s.session.sphere_radius_mm;
      EXPECT_NEAR(sr.r_over_R, q_true, 2e-3) << sr.id;
      const bool in_true = q_true >= lo && q_true <= hi;
      const bool in_certified = q_certified >= lo && q_certified <= hi;
      crossed += in_true != in_certified;
      if (std::abs(q_true - hi) < 2e-3 || std::abs(q_true - lo) < 2e-3) continue;
      EXPECT_EQ(sr.status == SampleStatus::kOutsideWindow, !in_true) << sr.id << " " << sr.reason;
    }
    EXPECT_GT(crossed, 0) << "seed " << seed;  // The test has samples the radius moves across.
    // result.json read back (the report's path) takes r/R against the estimated radius too.
    const CalibrationResult read = ResultFromJson(ResultToJson(s.session, r), s.session);
    ASSERT_EQ(read.samples.size(), r.samples.size());
    for (size_t i = 0; i < r.samples.size(); ++i) {
      if (r.samples[i].arc.ok) {
        EXPECT_NEAR(read.samples[i].r_over_R, r.samples[i].r_over_R, 1e-6) << r.samples[i].id;
      }
    }
  }
}

// The verdict lists the checks it made, so "passed" never claims one that could not run: all
// of them on the paper cell (and the window's with a window), through result.json; the split
// test needs at least 4 used samples on each side of a split, so 6 samples have none.
TEST(CalibrationTest, TheChecksThatRanAreListed) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  CalibrationOptions c;
  const CalibrationResult r = Calibrate(s.session, c);
  const std::vector<std::string> all = {"influence", "chi^2", "split", "radius", "1 sigma"};
  EXPECT_EQ(r.checks, all);
  c.window = std::array<double, 2>{0.3, 0.95};
  const CalibrationResult w = Calibrate(s.session, c);
  std::vector<std::string> with_window = all;
  with_window.push_back("r/R window");
  EXPECT_EQ(w.checks, with_window);
  EXPECT_EQ(ResultFromJson(ResultToJson(s.session, w), s.session).checks, with_window);

  SimulatorOptions few;
  few.steps_per_group = 2;  // 3 groups of 2: 6 samples.
  const SimulatedSession small = Simulate(few);
  const CalibrationResult r6 = Calibrate(small.session, CalibrationOptions());
  EXPECT_EQ(std::count(r6.checks.begin(), r6.checks.end(), "split"), 0);
  EXPECT_EQ(std::count(r6.checks.begin(), r6.checks.end(), "influence"), 1);
}

TEST(CalibrationTest, PaperWindowRejectsWithReasonAndStillEvaluates) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  CalibrationOptions c;
  c.window = ParseWindowSpec("paper");
  const CalibrationResult r = Calibrate(s.session, c);
  int rejected = 0;
  for (const auto& sr : r.samples) {
    const bool inside = sr.r_over_R >= 0.6 && sr.r_over_R <= 0.92;
    EXPECT_EQ(sr.status == SampleStatus::kUsed, inside) << sr.id;
    if (!inside) {
      ++rejected;
      EXPECT_EQ(sr.reason.find("r/R "), 0u) << sr.reason;
      EXPECT_NE(sr.reason.find("outside [0.60, 0.92]"), std::string::npos) << sr.reason;
      EXPECT_GT(sr.delta_d, 0.0);  // Still evaluated against the final solution.
      EXPECT_EQ(SampleStatusName(sr.status), "rejected");
    }
  }
  EXPECT_GT(rejected, 10);
  EXPECT_EQ(r.used, 30 - rejected);
}

TEST(CalibrationTest, WindowThatBreaksTheSolveSaysWhichWindowWouldWork) {
  SimulatorOptions o;
  o.steps_per_group = 9;  // One sample per group passes through the centre (r/R = 1).
  const SimulatedSession s = Simulate(o);
  CalibrationOptions c;
  c.window = std::array<double, 2>{0.99, 1.0};
  try {
    Calibrate(s.session, c);
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    const std::string m = e.what();
    // Samples through the centre have r/R = 1 +- noise: some fall just outside.
    EXPECT_NE(m.find("usable samples; at least 4 are needed"), std::string::npos) << m;
    EXPECT_NE(m.find("the r/R window [0.99, 1.00] leaves"), std::string::npos) << m;
    EXPECT_NE(m.find("would keep it solvable"), std::string::npos) << m;
  }
}

// The near-centre cell (issue 15) with the paper's window keeps one sample: the window advice
// re-solves wider windows, whose lone samples once left the side inference with no finite
// residual (a crash). It must be an error that says which window would do.
TEST(CalibrationTest, WindowLeavingOneSampleIsAnErrorNotACrash) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.preset = "near-centre";
    o.steps_per_group = 6;
    const SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.window = ParseWindowSpec("paper");
    try {
      Calibrate(s.session, c);
      FAIL() << "expected CalibrationError, seed " << seed;
    } catch (const CalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find("the r/R window [0.60, 0.92] leaves"), std::string::npos)
          << e.what();
    }
  }
}

// A window whose bound, moved by the probe, leaves nothing to solve: the stability is judged by
// the other bound, and the result says which probe could not be solved and warns.
TEST(CalibrationTest, WindowProbeThatCannotBeSolvedIsSaid) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  CalibrationOptions c;
  c.window = std::array<double, 2>{0.0, 0.35};  // Only the planes near the sphere's edge.
  const CalibrationResult r = Calibrate(s.session, c);
  EXPECT_NE(r.window_shift.find("not solvable with the upper bound 0.300"), std::string::npos)
      << r.window_shift;
  bool warned = false;
  for (const std::string& reason : r.verdict.reasons) {
    warned = warned || reason.find("with the r/R window's upper bound 0.300 no solve succeeds") !=
                           std::string::npos;
  }
  EXPECT_TRUE(warned);
  EXPECT_NE(r.verdict.level, VerdictLevel::kPass);
}

// The result's stability under the window (issue 15 #4): on the paper cell moving a bound by
// 0.05 moves the hand-eye by well under 2 sigma, and the result says by how much and which
// bound; without a window nothing is judged.
TEST(CalibrationTest, WindowStabilityIsMeasuredAndSmallOnAGoodCell) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    const SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.window = ParseWindowSpec("paper");
    const CalibrationResult r = Calibrate(s.session, c);
    EXPECT_GE(r.window_shift_sigma, 0.0);
    EXPECT_LT(r.window_shift_result_sigma, 2.0) << r.window_shift;
    EXPECT_LT(r.window_shift_sigma, WindowShiftLimitSigma(0.99, 4)) << r.window_shift;
    EXPECT_NE(r.window_shift.find(" bound 0."), std::string::npos) << r.window_shift;
    for (const std::string& reason : r.verdict.reasons) {
      EXPECT_EQ(reason.find("r/R window"), std::string::npos) << reason;
    }
    EXPECT_LT(Calibrate(s.session, CalibrationOptions()).window_shift_sigma, 0.0);
    // result.json carries it, for the report drawn from the file.
    const CalibrationResult read = ResultFromJson(ResultToJson(s.session, r), s.session);
    EXPECT_NEAR(read.window_shift_sigma, r.window_shift_sigma, 1e-9);
    EXPECT_EQ(read.window_shift, r.window_shift);
    // joint's sigma is the sensor noise only: its moves are judged in the centre model's.
    c.method = Method::kJoint;
    const CalibrationResult joint = Calibrate(s.session, c);
    EXPECT_GE(joint.window_shift_sigma, 0.0);
    EXPECT_LT(joint.window_shift_result_sigma, 2.0) << joint.window_shift;
    EXPECT_LT(joint.window_shift_sigma, WindowShiftLimitSigma(0.99, 4)) << joint.window_shift;
  }
}

// The window's probes share most samples with the result, so a move is judged in the 1 sigma
// of the difference of the two solves (for nested sets Cov_small - Cov_large), floored at one
// sample's; hand-computed values, and the limits the normal quantile gives.
TEST(CalibrationTest, WindowDifferenceSigmaIsThatOfTheSampleSets) {
  Eigen::Matrix<double, 6, 1> sigma;
  sigma << 0.02, 0.02, 0.02, 0.2, 0.2, 0.3;  // From 30 samples.
  // 20 of the 30: 30 (1/20 - 1/30) = 0.5.
  EXPECT_TRUE(WindowDifferenceSigma(sigma, 30, 20, 20).isApprox(sigma * std::sqrt(0.5), 1e-12));
  // The 30 and 6 more: 30 (1/30 + 1/36 - 2 * 30 / (30 * 36)) = 30 (1/30 - 1/36) = 1/6.
  EXPECT_TRUE(
      WindowDifferenceSigma(sigma, 30, 36, 30).isApprox(sigma * std::sqrt(1.0 / 6.0), 1e-12));
  // 2 out and 2 others in (28 shared): 30 (2/30 - 2 * 28 / 900) = 4/30.
  EXPECT_TRUE(
      WindowDifferenceSigma(sigma, 30, 30, 28).isApprox(sigma * std::sqrt(4.0 / 30.0), 1e-12));
  // The same set (only a side or the solver moved): the floor, one sample out of 30.
  EXPECT_TRUE(WindowDifferenceSigma(sigma, 30, 30, 30).isApprox(sigma / std::sqrt(29.0), 1e-12));
  EXPECT_TRUE(WindowDifferenceSigma(sigma, 30, 29, 29).isApprox(sigma / std::sqrt(29.0), 1e-12));
  // Two-sided normal quantiles at 0.01 and 0.001 over 24 parameter moves, 1 - 0.01 / 48 and
  // 1 - 0.001 / 48: 3.52930 and 4.09804 (Python's statistics.NormalDist().inv_cdf).
  EXPECT_NEAR(WindowShiftLimitSigma(0.99, 4), 3.52930, 1e-4);
  EXPECT_NEAR(WindowShiftLimitSigma(0.999, 4), 4.09804, 1e-4);
  EXPECT_NEAR(WindowShiftLimitSigma(0.99, 1), NormalQuantile(1.0 - 0.01 / 12), 1e-12);
}

// On good simulated cells (truth: nothing depends on the window) the move of the hand-eye when
// a bound moves by 0.05 scatters over the seeds within the 1 sigma of the difference (RMS of
// move / that sigma below 1.6 and above 0.25), where in the result's own 1 sigma it is well
// below that (the old yardstick made a dependence look smaller); the result reports the
// largest such move over its probes, in that sigma.
TEST(CalibrationTest, WindowMoveScattersAsTheSigmaOfTheDifference) {
  double sum_difference = 0.0, sum_result = 0.0;
  int count = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SimulatorOptions o;
    o.seed = 300 + seed;
    const SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.window = ParseWindowSpec("paper");
    const CalibrationResult r = Calibrate(s.session, c);
    c.window_probe = 0.0;
    for (const std::array<double, 2> w :
         {std::array<double, 2>{0.55, 0.92}, {0.65, 0.92}, {0.6, 0.87}, {0.6, 0.97}}) {
      c.window = w;
      const CalibrationResult probe = Calibrate(s.session, c);
      int common = 0;
      for (size_t i = 0; i < r.samples.size(); ++i) {
        common += r.samples[i].status == SampleStatus::kUsed &&
                  probe.samples[i].status == SampleStatus::kUsed;
      }
      if (common == r.used && common == probe.used) continue;  // No plane crossed.
      Eigen::Matrix<double, 6, 1> sr;
      sr << r.std_rotation_deg, r.std_translation_mm;
      const Eigen::Matrix<double, 6, 1> d = WindowDifferenceSigma(sr, r.used, probe.used, common);
      const HandEyeMove move =
          MoveOf(r.solution.flange_from_sensor, probe.solution.flange_from_sensor, sr);
      Eigen::Matrix<double, 6, 1> m;
      m << move.rotation_deg, move.translation_mm;
      for (int k = 0; k < 6; ++k) {
        sum_difference += (m[k] / d[k]) * (m[k] / d[k]);
        sum_result += (m[k] / sr[k]) * (m[k] / sr[k]);
        ++count;
      }
      EXPECT_GE(
          r.window_shift_sigma,
          MoveOf(r.solution.flange_from_sensor, probe.solution.flange_from_sensor, d).sigmas - 1e-9)
          << "seed " << o.seed << ": the largest probe's move";
    }
    EXPECT_GE(r.window_shift_sigma, r.window_shift_result_sigma);
  }
  ASSERT_GE(count, 6 * 6);
  const double rms_difference = std::sqrt(sum_difference / count);
  const double rms_result = std::sqrt(sum_result / count);
  std::printf("window moves: RMS %.2f sigma of the difference, %.2f of the result's (%d)\n",
              rms_difference, rms_result, count);
  // Measured: 0.38 and 0.22 (72 moves): eiv's sigma is conservative here, so is the yardstick.
  EXPECT_GT(rms_difference, 0.25);
  EXPECT_LT(rms_difference, 1.6);
  EXPECT_LT(rms_result, 0.7 * rms_difference);
}

// With --estimate-radius every r/R is taken against the estimated R, the reasons that explain
// the samples left out too: a radius written 1% too large (simulator: the true one is the
// written one / 1.01) puts the r/R of every sample 1% low at the certified R; the reasons of the
// samples outside the window quote the r/R at the true radius (within 0.002) and at the radius
// the result takes them against, not the certified one's.
TEST(CalibrationTest, ReasonsOfUnusedSamplesQuoteTheEstimatedRadius) {
  int checked = 0, distinct = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.radius_error = 0.01;
    const SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.window = ParseWindowSpec("paper");
    c.estimate_radius = true;
    const CalibrationResult r = Calibrate(s.session, c);
    ASSERT_NEAR(r.ratio_radius_mm, s.truth.sphere_radius_mm, 0.05) << "seed " << seed;
    for (const SampleResult& sr : r.samples) {
      if (sr.status != SampleStatus::kOutsideWindow) continue;
      const double at_truth = sr.arc.radius / s.truth.sphere_radius_mm;
      const double at_certified = sr.arc.radius / s.session.sphere_radius_mm;
      distinct += std::abs(at_truth - at_certified) > 0.005;  // The two are told apart.
      double quoted = 0.0;
      ASSERT_EQ(std::sscanf(sr.reason.c_str(), "r/R %lf outside", &quoted), 1) << sr.reason;
      EXPECT_NEAR(quoted, at_truth, 0.002) << sr.id << ": " << sr.reason;
      EXPECT_NEAR(quoted, sr.arc.radius / r.ratio_radius_mm, 0.0005) << sr.reason;
      EXPECT_NEAR(quoted, sr.r_over_R, 0.0005) << sr.reason;
      ++checked;
    }
    // The window's probes and the warnings quote no r/R at the certified radius either.
    for (const std::string& w : r.warnings) {
      for (const SampleResult& sr : r.samples) {
        if (!sr.arc.ok) continue;
        char certified[32];
        std::snprintf(certified, sizeof(certified), "r/R %.3f",
                      sr.arc.radius / s.session.sphere_radius_mm);
        if (std::abs(sr.arc.radius / s.session.sphere_radius_mm - sr.r_over_R) > 0.0006) {
          EXPECT_EQ(w.find(certified), std::string::npos) << w;
        }
      }
    }
  }
  EXPECT_GE(checked, 8);
  EXPECT_GE(distinct, 4);
}

// Samples just outside the window whose profiles are 1 mm off (a sensor's edge region, a
// different sphere): the result depends on where the bound sits. Moving the upper bound from
// 0.92 to 0.97 admits them; the verdict fails and names the bound.
TEST(CalibrationTest, WindowThatDecidesTheResultFailsTheVerdict) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    SimulatedSession s = Simulate(o);
    CalibrationOptions c;
    c.window = ParseWindowSpec("paper");
    const CalibrationResult clean = Calibrate(s.session, c);
    int moved = 0;
    for (size_t i = 0; i < s.session.samples.size(); ++i) {
      const double q = clean.samples[i].r_over_R;
      if (q <= 0.92 || q > 0.97) continue;
      ++moved;
      for (auto& p : s.session.samples[i].profile) p += Eigen::Vector2d(1.0, 1.0);
    }
    ASSERT_GE(moved, 3) << "seed " << seed;
    const CalibrationResult r = Calibrate(s.session, c);
    EXPECT_GT(r.window_shift_result_sigma, c.verdict.influence_fail_sigma) << r.window_shift;
    EXPECT_GT(r.window_shift_sigma, WindowShiftLimitSigma(c.verdict.chi2_level, 4))
        << r.window_shift;
    EXPECT_EQ(r.verdict.level, VerdictLevel::kFail);
    bool said = false;
    for (const std::string& reason : r.verdict.reasons) {
      said = said || (reason.rfind("fail: moving the r/R window's bound", 0) == 0 &&
                      reason.find("upper bound 0.920 -> 0.970") != std::string::npos);
    }
    EXPECT_TRUE(said) << "seed " << seed << ": " << r.verdict.Headline();
  }
}

TEST(CalibrationTest, OperatorRejectionAndFailedArcs) {
  SimulatedSession s = Simulate(SimulatorOptions());
  s.session.samples[4].profile.resize(5);
  CalibrationOptions c;
  c.operator_rejected = {"y03"};
  const CalibrationResult r = Calibrate(s.session, c);
  EXPECT_EQ(r.used, 28);
  EXPECT_EQ(r.samples[4].status, SampleStatus::kFitFailed);
  EXPECT_NE(r.samples[4].reason.find("arc fit failed"), std::string::npos) << r.samples[4].reason;
  EXPECT_EQ(r.samples[12].id, "y03");
  EXPECT_EQ(r.samples[12].status, SampleStatus::kOperator);
  EXPECT_EQ(r.samples[12].reason, "operator");
  const nlohmann::json j = ResultToJson(s.session, r);
  ExpectFinite(j);
  EXPECT_EQ(j["samples"][4]["status"], "rejected");
  EXPECT_TRUE(j["samples"][4]["r"].is_null());
  EXPECT_EQ(j["format"], "spherecal-result/1");
  EXPECT_EQ(j["hand_eye"]["conventions"].size(), 6u);
}

TEST(CalibrationTest, DegenerateMotionNamesTheMotionToAdd) {
  const SimulatedSession full = Simulate(SimulatorOptions());
  auto only = [&](const std::string& groups) {
    Session s = full.session;
    s.samples.clear();
    for (const Sample& x : full.session.samples) {
      if (groups.find(x.group) != std::string::npos) s.samples.push_back(x);
    }
    return s;
  };
  auto message = [](const Session& s, const std::string& method) {
    try {
      Calibrate(s, Method(method));
    } catch (const CalibrationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const std::string method : {"eiv", "paper", "joint"}) {
    EXPECT_NE(message(only("x"), method).find("share one flange orientation"), std::string::npos);
    const std::string one_axis = message(only("xy"), method);
    EXPECT_NE(one_axis.find("rotation about one axis"), std::string::npos) << one_axis;
    EXPECT_NE(one_axis.find("add a pose rotated about the flange's"), std::string::npos)
        << one_axis;
    Session three = full.session;
    three.samples = {full.session.samples[0], full.session.samples[10], full.session.samples[20]};
    EXPECT_NE(message(three, method).find("only 3 usable samples"), std::string::npos);
  }
}

TEST(CalibrationTest, ReportsUncertaintyAndConsistency) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  ASSERT_TRUE(r.has_std);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(r.std_translation_mm[k], 0.005);
    EXPECT_LT(r.std_translation_mm[k], 2.0);
    EXPECT_GT(r.std_rotation_deg[k], 0.001);
  }
  ASSERT_EQ(r.groups.size(), 3u);
  EXPECT_EQ(r.between_groups.size(), 3u);
  const std::string brief = r.BriefReport(s.session.convention, s.session.units);
  EXPECT_NE(brief.find("not accuracy"), std::string::npos);
  EXPECT_NE(brief.find("+- "), std::string::npos);
}

TEST(CalibrationTest, OpenCvYamlReadsBackWithFileStorage) {
  const SimulatedSession s = Simulate(SimulatorOptions());
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  const std::string yaml = ResultToOpenCvYaml(s.session, r);
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Mat rot, t;
  fs["R_cam2gripper"] >> rot;
  fs["t_cam2gripper"] >> t;
  ASSERT_EQ(rot.rows, 3);
  ASSERT_EQ(t.rows, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(t.at<double>(i), r.solution.flange_from_sensor.translation()[i], 1e-12);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(rot.at<double>(i, k), r.solution.flange_from_sensor(i, k), 1e-12);
  }
  EXPECT_EQ(static_cast<std::string>(fs["units"]), "mm");
}

TEST(CalibrationTest, InconsistentSampleIsFlaggedForReview) {
  SimulatedSession s = Simulate(SimulatorOptions());
  // A pose typed wrong by 3 mm.
  s.session.samples[5].base_from_flange.translation().x() += 3.0;
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  // Far outside the noise (0.05 mm): the robust solve sets it aside, and the verdict names it.
  EXPECT_EQ(r.samples[5].status, SampleStatus::kSolveRejected);
  EXPECT_EQ(r.samples[5].reason.rfind("outlier", 0), 0u) << r.samples[5].reason;
  bool named = false;
  for (const auto& w : r.verdict.reasons) named = named || w.find("x06") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_NE(r.verdict.level, VerdictLevel::kPass);
}

// A pose error of 0.6 mm is no outlier: it stays in and is flagged by its dD.
TEST(CalibrationTest, ModeratelyInconsistentSampleIsFlaggedForReview) {
  SimulatedSession s = Simulate(SimulatorOptions());
  s.session.samples[5].base_from_flange.translation().x() += 0.6;
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  EXPECT_EQ(r.samples[5].status, SampleStatus::kUsed);
  bool flagged = false;
  for (const auto& w : r.warnings) flagged = flagged || w.find("sample x06: dD") == 0;
  EXPECT_TRUE(flagged);
}

TEST(CalibrationTest, InvalidOptionsAreInputErrors) {
  const SimulatedSession s = Simulate(NoiseFree());
  EXPECT_THROW(Calibrate(s.session, Method("magic")), InputError);
  CalibrationOptions c;
  c.window = std::array<double, 2>{0.9, 0.5};
  EXPECT_THROW(Calibrate(s.session, c), InputError);
  EXPECT_THROW(ParseWindowSpec("0.5"), InputError);
  EXPECT_THROW(ParseWindowSpec("a,b"), InputError);
  EXPECT_EQ((*ParseWindowSpec("0.5,0.9"))[1], 0.9);
  EXPECT_FALSE(ParseWindowSpec("none").has_value());
}

// CalibrationOptions::cancel: a flag already set stops the solve before any work, and a flag
// set from another thread while a long point fit runs stops it within its next iteration.
TEST(CalibrationTest, CancelFlagStopsTheSolve) {
  SimulatorOptions sim;
  sim.seed = 21;
  sim.steps_per_group = 100;  // 300 samples: the joint point fit takes ~1 s.
  const SimulatedSession cell = Simulate(sim);
  const std::vector<ArcFit> arcs = FitArcs(cell.session, ArcFitOptions());
  CalibrationOptions o;
  o.method = Method::kJoint;
  std::atomic<bool> cancel{true};
  o.cancel = &cancel;
  EXPECT_THROW(CalibrateFromArcs(cell.session, arcs, o), SolveCancelled);

  cancel = false;
  std::atomic<bool> started{false};
  std::thread canceller([&] {
    while (!started) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    cancel = true;
  });
  started = true;
  EXPECT_THROW(CalibrateFromArcs(cell.session, arcs, o), SolveCancelled);
  canceller.join();

  // Unset, or never set: the same call solves, counting its solver iterations.
  cancel = false;
  o.method = Method::kEiv;
  std::atomic<int> iterations{0};
  o.iterations = &iterations;
  const CalibrationResult r = CalibrateFromArcs(cell.session, arcs, o);
  EXPECT_LE(iterations.load(), r.solution.iterations);  // Which also counts iteration 0.
  EXPECT_GT(iterations.load(), 0);
  EXPECT_LT(
      (r.solution.flange_from_sensor.translation() - cell.truth.flange_from_sensor.translation())
          .norm(),
      1.0);
}

// The robust loss is chosen per solve: the methods' own by default, named in the result, and
// it matters on data with spurious points.
TEST(CalibrationTest, RobustLossOptions) {
  SimulatorOptions sim;
  sim.seed = 33;
  sim.outlier_fraction = 0.02;
  sim.background = true;
  const SimulatedSession cell = Simulate(sim);
  const std::vector<ArcFit> arcs = FitArcs(cell.session, ArcFitOptions());
  CalibrationOptions o;
  EXPECT_EQ(CalibrateFromArcs(cell.session, arcs, o).robust_loss, "huber at 3 sigma");
  o.method = Method::kPaper;
  EXPECT_EQ(CalibrateFromArcs(cell.session, arcs, o).robust_loss, "");
  o.method = Method::kJoint;
  const CalibrationResult joint_default = CalibrateFromArcs(cell.session, arcs, o);
  EXPECT_EQ(joint_default.robust_loss, "cauchy at 5 sigma");
  o.robust_loss = RobustLoss::kNone;
  const CalibrationResult joint_ls = CalibrateFromArcs(cell.session, arcs, o);
  EXPECT_EQ(joint_ls.robust_loss, "none");
  const Eigen::Vector3d truth = cell.truth.flange_from_sensor.translation();
  const double err_robust =
      (joint_default.solution.flange_from_sensor.translation() - truth).norm();
  const double err_ls = (joint_ls.solution.flange_from_sensor.translation() - truth).norm();
  EXPECT_NE(err_robust, err_ls) << "the loss must reach the solver";
  EXPECT_LT(err_robust, 2.0);
  o.method = Method::kEiv;
  o.robust_loss = RobustLoss::kCauchy;
  o.robust_scale_sigma = 2.0;
  const CalibrationResult eiv_cauchy = CalibrateFromArcs(cell.session, arcs, o);
  EXPECT_EQ(eiv_cauchy.robust_loss, "cauchy at 2 sigma");
  EXPECT_LT((eiv_cauchy.solution.flange_from_sensor.translation() - truth).norm(), 2.0);
  EXPECT_FALSE(ParseRobustLoss("magic"));
  EXPECT_EQ(ParseRobustLoss("cauchy"), RobustLoss::kCauchy);
  o.robust_loss = RobustLoss::kHuber;
  o.robust_scale_sigma = -1;
  EXPECT_THROW(CalibrateFromArcs(cell.session, arcs, o), InputError);
}

// A refining solve stopped by its iteration cap is not a solution: CalibrationError naming the
// solver and the cap, for both refining methods; with the default cap the same cell converges.
TEST(CalibrationTest, SolveThatDoesNotConvergeIsAnError) {
  SimulatorOptions sim;
  sim.seed = 5;
  const SimulatedSession cell = Simulate(sim);
  const std::vector<ArcFit> arcs = FitArcs(cell.session, ArcFitOptions());
  for (const std::string method : {"eiv", "joint"}) {
    CalibrationOptions o = Method(method);
    const CalibrationResult converged = CalibrateFromArcs(cell.session, arcs, o);
    EXPECT_TRUE(converged.IsSolutionUsable()) << method;
    // Fewer iterations than the converged solve needed in its first pass must fail.
    o.max_iterations = 1;
    try {
      CalibrateFromArcs(cell.session, arcs, o);
      ADD_FAILURE() << method << ": a solve capped at 1 iteration was accepted";
    } catch (const CalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find("did not converge within 1 iteration"),
                std::string::npos)
          << e.what();
    }
  }
  CalibrationOptions o;
  o.max_iterations = -1;
  EXPECT_THROW(CalibrateFromArcs(cell.session, arcs, o), InputError);
}

// A NaN that appears mid-way (an arc fit that claims success but returns a NaN centre) must
// never reach the result: each method either sets the sample aside or refuses, and whatever it
// returns is finite.
TEST(CalibrationTest, NanMidWayNeverReachesTheResult) {
  SimulatorOptions sim;
  sim.seed = 8;
  const SimulatedSession cell = Simulate(sim);
  std::vector<ArcFit> arcs = FitArcs(cell.session, ArcFitOptions());
  ASSERT_TRUE(arcs[4].ok);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::vector<ArcFit> broken = arcs;
    broken[4].center.x() = bad;
    std::vector<ArcFit> bad_radius = arcs;
    bad_radius[7].radius = bad;
    for (const auto* input : {&broken, &bad_radius}) {
      for (const std::string method : {"eiv", "paper", "joint", "closed_form"}) {
        CalibrationResult r;
        try {
          r = CalibrateFromArcs(cell.session, *input, Method(method));
        } catch (const CalibrationError&) {
          continue;  // Refusing is allowed; a NaN result is not.
        }
        EXPECT_TRUE(r.IsSolutionUsable()) << method;
        EXPECT_TRUE(r.solution.flange_from_sensor.matrix().allFinite()) << method;
        const size_t index = input == &broken ? 4 : 7;
        EXPECT_NE(r.samples[index].status, SampleStatus::kUsed) << method;
        EXPECT_FALSE(r.samples[index].reason.empty()) << method;
        ExpectFinite(ResultToJson(cell.session, r), method);
        EXPECT_LT((r.solution.flange_from_sensor.translation() -
                   cell.truth.flange_from_sensor.translation())
                      .norm(),
                  2.0)
            << method;
      }
    }
  }
}

}  // namespace
}  // namespace spherecal

namespace spherecal {
namespace {

// Issue 20 #11: "only 0 usable samples" says why, with counts per reason and an example.
TEST(CalibrationMessagesTest, TooFewSamplesSaysWhy) {
  SimulatedSession s = Simulate(SimulatorOptions());
  for (size_t i = 0; i < s.session.samples.size(); ++i) {
    if (i % 10 != 0) s.session.samples[i].profile.resize(3);
  }
  CalibrationOptions options;
  options.operator_rejected = {"x01"};
  try {
    Calibrate(s.session, options);
    ADD_FAILURE() << "no error";
  } catch (const CalibrationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("only 2 usable samples"), std::string::npos) << m;
    EXPECT_NE(m.find("27 arc fits failed (x02: "), std::string::npos) << m;
    EXPECT_NE(m.find("1 rejected by the operator (x01: operator)"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace spherecal
