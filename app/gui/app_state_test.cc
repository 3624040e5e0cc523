// The window's state without a window: undo/redo of decisions, review.json written at every
// decision and restored on reopening, a corrupt review.json kept aside, a window change
// recomputing the result (and prints how fast; the target is <= 16 ms for 30 samples), the
// A/B comparison of a pinned result with the current one.
#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "app/gui/recent.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/session_io.h"
#include "core/simulator.h"
#include "views/style.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

class AppStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spherecal_gui_state_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    SimulatorOptions sim;
    sim.seed = 7;
    const SimulatedSession s = Simulate(sim);
    session_ = dir_ / "session";
    WriteSession(s.session, session_, false);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string ReadText(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  fs::path dir_, session_;
};

TEST_F(AppStateTest, OpensWithDefaultsAndSolves) {
  auto state = AppState::Open(session_, true);
  EXPECT_FALSE(state->review().found);
  EXPECT_EQ(state->decisions(), Decisions());
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  EXPECT_EQ(state->result()->samples.size(), state->session().samples.size());
  EXPECT_FALSE(fs::exists(ReviewPath(session_))) << "nothing decided, nothing written";
}

TEST_F(AppStateTest, UndoRedoEveryDecision) {
  auto state = AppState::Open(session_, true);
  const std::string id = state->session().samples[2].id;
  Decisions d = state->decisions();
  d.operator_rejected.insert(id);
  state->Commit(d);
  d.window = std::array<double, 2>{0.6, 0.92};
  state->Commit(d);
  d.method = Method::kPaper;
  state->Commit(d);
  EXPECT_EQ(state->undo_depth(), 3u);
  ASSERT_TRUE(state->Undo());
  EXPECT_EQ(state->decisions().method, Method::kEiv);
  EXPECT_TRUE(state->decisions().window.has_value());
  ASSERT_TRUE(state->Undo());
  EXPECT_FALSE(state->decisions().window.has_value());
  EXPECT_EQ(state->decisions().operator_rejected.count(id), 1u);
  ASSERT_TRUE(state->Redo());
  EXPECT_TRUE(state->decisions().window.has_value());
  // A new decision after an undo drops the redo branch.
  d = state->decisions();
  d.estimate_radius = true;
  state->Commit(d);
  EXPECT_FALSE(state->CanRedo());
  // review.json always holds the committed decisions.
  std::vector<std::string> dropped;
  const Decisions saved = DecisionsFromJson(nlohmann::json::parse(ReadText(ReviewPath(session_))),
                                            state->session(), &dropped);
  EXPECT_EQ(saved, state->decisions());
  // Undo all the way: defaults again, also on disk.
  while (state->Undo()) {
  }
  EXPECT_EQ(state->decisions(), Decisions());
  EXPECT_EQ(DecisionsFromJson(nlohmann::json::parse(ReadText(ReviewPath(session_))),
                              state->session(), &dropped),
            Decisions());
}

TEST_F(AppStateTest, PreviewIsNotADecision) {
  auto state = AppState::Open(session_, true);
  Decisions d = state->decisions();
  d.window = std::array<double, 2>{0.5, 0.9};
  state->Preview(d);
  d.window = std::array<double, 2>{0.55, 0.9};
  state->Preview(d);
  EXPECT_EQ(state->undo_depth(), 0u);
  EXPECT_FALSE(fs::exists(ReviewPath(session_)));
  state->CommitPreview();  // The slider is released.
  EXPECT_EQ(state->undo_depth(), 1u);
  ASSERT_TRUE(fs::exists(ReviewPath(session_)));
  state->Undo();
  EXPECT_FALSE(state->decisions().window.has_value());
}

TEST_F(AppStateTest, ReviewJsonRoundTripOnReopen) {
  const std::string session_json_before = ReadText(session_ / "session.json");
  Decisions d;
  {
    auto state = AppState::Open(session_, true);
    d = state->decisions();
    d.operator_rejected = {state->session().samples[0].id, state->session().samples[5].id};
    d.window = std::array<double, 2>{0.61, 0.9};
    d.method = Method::kJoint;
    d.estimate_radius = true;
    d.robot_accuracy_mm = 0.07;
    d.robot_accuracy_deg = 0.02;
    d.robust_loss = RobustLoss::kHuber;
    d.robust_scale_sigma = 2.5;
    state->Commit(d);
  }
  auto again = AppState::Open(session_, true);
  EXPECT_TRUE(again->review().found) << again->review().message;
  EXPECT_EQ(again->decisions(), d);
  again->WaitForSolve();
  ASSERT_NE(again->result(), nullptr);
  EXPECT_EQ(again->result()->samples[0].status, SampleStatus::kOperator);
  EXPECT_EQ(again->result()->robust_loss, "huber at 2.5 sigma");
  EXPECT_EQ(ReadText(session_ / "session.json"), session_json_before) << "never modified";
}

