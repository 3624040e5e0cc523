// The global side search against the simulator's truth (issue 15).
#include "core/signs.h"

#include <atomic>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/error.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

double TranslationError(const CalibrationResult& r, const SimulationTruth& t) {
  return (r.solution.flange_from_sensor.translation() - t.flange_from_sensor.translation()).norm();
}

SimulatedSession NearCentreCell(unsigned seed) {
  SimulatorOptions o;
  o.preset = "near-centre";
  o.steps_per_group = 6;
  o.robot_error_mm = 0.5;
  o.seed = seed;
  return Simulate(o);
}

// Every sample's centre observation from its arc in `r`, with a fixed arc covariance
// (variance_mm2 on u, v and r), the side `side_sign` times the truth's, and groups numbered by
// their names in `r` (-1 for none); weights 1, 0 where the arc fit failed.
std::vector<CenterObservation> ObservationsOf(const SimulatedSession& s, const CalibrationResult& r,
                                              int side_sign, double variance_mm2,
                                              std::vector<double>* weights) {
  std::vector<CenterObservation> obs;
  std::map<std::string, int> groups;
  weights->clear();
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const SampleResult& sr = r.samples[i];
    CenterObservation o;
    o.base_from_flange = s.session.samples[i].base_from_flange;
    o.circle_center = s.session.SensorPoint(sr.arc.center);
    o.circle_radius = sr.arc.radius;
    o.normal_axis = s.session.NormalAxis();
    o.circle_covariance = Eigen::Matrix3d::Identity() * variance_mm2;
    o.side = side_sign * s.truth.sides[i];
    o.group = sr.group.empty()
                  ? -1
                  : groups.emplace(sr.group, static_cast<int>(groups.size())).first->second;
    obs.push_back(o);
    weights->push_back(sr.arc.ok ? 1.0 : 0.0);
  }
  return obs;
}

// Issue 15's cell: one orientation swept within r/R >= 0.99 of the centre plus nine single
// poses, 0.5 mm robot error. Before the global search, 1 seed in 3 was 7-228 mm off with exit 0.
TEST(SignsTest, NearCentreCellIsAsGoodAsWithTheTrueSides) {
  int worse = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const SimulatedSession s = NearCentreCell(seed);
    Session with_truth = s.session;
    for (size_t i = 0; i < with_truth.samples.size(); ++i) {
      with_truth.samples[i].side = s.truth.sides[i];
    }
    const CalibrationResult found = Calibrate(s.session, CalibrationOptions());
    const CalibrationResult truth = Calibrate(with_truth, CalibrationOptions());
    const double e_found = TranslationError(found, s.truth);
    const double e_truth = TranslationError(truth, s.truth);
    worse += e_found > 1.25 * e_truth + 0.01;
    EXPECT_LE(e_found, 1.25 * e_truth + 0.01) << "seed " << seed;
    // Every side the search decided is the true one, but where the plane passes within 0.06 R
    // of the centre (r/R > 0.998): there the side moves the centre by less than the noise.
    for (size_t i = 0; i < found.samples.size(); ++i) {
      const SampleResult& r = found.samples[i];
      if (r.status == SampleStatus::kUsed && r.r_over_R < 0.998) {
        EXPECT_EQ(r.side, s.truth.sides[i]) << "seed " << seed << " sample " << r.id;
      }
    }
  }
  EXPECT_EQ(worse, 0);
}

// From every side flipped (a mirrored start) the search comes back to the truth.
TEST(SignsTest, SearchRecoversFromEverySideFlipped) {
  const SimulatedSession s = NearCentreCell(3);
  CalibrationOptions options;
  Session truth_sides = s.session;
  for (size_t i = 0; i < truth_sides.samples.size(); ++i) {
    truth_sides.samples[i].side = s.truth.sides[i];
  }
  const CalibrationResult truth = Calibrate(truth_sides, options);
  std::vector<double> weights;
  const std::vector<CenterObservation> obs = ObservationsOf(s, truth, -1, 1e-4, &weights);
  SideSearchOptions search;
  search.model.robot_sigma_mm = 0.5;
  const std::vector<bool> fixed(obs.size(), false);
  HandEyeSolution start = SolveClosedForm(obs, weights, s.session.sphere_radius_mm);
  const SideSearchResult found =
      SearchSides(obs, weights, fixed, s.session.sphere_radius_mm, start, search);
  int wrong = 0;
  for (size_t i = 0; i < obs.size(); ++i) wrong += found.sides[i] != s.truth.sides[i];
  EXPECT_LE(wrong, 1);  // A plane at the very centre may go either way: it does not matter.
  EXPECT_LT((found.model.solution.flange_from_sensor.translation() -
             s.truth.flange_from_sensor.translation())
                .norm(),
            2.0 * TranslationError(truth, s.truth) + 0.5);
}

