// The window's background solver thread (BackgroundSolver) under load: requests superseding
// each other faster than they finish, Poll with and without waiting, Cancel while busy, the
// solver destroyed with jobs running, several solvers at once. Every delivered result is
// checked against a synchronous CalibrateFromArcs of the same request (and the simulator's
// truth), and no superseded or cancelled request's result may ever be delivered.
// Built twice: in the normal build, and alone by the tsan preset (ThreadSanitizer), whose run
// (TSAN_OPTIONS=halt_on_error=1, scripts/run-tests.sh) fails on any data race.
#include "app/gui/solver.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/calibration.h"
#include "core/error.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

using Clock = std::chrono::steady_clock;

// Generous: TSan slows the solvers down 5-20x and the machine may be shared.
constexpr double kDeadlineSeconds = 120.0;

CalibrationOptions Options(const std::string& method,
                           std::optional<std::array<double, 2>> window = std::nullopt) {
  CalibrationOptions o;
  o.method = ParseMethod(method, "method");
  o.window = window;
  return o;
}

// The requests the tests cycle through: distinguishable by their result's method and window.
const std::vector<CalibrationOptions>& Requests() {
  static const std::vector<CalibrationOptions> requests = {
      Options("eiv"),
      Options("paper"),
      Options("closed_form"),
      Options("eiv", std::array<double, 2>{0.3, 0.95}),
      Options("paper", std::array<double, 2>{0.2, 0.9}),
      Options("closed_form", std::array<double, 2>{0.3, 0.95}),
  };
  return requests;
}

class BackgroundSolverTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimulatorOptions sim;
    sim.seed = 11;
    SimulatedSession s = Simulate(sim);
    truth_ = new SimulationTruth(s.truth);
    session_ = std::make_shared<const Session>(std::move(s.session));
    arcs_ = std::make_shared<const std::vector<ArcFit>>(FitArcs(*session_, ArcFitOptions()));
    references_ = new std::vector<CalibrationResult>();
    for (const CalibrationOptions& o : Requests()) {
      references_->push_back(CalibrateFromArcs(*session_, *arcs_, o));
    }
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete references_;
    session_.reset();
    arcs_.reset();
  }

  // Polls (waiting `wait_ms` per call; 0: spinning with a yield) until an outcome arrives.
  static SolveOutcome WaitFor(BackgroundSolver* solver, double wait_ms) {
    const auto start = Clock::now();
    for (;;) {
      std::optional<SolveOutcome> outcome = solver->Poll(wait_ms);
      if (outcome) return std::move(*outcome);
      EXPECT_TRUE(solver->busy()) << "no outcome, yet not busy: it would never arrive";
      if (!solver->busy()) return SolveOutcome();
      if (std::chrono::duration<double>(Clock::now() - start).count() > kDeadlineSeconds) {
        ADD_FAILURE() << "no outcome after " << kDeadlineSeconds << " s";
        return SolveOutcome();
      }
      if (wait_ms <= 0) std::this_thread::yield();
    }
  }

  // The outcome is request `index`'s result, equal to the synchronous one.
  static void ExpectResultOf(const SolveOutcome& outcome, size_t index) {
    ASSERT_NE(outcome.result, nullptr) << "error: " << outcome.error;
    EXPECT_TRUE(outcome.error.empty()) << outcome.error;
    EXPECT_GE(outcome.milliseconds, 0.0);
    const CalibrationResult& expected = (*references_)[index];
    const CalibrationResult& r = *outcome.result;
    EXPECT_EQ(r.method, expected.method);
    EXPECT_EQ(r.window, expected.window);
    EXPECT_EQ(r.used, expected.used);
    ASSERT_EQ(r.samples.size(), session_->samples.size());
    const Eigen::Matrix4d difference =
        r.solution.flange_from_sensor.matrix() - expected.solution.flange_from_sensor.matrix();
    EXPECT_LT(difference.cwiseAbs().maxCoeff(), 1e-9)
        << "the background result differs from the synchronous one for request " << index;
    EXPECT_LT(
        (r.solution.flange_from_sensor.translation() - truth_->flange_from_sensor.translation())
            .norm(),
        2.0)
        << "translation " << r.solution.flange_from_sensor.translation().transpose() << " vs truth "
        << truth_->flange_from_sensor.translation().transpose();
  }

  static void Start(BackgroundSolver* solver, const CalibrationOptions& options) {
    solver->Start(session_, arcs_, options);
  }

  static SimulationTruth* truth_;
  static std::shared_ptr<const Session> session_;
  static std::shared_ptr<const std::vector<ArcFit>> arcs_;
  static std::vector<CalibrationResult>* references_;
};

SimulationTruth* BackgroundSolverTest::truth_ = nullptr;
std::shared_ptr<const Session> BackgroundSolverTest::session_;
std::shared_ptr<const std::vector<ArcFit>> BackgroundSolverTest::arcs_;
std::vector<CalibrationResult>* BackgroundSolverTest::references_ = nullptr;

