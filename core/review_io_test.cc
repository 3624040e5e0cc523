// review.json: what the window saves is what it and `calibrate --review` read back.
#include "core/review_io.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

Session TwoSamples() {
  Session s;
  s.samples.resize(2);
  s.samples[0].id = "p01";
  s.samples[1].id = "p02";
  s.folder = "/nonexistent/session";
  return s;
}

TEST(ReviewIoTest, DecisionsRoundTrip) {
  Decisions d;
  d.method = Method::kJoint;
  d.window = std::array<double, 2>{0.55, 0.95};
  d.estimate_radius = true;
  d.robust_loss = RobustLoss::kCauchy;
  d.robust_scale_sigma = 4.0;
  d.robot_accuracy_mm = 0.2;
  d.robot_accuracy_deg = 0.03;
  d.operator_rejected = {"p02"};
  d.side_overrides = {{"p01", -1}};
  d.target_mm = 0.5;
  d.target_deg = 0.1;
  const nlohmann::json j = DecisionsToJson(d);
  EXPECT_EQ(j["format"], "spherecal-review/1");
  EXPECT_EQ(j["sides"]["p01"], "-");
  std::vector<std::string> dropped;
  const Decisions back = DecisionsFromJson(nlohmann::json::parse(j.dump()), TwoSamples(), &dropped);
  EXPECT_EQ(back, d);
  EXPECT_TRUE(dropped.empty());
  // The operator's decisions are the options' fields: nothing else of them changes.
  const CalibrationOptions o(back);
  EXPECT_EQ(o.method, Method::kJoint);
  EXPECT_EQ(o.target_mm, 0.5);
  EXPECT_EQ(o.group_tolerance_deg, CalibrationOptions().group_tolerance_deg);
}

TEST(ReviewIoTest, VersionOneFilesWithoutSidesOrTargetsRead) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"format": "spherecal-review/1", "window": [0.6, 0.92], "method": "paper",
          "rejected": ["p01", "x99"]})");
  std::vector<std::string> dropped;
  const Decisions d = DecisionsFromJson(j, TwoSamples(), &dropped);
  EXPECT_EQ(d.method, Method::kPaper);
  ASSERT_TRUE(d.window.has_value());
  EXPECT_EQ((*d.window)[1], 0.92);
  EXPECT_EQ(d.operator_rejected, std::set<std::string>{"p01"});
  EXPECT_TRUE(d.side_overrides.empty());
  EXPECT_EQ(d.target_mm, 0.0);
  EXPECT_EQ(dropped, std::vector<std::string>{"x99"});
}

TEST(ReviewIoTest, BadFieldsAreNamed) {
  const char* cases[][2] = {
      {R"({"format": "spherecal-review/2"})", "review.json: format"},
      {R"({"format": "spherecal-review/1", "method": 3})", "review.json: method"},
      {R"({"format": "spherecal-review/1", "method": "ransac"})",
       "review.json: method: 'ransac' is unknown; expected eiv, paper, joint or closed_form"},
      {R"({"format": "spherecal-review/1", "robust_loss": "magic"})", "review.json: robust_loss"},
      {R"({"format": "spherecal-review/1", "window": [0.6]})", "review.json: window"},
      {R"({"format": "spherecal-review/1", "sides": {"p01": "up"}})", "review.json: sides: p01"},
      {R"({"format": "spherecal-review/1", "target": {"mm": "a", "deg": 1}})",
       "review.json: target.mm"},
  };
  for (const auto& [text, named] : cases) {
    try {
      DecisionsFromJson(nlohmann::json::parse(text), TwoSamples(), nullptr);
      ADD_FAILURE() << text << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  }
}

// calibrate --review: strict about ids of another session, keeps what is not a decision.
TEST(ReviewIoTest, ReviewOptionsAreStrictAndKeepThePipelineOptions) {
  const fs::path dir = fs::temp_directory_path() / ("review_io_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "review.json";
  CalibrationOptions base;
  base.group_tolerance_deg = 2.0;
  base.arc.inlier_threshold_mm = 0.45;
  std::ofstream(path)
      << R"({"format": "spherecal-review/1", "method": "paper", "rejected": ["p02"]})";
  const CalibrationOptions o = ReviewOptions(path.string(), TwoSamples(), base);
  EXPECT_EQ(o.method, Method::kPaper);
  EXPECT_EQ(o.operator_rejected.count("p02"), 1u);
  EXPECT_EQ(o.group_tolerance_deg, 2.0);
  EXPECT_EQ(o.arc.inlier_threshold_mm, 0.45);
  std::ofstream(path) << R"({"format": "spherecal-review/1", "rejected": ["zz"]})";
  try {
    ReviewOptions(path.string(), TwoSamples(), base);
    ADD_FAILURE() << "an id of another session was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": rejected: no sample 'zz'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spherecal