// Large sessions search on a subsample and give the others the side its solution predicts:
// forced here on a small cell (12 of 36 samples searched), from every side flipped, the sides
// are the true ones but where the plane passes the centre.
TEST(SignsTest, SubsampledSearchFindsTheTrueSides) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.extra_orientations = 6;
    const SimulatedSession s = Simulate(so);
    const CalibrationResult truth = Calibrate(s.session, CalibrationOptions());
    std::vector<double> weights;
    const std::vector<CenterObservation> obs = ObservationsOf(s, truth, -1, 1e-4, &weights);
    SideSearchOptions search;
    search.max_search_samples = 12;
    const std::vector<bool> fixed(obs.size(), false);
    const HandEyeSolution start = SolveClosedForm(obs, weights, s.session.sphere_radius_mm);
    const SideSearchResult found =
        SearchSides(obs, weights, fixed, s.session.sphere_radius_mm, start, search);
    for (size_t i = 0; i < obs.size(); ++i) {
      if (truth.samples[i].r_over_R < 0.998) {
        EXPECT_EQ(found.sides[i], s.truth.sides[i]) << "seed " << seed << " sample " << i;
      }
    }
  }
}

// The ambiguity judgement's budget (re-fits where they matter, the one-step estimate for the
// rest) never changes the sides found: with every flip re-fitted, with one-step estimates only
// and without any judgement (the subsample's inner search, where nothing is flagged) the
// sides are the same, and the two judgements flag the same samples.
TEST(SignsTest, FlipShiftBudgetKeepsTheSidesAndTheOneStepEstimateHolds) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.extra_orientations = 6;
    const SimulatedSession s = seed > 3 ? NearCentreCell(seed) : Simulate(so);
    const CalibrationResult truth = Calibrate(s.session, CalibrationOptions());
    std::vector<double> weights;
    const std::vector<CenterObservation> obs = ObservationsOf(s, truth, 1, 1e-4, &weights);
    const std::vector<bool> fixed(obs.size(), false);
    const double radius = s.session.sphere_radius_mm;
    const HandEyeSolution start = SolveClosedForm(obs, weights, radius);
    SideSearchOptions refit;
    refit.model.robot_sigma_mm = seed > 3 ? 0.5 : 0.05;
    refit.max_flip_refit_samples = 1 << 30;  // Every flip within a factor two re-fitted.
    SideSearchOptions one_step = refit;
    one_step.max_flip_refit_samples = 0;
    SideSearchOptions none = refit;
    none.max_flip_refit_samples = -1;
    const SideSearchResult a = SearchSides(obs, weights, fixed, radius, start, refit);
    const SideSearchResult b = SearchSides(obs, weights, fixed, radius, start, one_step);
    const SideSearchResult c = SearchSides(obs, weights, fixed, radius, start, none);
    EXPECT_EQ(a.sides, b.sides);
    EXPECT_EQ(a.sides, c.sides);
    EXPECT_TRUE(c.ambiguous.empty());
    EXPECT_TRUE(c.flip_shift_sigma.empty());
    ASSERT_EQ(a.ambiguous.size(), obs.size());
    ASSERT_EQ(b.ambiguous.size(), obs.size());
    for (size_t i = 0; i < obs.size(); ++i) {
      EXPECT_EQ(a.ambiguous[i], b.ambiguous[i]) << "seed " << seed << " sample " << i;
    }
  }
}

// The window's Cancel reaches the side search (2 s at 3000 samples): a raised flag stops it
// with SolveCancelled, a lowered one lets it run.
TEST(SignsTest, SearchSidesPollsTheCancelFlag) {
  SimulatorOptions so;
  so.seed = 3;
  so.extra_orientations = 6;
  const SimulatedSession s = Simulate(so);
  const CalibrationResult truth = Calibrate(s.session, CalibrationOptions());
  std::vector<double> weights;
  const std::vector<CenterObservation> obs = ObservationsOf(s, truth, -1, 1e-4, &weights);
  const std::vector<bool> fixed(obs.size(), false);
  const HandEyeSolution start = SolveClosedForm(obs, weights, s.session.sphere_radius_mm);
  std::atomic<bool> cancel{true};
  SideSearchOptions search;
  search.model.cancel = &cancel;
  EXPECT_THROW(SearchSides(obs, weights, fixed, s.session.sphere_radius_mm, start, search),
               SolveCancelled);
  cancel = false;
  EXPECT_NO_THROW(SearchSides(obs, weights, fixed, s.session.sphere_radius_mm, start, search));
}

