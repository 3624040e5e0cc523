// The window's state without a window: undo/redo of decisions, review.json written at every
// decision and restored on reopening, a corrupt review.json kept aside, a window change
// recomputing the result (and prints how fast; the target is <= 16 ms for 30 samples).
#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "app/gui/recent.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/session_io.h"
#include "core/simulator.h"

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

}  // namespace
}  // namespace spherecal