TEST_F(BackgroundSolverTest, SynchronousReferencesAreCloseToTheTruth) {
  for (size_t i = 0; i < references_->size(); ++i) {
    const Eigen::Vector3d error = (*references_)[i].solution.flange_from_sensor.translation() -
                                  truth_->flange_from_sensor.translation();
    EXPECT_LT(error.norm(), 2.0) << "request " << i << ": " << error.transpose();
    std::printf("request %zu (%s%s): translation error %.3f mm\n", i,
                MethodName(Requests()[i].method).c_str(), Requests()[i].window ? ", window" : "",
                error.norm());
  }
  // The default method, as the README's accuracy table: well below a millimetre.
  EXPECT_LT(((*references_)[0].solution.flange_from_sensor.translation() -
             truth_->flange_from_sensor.translation())
                .norm(),
            1.0);
}

TEST_F(BackgroundSolverTest, IdleSolverHasNothing) {
  BackgroundSolver solver;
  EXPECT_FALSE(solver.busy());
  EXPECT_EQ(solver.busy_seconds(), 0.0);
  EXPECT_FALSE(solver.Poll(0).has_value());
  EXPECT_FALSE(solver.Poll(5).has_value());
  solver.Cancel();
  EXPECT_FALSE(solver.busy());
}

TEST_F(BackgroundSolverTest, PollWithWaitDeliversEachRequestOnce) {
  BackgroundSolver solver;
  for (size_t i = 0; i < Requests().size(); ++i) {
    Start(&solver, Requests()[i]);
    EXPECT_TRUE(solver.busy());
    ExpectResultOf(WaitFor(&solver, 50.0), i);
    EXPECT_FALSE(solver.busy());
    EXPECT_FALSE(solver.Poll(0).has_value()) << "an outcome is delivered once";
    EXPECT_FALSE(solver.Poll(1).has_value());
  }
}

TEST_F(BackgroundSolverTest, PollWithoutWaitDeliversTheResult) {
  BackgroundSolver solver;
  for (int round = 0; round < 3; ++round) {
    for (size_t i = 0; i < Requests().size(); ++i) {
      Start(&solver, Requests()[i]);
      EXPECT_GE(solver.busy_seconds(), 0.0);
      ExpectResultOf(WaitFor(&solver, 0.0), i);
    }
  }
}

TEST_F(BackgroundSolverTest, RapidStartsDeliverOnlyTheLatestRequest) {
  BackgroundSolver solver;
  for (int burst = 0; burst < 10; ++burst) {
    size_t latest = 0;
    for (int k = 0; k < 12; ++k) {
      latest = static_cast<size_t>(burst + k) % Requests().size();
      Start(&solver, Requests()[latest]);
      // A poll between starts may only ever see the latest request's result.
      if (std::optional<SolveOutcome> outcome = solver.Poll(0)) {
        ExpectResultOf(*outcome, latest);
        EXPECT_FALSE(solver.busy());
      }
    }
    if (solver.busy()) ExpectResultOf(WaitFor(&solver, burst % 2 ? 20.0 : 0.0), latest);
    EXPECT_FALSE(solver.busy());
  }
}

TEST_F(BackgroundSolverTest, CancelWhileBusyDeliversNothing) {
  BackgroundSolver solver;
  // The point-level joint fit is the slowest method: still running when cancelled.
  Start(&solver, Options("joint"));
  EXPECT_TRUE(solver.busy());
  solver.Cancel();
  EXPECT_FALSE(solver.busy());
  EXPECT_EQ(solver.busy_seconds(), 0.0);
  EXPECT_FALSE(solver.Poll(0).has_value());
  EXPECT_FALSE(solver.Poll(50).has_value()) << "a cancelled request delivers nothing";
  solver.Cancel();  // Cancelling when idle is harmless.

  for (size_t i = 0; i < Requests().size(); ++i) {
    Start(&solver, Requests()[i]);
    solver.Cancel();
    EXPECT_FALSE(solver.Poll(1).has_value());
  }
  // The next request is delivered, never one of the cancelled ones.
  Start(&solver, Requests()[1]);
  ExpectResultOf(WaitFor(&solver, 20.0), 1);
}

TEST_F(BackgroundSolverTest, SupersedingASlowSolveDeliversTheNewOne) {
  BackgroundSolver solver;
  Start(&solver, Options("joint"));
  Start(&solver, Requests()[2]);
  ExpectResultOf(WaitFor(&solver, 20.0), 2);
}

TEST_F(BackgroundSolverTest, DestroyedWhileJobsRun) {
  for (int round = 0; round < 8; ++round) {
    BackgroundSolver solver;
    if (round % 4 == 0) Start(&solver, Options("joint"));
    for (size_t i = 0; i < Requests().size(); ++i) {
      Start(&solver, Requests()[(i + static_cast<size_t>(round)) % Requests().size()]);
    }
    if (round % 2) solver.Cancel();
    if (round % 3 == 0) solver.Poll(0);
    // Destroyed here with the latest job (and perhaps superseded ones) still running.
  }
  {
    BackgroundSolver solver;
    Start(&solver, Requests()[0]);
  }
}

