// The calibration flags: one definition for calibrate, report and gui; a flag not given leaves
// the options as they were (the window's review.json decisions under gui --screenshot).
#include "app/calibration_flags.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include "core/error.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

Session TwoSamples() {
  Session s;
  s.samples.resize(2);
  s.samples[0].id = "p01";
  s.samples[1].id = "p02";
  s.folder = "cell";
  return s;
}

CalibrationFlags Parse(std::vector<std::string> args) {
  CLI::App app;
  CalibrationFlags flags;
  AddCalibrationOptions(&app, &flags);
  args.insert(args.begin(), "test");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return flags;
}

std::string ErrorOf(const CalibrationFlags& flags, const CalibrationOptions& base = {}) {
  try {
    ApplyCalibrationFlags(flags, TwoSamples(), base);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationFlagsTest, GivenFlagsApplyAndOthersKeepTheBase) {
  CalibrationOptions base;
  base.method = Method::kJoint;
  base.window = std::array<double, 2>{0.5, 0.9};
  base.operator_rejected = {"p02"};
  base.group_tolerance_deg = 1.5;
  EXPECT_TRUE(Parse({}).Empty());
  const CalibrationOptions same = ApplyCalibrationFlags(Parse({}), TwoSamples(), base);
  EXPECT_EQ(static_cast<const Decisions&>(same), static_cast<const Decisions&>(base));
  EXPECT_EQ(same.group_tolerance_deg, 1.5);

  const CalibrationFlags f =
      Parse({"--window", "paper", "--robot-accuracy", "0.2,0.03", "--reject", "p01", "--side",
             "p02=-", "--target", "0.5,0.1", "--max-iterations", "7"});
  EXPECT_FALSE(f.Empty());
  const CalibrationOptions o = ApplyCalibrationFlags(f, TwoSamples(), base);
  EXPECT_EQ(o.method, Method::kJoint);  // Not given: the base's.
  ASSERT_TRUE(o.window.has_value());
  EXPECT_EQ((*o.window)[1], 0.92);
  EXPECT_EQ(o.robot_accuracy_mm, 0.2);
  EXPECT_EQ(o.robot_accuracy_deg, 0.03);
  EXPECT_EQ(o.operator_rejected, (std::set<std::string>{"p01", "p02"}));
  EXPECT_EQ(o.side_overrides.at("p02"), -1);
  EXPECT_EQ(o.target_mm, 0.5);
  EXPECT_EQ(o.max_iterations, 7);
  // --window none is given: it clears the base's window.
  EXPECT_FALSE(ApplyCalibrationFlags(Parse({"--window", "none"}), TwoSamples(), base).window);
}

TEST(CalibrationFlagsTest, BadFlagsAreNamed) {
  EXPECT_NE(ErrorOf(Parse({"--method", "magic"})).find("method: 'magic' is unknown"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Parse({"--window", "0.9"})).find("--window"), std::string::npos);
  EXPECT_NE(ErrorOf(Parse({"--reject", "p09"})).find("--reject: no sample 'p09' in cell"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Parse({"--side", "p01=up"})).find("--side: 'p01=up'"), std::string::npos);
  EXPECT_NE(ErrorOf(Parse({"--robot-accuracy", "0,1"})).find("--robot-accuracy"),
            std::string::npos);
  // Options that do not go together, also against the base's method.
  EXPECT_NE(ErrorOf(Parse({"--method", "paper", "--estimate-radius"})).find("estimate-radius"),
            std::string::npos);
  CalibrationOptions paper;
  paper.method = Method::kPaper;
  EXPECT_NE(ErrorOf(Parse({"--estimate-radius"}), paper).find("estimate-radius"),
            std::string::npos);
  // CheckCalibrationFlags: before any file is read.
  EXPECT_THROW(CheckCalibrationFlags(Parse({"--target", "-1,0"})), InputError);
  EXPECT_NO_THROW(CheckCalibrationFlags(Parse({"--target", "0.5,0"})));
}

// --review replaces the decisions; --side and --target (not excluded by it) apply on top.
TEST(CalibrationFlagsTest, ReviewThenTheFlagsItAllows) {
  const fs::path dir = fs::temp_directory_path() / ("flags_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "review.json").string();
  std::ofstream(path) << R"({"format": "spherecal-review/1", "method": "paper",
                            "window": [0.6, 0.92], "rejected": ["p01"]})";
  const CalibrationOptions o = ApplyCalibrationFlags(
      Parse({"--review", path, "--side", "p02=+", "--target", "1,0.2"}), TwoSamples(), {});
  EXPECT_EQ(o.method, Method::kPaper);
  EXPECT_EQ(o.operator_rejected.count("p01"), 1u);
  EXPECT_EQ(o.side_overrides.at("p02"), 1);
  EXPECT_EQ(o.target_deg, 0.2);
  EXPECT_THROW(Parse({"--review", path, "--method", "eiv"}), CLI::ExcludesError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spherecal