TEST_F(AppStateTest, CorruptReviewJsonIsKeptAsideNotOverwritten) {
  { std::ofstream(ReviewPath(session_)) << "{\"format\": \"spherecal-review/1\", \"rejec"; }
  std::ofstream(session_ / "review.json.corrupt-1") << "older";
  auto state = AppState::Open(session_, true);
  EXPECT_FALSE(state->review().found);
  // The file and line named, without the JSON library's internal exception ids.
  EXPECT_NE(state->review().message.find("review.json:1: invalid JSON"), std::string::npos)
      << state->review().message;
  EXPECT_EQ(state->review().message.find("json.exception"), std::string::npos)
      << state->review().message;
  EXPECT_EQ(state->review().kept_aside, session_ / "review.json.corrupt-2");
  EXPECT_EQ(ReadText(session_ / "review.json.corrupt-2"),
            "{\"format\": \"spherecal-review/1\", \"rejec");
  EXPECT_EQ(ReadText(session_ / "review.json.corrupt-1"), "older");
  EXPECT_FALSE(fs::exists(ReviewPath(session_)));
  EXPECT_EQ(state->decisions(), Decisions());
  // Wrong types are corrupt too.
  std::ofstream(ReviewPath(session_)) << R"({"format": "spherecal-review/1", "rejected": 3})";
  auto third = AppState::Open(session_, true);
  EXPECT_EQ(third->review().kept_aside, session_ / "review.json.corrupt-3");
  // Read-only (screenshot) mode reports but does not move it.
  std::ofstream(ReviewPath(session_)) << "garbage";
  auto readonly = AppState::Open(session_, false);
  EXPECT_TRUE(readonly->review().kept_aside.empty());
  EXPECT_EQ(ReadText(ReviewPath(session_)), "garbage");
}

// Issue 15 #2: the operator's side of a sample is a decision: it reaches the solve, review.json
// and undo.
TEST_F(AppStateTest, OperatorSideIsAnUndoableDecision) {
  auto state = AppState::Open(session_, true);
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  const int found = state->result()->samples[0].side;
  EXPECT_FALSE(state->result()->samples[0].side_from_operator);
  SetSide(*state, 0, -found);
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  EXPECT_EQ(state->result()->samples[0].side, -found);
  EXPECT_TRUE(state->result()->samples[0].side_from_operator);
  // Saved: a reopened window restores it.
  {
    auto again = AppState::Open(session_, true);
    EXPECT_EQ(again->decisions().side_overrides.at(state->session().samples[0].id), -found);
  }
  ASSERT_TRUE(state->Undo());
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  EXPECT_EQ(state->result()->samples[0].side, found);
  EXPECT_TRUE(state->decisions().side_overrides.empty());
}

TEST_F(AppStateTest, ReadOnlyNeverWrites) {
  auto state = AppState::Open(session_, false);
  Decisions d = state->decisions();
  d.method = Method::kPaper;
  state->Commit(d);
  EXPECT_FALSE(fs::exists(ReviewPath(session_)));
}