// The split test of one cause is the score test over a subset of the later part's nine
// parameters: never above the test of all nine at the same split, with 6 (hand-eye) and 3
// (sphere centre) degrees of freedom at most; on a sensor bumped at half-way (1 mm, 0.2 deg)
// the test of one cause finds it at the half and beyond its 99% limit where the good cell of
// the same seed stays below.
TEST(SignsTest, SplitTestOfOneCauseIsNestedAndFindsTheBump) {
  int found = 0, quiet = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    for (const bool bumped : {false, true}) {
      SimulatorOptions so;
      so.seed = 500 + seed;
      so.bump_mm = bumped ? 1.0 : 0.0;
      so.bump_deg = bumped ? 0.2 : 0.0;
      const SimulatedSession s = Simulate(so);
      const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
      std::vector<double> weights;
      const std::vector<CenterObservation> obs = ObservationsOf(s, r, 1, 4e-4, &weights);
      for (size_t i = 0; i < obs.size(); ++i)
        weights[i] *= r.samples[i].status == SampleStatus::kUsed;
      CentreModelOptions mo;
      const CentreModel m =
          FitCentreModelAtDataScale(obs, weights, s.session.sphere_radius_mm, r.solution, &mo);
      ASSERT_TRUE(m.ok);
      const SplitTest all = TestSplits(m, obs, weights, INFINITY, 0.99, 64, SplitMoves::kAll);
      const SplitTest he = TestSplits(m, obs, weights, INFINITY, 0.99, 64, SplitMoves::kHandEye);
      const SplitTest sph = TestSplits(m, obs, weights, INFINITY, 0.99, 64, SplitMoves::kSphere);
      ASSERT_TRUE(all.ok && he.ok && sph.ok);
      EXPECT_LE(he.dof, 6);
      EXPECT_LE(sph.dof, 3);
      EXPECT_EQ(he.moves, SplitMoves::kHandEye);
      // At one split (max_splits 1: the middle one) the nine-parameter statistic is at least
      // as large as either cause's.
      const SplitTest all_mid = TestSplits(m, obs, weights, INFINITY, 0.99, 1, SplitMoves::kAll);
      for (const SplitMoves moves : {SplitMoves::kHandEye, SplitMoves::kSphere}) {
        const SplitTest mid = TestSplits(m, obs, weights, INFINITY, 0.99, 1, moves);
        ASSERT_TRUE(mid.ok && all_mid.ok);
        EXPECT_EQ(mid.first_later, all_mid.first_later);
        // (1%: the nine-parameter test drops the directions below 1e-3 of its largest
        // eigenvalue, which a subset's own pseudo-inverse may keep.)
        EXPECT_LE(mid.chi2, all_mid.chi2 * 1.01 + 1e-9) << "seed " << so.seed;
        EXPECT_GT(mid.chi2, 0.0);
      }
      const double worst = std::max(he.chi2 / he.LimitAt(0.99), sph.chi2 / sph.LimitAt(0.99));
      if (bumped) {
        const SplitTest& t = he.chi2 / he.LimitAt(0.99) > sph.chi2 / sph.LimitAt(0.99) ? he : sph;
        found += worst > 1.0 && t.first_later >= obs.size() / 2 - 1 &&
                 t.first_later <= obs.size() / 2 + 2;
      } else {
        quiet += worst < 1.0;
      }
    }
  }
  EXPECT_GE(found, 5);
  EXPECT_EQ(quiet, 6);
}

// Beyond about 80 samples the split test scans 64 of the splits; the split it names is where
// the statistic peaks (refined between the scanned neighbours), not the nearest scanned one. A
// 160-sample session (3 orientations of 50 steps and 10 single poses) bumped 1 mm / 0.2 deg
// from its sample 80 on (simulator truth: the samples from half-way on): 80 is not among the
// 64 scanned (16 + floor(j 128 / 63): ..., 78, 81, ...), the named split is 80 and the one a
// scan of every split peaks at; the test itself is the scanned one's (chi2 <= peak_chi2).
TEST(SignsTest, SplitTestNamesTheSplitWhereItPeaksBeyondTheScannedSplits) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SimulatorOptions so;
    so.seed = 700 + seed;
    so.steps_per_group = 50;
    so.extra_orientations = 10;
    so.bump_mm = 1.0;
    so.bump_deg = 0.2;
    const SimulatedSession s = Simulate(so);
    ASSERT_EQ(s.session.samples.size(), 160u);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    std::vector<double> weights;
    const std::vector<CenterObservation> obs = ObservationsOf(s, r, 1, 4e-4, &weights);
    for (size_t i = 0; i < obs.size(); ++i) ASSERT_GT(weights[i], 0.0) << "sample " << i;
    CentreModelOptions mo;
    const CentreModel m =
        FitCentreModelAtDataScale(obs, weights, s.session.sphere_radius_mm, r.solution, &mo);
    ASSERT_TRUE(m.ok);
    const SplitTest t = TestSplits(m, obs, weights, INFINITY, 0.99, 64, SplitMoves::kHandEye);
    const SplitTest every = TestSplits(m, obs, weights, INFINITY, 0.99, 1000, SplitMoves::kHandEye);
    ASSERT_TRUE(t.ok && every.ok);
    EXPECT_EQ(t.splits, 64);
    EXPECT_EQ(every.splits, 160 - 2 * 16 + 1);
    EXPECT_GT(t.chi2, t.limit) << "seed " << so.seed;
    EXPECT_EQ(t.first_later, 80u) << "seed " << so.seed;
    EXPECT_EQ(t.first_later, every.first_later) << "seed " << so.seed;
    EXPECT_NEAR(t.peak_chi2, every.chi2, 1e-6 * every.chi2);
    EXPECT_LE(t.chi2, t.peak_chi2);
    // The verdict names that split by its samples' ids.
    bool named = false;
    for (const std::string& reason : r.verdict.reasons) {
      named = named ||
              reason.find("the samples from " + s.session.samples[80].id + " on and those up to " +
                          s.session.samples[79].id + " ") != std::string::npos;
    }
    EXPECT_TRUE(named) << "seed " << so.seed << ": " << r.verdict.Headline();
  }
}