TEST_F(BackgroundSolverTest, ErrorsAreDeliveredAsText) {
  BackgroundSolver solver;
  CalibrationOptions bad = Options("eiv");
  bad.robot_accuracy_mm = -1.0;  // Options the pipeline refuses.
  EXPECT_THROW(CalibrateFromArcs(*session_, *arcs_, bad), InputError);
  Start(&solver, bad);
  SolveOutcome outcome = WaitFor(&solver, 20.0);
  EXPECT_EQ(outcome.result, nullptr);
  EXPECT_NE(outcome.error.find("robot-accuracy"), std::string::npos) << outcome.error;

  // A window no sample fits: the data cannot be calibrated.
  const CalibrationOptions empty = Options("eiv", std::array<double, 2>{0.0, 0.01});
  EXPECT_THROW(CalibrateFromArcs(*session_, *arcs_, empty), CalibrationError);
  Start(&solver, empty);
  outcome = WaitFor(&solver, 0.0);
  EXPECT_EQ(outcome.result, nullptr);
  EXPECT_FALSE(outcome.error.empty());

  // And the solver still works afterwards.
  Start(&solver, Requests()[0]);
  ExpectResultOf(WaitFor(&solver, 20.0), 0);
}

TEST_F(BackgroundSolverTest, RandomMixOfStartPollCancel) {
  std::mt19937 rng(2026);
  BackgroundSolver solver;
  std::optional<size_t> latest;  // The request an outcome may belong to; none after Cancel.
  int delivered = 0;
  for (int step = 0; step < 300; ++step) {
    switch (rng() % 6) {
      case 0:
      case 1:
      case 2: {
        latest = rng() % Requests().size();
        Start(&solver, Requests()[*latest]);
        EXPECT_TRUE(solver.busy());
        break;
      }
      case 3:
        solver.Cancel();
        latest.reset();
        EXPECT_FALSE(solver.busy());
        break;
      default: {
        const bool was_busy = solver.busy();
        std::optional<SolveOutcome> outcome = solver.Poll(rng() % 2 ? 0.0 : 2.0);
        if (outcome) {
          EXPECT_TRUE(was_busy);
          ASSERT_TRUE(latest.has_value()) << "an outcome after Cancel";
          ExpectResultOf(*outcome, *latest);
          latest.reset();
          ++delivered;
        }
        break;
      }
    }
  }
  if (solver.busy()) {
    ASSERT_TRUE(latest.has_value());
    ExpectResultOf(WaitFor(&solver, 10.0), *latest);
    ++delivered;
  }
  EXPECT_GT(delivered, 0);
}

TEST_F(BackgroundSolverTest, SeveralSolversInParallelThreads) {
  // Each solver belongs to one thread (as the window's to the UI thread); all share the session
  // and arcs, so several solves read them at once.
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([t] {
      BackgroundSolver solver;
      for (int k = 0; k < 6; ++k) {
        const size_t index = static_cast<size_t>(t + k) % Requests().size();
        Start(&solver, Requests()[(index + 1) % Requests().size()]);
        Start(&solver, Requests()[index]);
        ExpectResultOf(WaitFor(&solver, k % 2 ? 5.0 : 0.0), index);
      }
      Start(&solver, Requests()[0]);  // Left running: joined by the destructor.
    });
  }
  for (std::thread& thread : threads) thread.join();
}

// Issue 15 leftover: the iterations the window shows are the solve's, not those of the r/R
// window's stability probes (four more solves): the same count as the solve without probes.
TEST_F(BackgroundSolverTest, IterationsCountTheSolveNotTheWindowProbes) {
  CalibrationOptions probed = Options("eiv", std::array<double, 2>{0.3, 0.95});
  ASSERT_GT(probed.window_probe, 0.0);
  CalibrationOptions bare = probed;
  bare.window_probe = 0.0;
  std::atomic<int> counted_bare{0};
  bare.iterations = &counted_bare;
  const CalibrationResult unprobed = CalibrateFromArcs(*session_, *arcs_, bare);
  ASSERT_GT(counted_bare.load(), 0);
  ASSERT_LT(unprobed.window_shift_sigma, 0.0) << "no probes without window_probe";
  BackgroundSolver solver;
  solver.Start(session_, arcs_, probed);
  const SolveOutcome outcome = WaitFor(&solver, 50.0);
  ASSERT_NE(outcome.result, nullptr) << outcome.error;
  EXPECT_GE(outcome.result->window_shift_sigma, 0.0) << "the probes ran";
  EXPECT_EQ(outcome.iterations, counted_bare.load());
}

}  // namespace
}  // namespace spherecal