TEST_F(AppStateTest, WindowChangeRecomputesFast) {
  auto state = AppState::Open(session_, true);
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  EXPECT_EQ(state->session().samples.size(), 30u);
  const unsigned long g0 = state->result_generation();
  int outside_before = 0;
  for (const auto& s : state->result()->samples)
    outside_before += s.status == SampleStatus::kOutsideWindow;
  EXPECT_EQ(outside_before, 0);
  Decisions d = state->decisions();
  d.window = std::array<double, 2>{0.6, 0.92};
  state->Preview(d);
  state->WaitForSolve();
  EXPECT_GT(state->result_generation(), g0);
  ASSERT_NE(state->result(), nullptr);
  int outside = 0;
  for (const auto& s : state->result()->samples) {
    const bool out = s.arc.ok && (s.r_over_R < 0.6 || s.r_over_R > 0.92);
    EXPECT_EQ(s.status == SampleStatus::kOutsideWindow, out) << s.id;
    outside += out;
  }
  EXPECT_GT(outside, 0);
  // A live edit skips the window's stability check (4 more solves); the commit that ends the
  // drag solves in full and has it.
  EXPECT_LT(state->result()->window_shift_sigma, 0.0);
  state->CommitPreview();
  state->WaitForSolve();
  ASSERT_NE(state->result(), nullptr);
  EXPECT_GE(state->result()->window_shift_sigma, 0.0);
  EXPECT_NE(state->result()->window_shift.find("bound"), std::string::npos);
  // Timing: the recompute of a window change, end to end through the background solver.
  std::vector<double> ms;
  for (int k = 0; k < 10; ++k) {
    d.window = std::array<double, 2>{0.55 + 0.005 * k, 0.93};
    const auto t0 = std::chrono::steady_clock::now();
    state->Preview(d);
    state->WaitForSolve();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("recompute after a window change, 30 samples, eiv: median %.2f ms, max %.2f ms\n",
              ms[ms.size() / 2], ms.back());
  // Speed is reported here and in the README, not asserted: a timed assertion fails on a loaded
  // or sanitized build without saying anything about the code.
  EXPECT_EQ(ms.size(), 10u);
}

TEST_F(AppStateTest, CalibrationErrorIsAMessage) {
  auto state = AppState::Open(session_, true);
  state->WaitForSolve();
  Decisions d = state->decisions();
  for (const Sample& s : state->session().samples) d.operator_rejected.insert(s.id);
  state->Commit(d);
  state->WaitForSolve();
  EXPECT_EQ(state->result(), nullptr);
  EXPECT_FALSE(state->solve_error().empty());
  EXPECT_NE(state->last_good(), nullptr) << "the views keep the last valid solution";
  state->Undo();
  state->WaitForSolve();
  EXPECT_NE(state->result(), nullptr);
  EXPECT_TRUE(state->solve_error().empty());
}

// The status line says what Ctrl+Z / Ctrl+Shift+Z changed.
TEST(DescribeChangeTest, NamesWhatChanged) {
  Decisions a, b;
  EXPECT_EQ(DescribeChange(a, b), "");
  b.operator_rejected = {"x03"};
  EXPECT_EQ(DescribeChange(a, b), "x03 rejected");
  EXPECT_EQ(DescribeChange(b, a), "x03 used again");
  b.window = std::array<double, 2>{0.6, 0.92};
  b.side_overrides["y01"] = -1;
  EXPECT_EQ(DescribeChange(a, b), "r/R window none -> [0.6, 0.92]; x03 rejected; y01 side -");
  EXPECT_EQ(DescribeChange(b, a),
            "r/R window [0.6, 0.92] -> none; x03 used again; y01 side found by the search");
  Decisions c = a;
  c.method = Method::kJoint;
  c.target_mm = 0.5;
  c.target_deg = 0.1;
  EXPECT_EQ(DescribeChange(a, c), "method eiv -> joint; target 0.5 mm, 0.1 deg");
}

// review.json's restore message says what the file holds; the recent list drops folders that
// are gone.
TEST_F(AppStateTest, RestoreMessageAndRecentList) {
  std::ofstream(ReviewPath(session_)) << R"({"format": "spherecal-review/1", "method": "paper",
      "window": [0.6, 0.92], "rejected": ["x01", "zz"], "sides": {"x02": "-"}})";
  auto state = AppState::Open(session_, false);
  EXPECT_EQ(state->review().message,
            "restored review.json: method paper, r/R window [0.6, 0.92], 1 rejected by the "
            "operator, 1 side(s) set; ignored 1 id(s) not in this session");
  const fs::path file = dir_ / "recent.json";
  const fs::path gone = dir_ / "gone";
  fs::create_directories(gone);
  AddRecent(file, gone.string());
  AddRecent(file, session_.string());
  EXPECT_EQ(LoadRecent(file).size(), 2u);
  fs::remove_all(gone);
  const std::vector<std::string> left = LoadRecent(file);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0], fs::weakly_canonical(session_).string());
}