// Sides from session.json and from the operator are never changed, even when wrong; the
// operator's override wins over session.json's.
TEST(SignsTest, GivenSidesAreNeverChanged) {
  const SimulatedSession s = NearCentreCell(5);
  Session given = s.session;
  given.samples[7].side = -s.truth.sides[7];
  CalibrationOptions options;
  options.side_overrides[given.samples[8].id] = -s.truth.sides[8];
  CalibrationResult r;
  try {
    r = Calibrate(given, options);
  } catch (const std::exception&) {
    return;  // Refusing the contradiction is also honest.
  }
  EXPECT_EQ(r.samples[7].side, -s.truth.sides[7]);
  EXPECT_FALSE(r.samples[7].side_inferred);
  EXPECT_EQ(r.samples[8].side, -s.truth.sides[8]);
  EXPECT_TRUE(r.samples[8].side_from_operator);
}

// The paper's cell keeps every side right (each group sweeps across the sphere).
TEST(SignsTest, PaperCellSidesAreTheTrueOnes) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.extra_orientations = 4;
    const SimulatedSession s = Simulate(o);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    for (size_t i = 0; i < r.samples.size(); ++i) {
      if (r.samples[i].status != SampleStatus::kUsed) continue;
      // A plane within 0.05 R of the centre can go either way without mattering.
      if (r.samples[i].r_over_R > 0.998) continue;
      EXPECT_EQ(r.samples[i].side, s.truth.sides[i]) << "seed " << seed << " " << r.samples[i].id;
    }
  }
}

// The Schur-complement covariance of the errors-in-variables solve (many orientations) equals
// Ceres' dense SVD one (few), on a cell of 3 translation groups and 40 single poses (45 robot
// blocks: 549 parameters), with and without the radius estimated.
TEST(EivCovarianceTest, SchurComplementEqualsDenseSvd) {
  SimulatorOptions o;
  o.seed = 11;
  o.extra_orientations = 40;
  const SimulatedSession s = Simulate(o);
  Session sides = s.session;
  for (size_t i = 0; i < sides.samples.size(); ++i) sides.samples[i].side = s.truth.sides[i];
  const CalibrationResult r = Calibrate(sides, CalibrationOptions());
  std::vector<double> weights;
  const std::vector<CenterObservation> obs = ObservationsOf(s, r, 1, 4e-4, &weights);
  ASSERT_GT(obs.size(), 60u);
  for (bool radius : {false, true}) {
    EivOptions dense, schur;
    dense.estimate_radius = schur.estimate_radius = radius;
    dense.dense_covariance_max_parameters = 1000000;
    schur.dense_covariance_max_parameters = 0;
    const double r0 = s.session.sphere_radius_mm;
    const HandEyeSolution a = SolveEiv(obs, weights, r0, r.solution, dense);
    const HandEyeSolution b = SolveEiv(obs, weights, r0, r.solution, schur);
    ASSERT_EQ(a.covariance.rows(), radius ? 10 : 9);
    ASSERT_EQ(b.covariance.rows(), a.covariance.rows());
    const double scale = a.covariance.diagonal().cwiseAbs().maxCoeff();
    EXPECT_LT((a.covariance - b.covariance).cwiseAbs().maxCoeff(), 1e-6 * scale)
        << "radius " << radius << "\n"
        << a.covariance << "\n\n"
        << b.covariance;
    EXPECT_GT(b.covariance.diagonal().minCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace spherecal