// A/B comparison (issue 19). Two known results by hand: A at t = (100, 20, 50) mm, B moved by
// (+0.3, -0.1, 0) mm and turned 0.05 deg about the flange z axis, 30 samples, B without s00.
namespace ab {
CalibrationResult Known(const Eigen::Vector3d& t, double turn_z_deg, const Eigen::Vector3d& std_t,
                        const Eigen::Vector3d& std_r, int rejected) {
  CalibrationResult r;
  r.solution.flange_from_sensor = Eigen::Isometry3d::Identity();
  r.solution.flange_from_sensor.linear() =
      Eigen::AngleAxisd(turn_z_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.solution.flange_from_sensor.translation() = t;
  r.has_std = true;
  r.sigma_includes_robot = true;
  r.std_translation_mm = std_t;
  r.std_rotation_deg = std_r;
  for (int i = 0; i < 30; ++i) {
    SampleResult s;
    s.id = Format("s%02d", i);
    s.status = i < rejected ? SampleStatus::kOperator : SampleStatus::kUsed;
    r.samples.push_back(s);
  }
  return r;
}
}  // namespace ab

TEST(AbComparisonTest, DifferenceAndItsSigmaAgainstHandComputedValues) {
  const CalibrationResult a = ab::Known({100, 20, 50}, 0.0, {0.1, 0.2, 0.3}, {0.01, 0.02, 0.03}, 0);
  const CalibrationResult b =
      ab::Known({100.3, 19.9, 50}, 0.05, {0.05, 0.2, 0.4}, {0.01, 0.02, 0.04}, 1);
  Decisions da, db;
  db.operator_rejected = {"s00"};
  // The same model, B's samples inside A's (29 of 30): the difference of the sample sets has
  // A's 1 sigma x sqrt(30 (1/29 - 1/30)) = A's / sqrt(29).
  const AbComparison nested = CompareAb(a, da, b, db);
  EXPECT_EQ(nested.basis, DifferenceSigma::kShared);
  EXPECT_EQ(nested.used_a, 30);
  EXPECT_EQ(nested.used_b, 29);
  EXPECT_EQ(nested.common, 29);
  const double expected_delta[6] = {0, 0, 0.05, 0.3, -0.1, 0};
  const double expected_sigma[6] = {0.01, 0.02, 0.03, 0.1, 0.2, 0.3};
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(nested.delta[k], expected_delta[k], 1e-9) << DifferenceName(k);
    EXPECT_NEAR(nested.sigma[k], expected_sigma[k] / std::sqrt(29.0), 1e-12) << DifferenceName(k);
  }
  EXPECT_NEAR(nested.ratio[3], 16.1555, 1e-4);  // 0.3 / (0.1 / sqrt(29)).
  EXPECT_NEAR(nested.ratio[2], 8.9753, 1e-4);   // 0.05 / (0.03 / sqrt(29)).
  EXPECT_EQ(nested.largest, 3);
  EXPECT_NEAR(nested.limit_sigma, 3.14398, 1e-4) << "99% over 6 parameters, two-sided";
  EXPECT_TRUE(nested.significant());
  EXPECT_EQ(nested.Summary(),
            "significant: Δx +0.300 mm is 16.16σ (limit 3.14σ: 99% over the 6 parameters)");
  EXPECT_NE(nested.BasisText().find("share 29 of their 30 and 29"), std::string::npos)
      << nested.BasisText();

  // Another method: A and B taken as independent, sqrt(sigma_A^2 + sigma_B^2).
  db.method = Method::kJoint;
  const AbComparison other = CompareAb(a, da, b, db);
  EXPECT_EQ(other.basis, DifferenceSigma::kIndependent);
  EXPECT_NEAR(other.sigma[3], std::sqrt(0.1 * 0.1 + 0.05 * 0.05), 1e-12);
  EXPECT_NEAR(other.sigma[2], 0.05, 1e-12);  // sqrt(0.03^2 + 0.04^2).
  EXPECT_NEAR(other.ratio[3], 2.68328, 1e-4);
  EXPECT_NEAR(other.ratio[2], 1.0, 1e-9);
  EXPECT_FALSE(other.significant()) << "2.7 sigma is below the 3.14 sigma limit";
  EXPECT_EQ(other.Summary(), "not significant: the largest, Δx +0.300 mm, is 2.68σ (limit 3.14σ)");
  EXPECT_NE(other.BasisText().find("independent"), std::string::npos);

  // Without a 1 sigma (closed_form): the difference, no significance.
  CalibrationResult bare = b;
  bare.has_std = false;
  const AbComparison none = CompareAb(a, da, bare, db);
  EXPECT_EQ(none.basis, DifferenceSigma::kNone);
  EXPECT_NEAR(none.delta[3], 0.3, 1e-9);
  EXPECT_FALSE(none.significant());
  // A sigma of the sensor noise only gives way to the one the result was judged in.
  bare.has_std = true;
  bare.sigma_includes_robot = false;
  bare.judged_sigma << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(HandEyeSigma(bare), bare.judged_sigma);
}

TEST_F(AppStateTest, PinnedAIsComparedKeptAcrossUndoRedoAndNeverSaved) {
  auto state = AppState::Open(session_, true);
  state->WaitForSolve();
  EXPECT_EQ(state->pinned_a(), nullptr);
  EXPECT_FALSE(state->Comparison().has_value());
  const unsigned long generation = state->pin_generation();
  ASSERT_TRUE(state->PinA());
  EXPECT_NE(state->pin_generation(), generation);
  const CalibrationResult* a = state->pinned_a();
  ASSERT_EQ(a, state->result());
  EXPECT_EQ(state->pinned_a_decisions(), Decisions());
  EXPECT_EQ(state->saves(), 0) << "pinning is not a decision";
  // A against itself: no difference.
  std::optional<AbComparison> same = state->Comparison();
  ASSERT_TRUE(same.has_value());
  EXPECT_LT(same->delta.norm(), 1e-12);
  EXPECT_EQ(same->common, a->used);
  EXPECT_FALSE(same->significant());

  Decisions d = state->decisions();
  d.operator_rejected.insert(state->session().samples[4].id);
  state->Commit(d);
  state->WaitForSolve();
  const CalibrationResult* b = state->result();
  ASSERT_NE(b, nullptr);
  ASSERT_NE(b, a);
  EXPECT_EQ(state->pinned_a(), a) << "a later result is B";
  const std::optional<AbComparison> c = state->Comparison();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->used_a, a->used);
  EXPECT_EQ(c->used_b, a->used - 1);
  EXPECT_EQ(c->common, a->used - 1);
  EXPECT_EQ(c->basis, DifferenceSigma::kShared);
  const Eigen::Vector3d dt =
      b->solution.flange_from_sensor.translation() - a->solution.flange_from_sensor.translation();
  const Eigen::AngleAxisd turn(b->solution.flange_from_sensor.linear() *
                               a->solution.flange_from_sensor.linear().transpose());
  const Eigen::Vector3d dr = turn.angle() * turn.axis() * 180.0 / M_PI;
  const HandEyeVector sigma_a = HandEyeSigma(*a);
  ASSERT_GT(sigma_a.minCoeff(), 0.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(c->delta[k], dr[k], 1e-12);
    EXPECT_NEAR(c->delta[3 + k], dt[k], 1e-12);
    // One sample fewer: A's 1 sigma / sqrt(n - 1).
    EXPECT_NEAR(c->sigma[3 + k], sigma_a[3 + k] / std::sqrt(a->used - 1.0), 1e-12);
  }
  EXPECT_GT(c->delta.tail<3>().norm(), 0.0);

  // Undo and redo keep A (B is the decisions' result); review.json holds the decisions only.
  ASSERT_TRUE(state->Undo());
  state->WaitForSolve();
  EXPECT_EQ(state->pinned_a(), a);
  ASSERT_TRUE(state->Comparison().has_value());
  EXPECT_LT(state->Comparison()->delta.norm(), 1e-9) << "A's decisions solve to A again";
  ASSERT_TRUE(state->Redo());
  state->WaitForSolve();
  EXPECT_EQ(state->pinned_a(), a);
  EXPECT_EQ(state->Comparison()->used_b, a->used - 1);
  EXPECT_EQ(ReadText(ReviewPath(session_)), DecisionsToJson(state->decisions()).dump(2) + "\n");

  const unsigned long pinned = state->pin_generation();
  state->ClearA();
  EXPECT_EQ(state->pinned_a(), nullptr);
  EXPECT_FALSE(state->Comparison().has_value());
  EXPECT_NE(state->pin_generation(), pinned);
  const unsigned long cleared = state->pin_generation();
  state->ClearA();
  EXPECT_EQ(state->pin_generation(), cleared) << "nothing to clear";
}
}  // namespace
}  // namespace spherecal
