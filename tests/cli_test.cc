// The spherecal executable as a user runs it: exit codes, one-line errors, outputs written
// whole or not at all, and the input folder left byte-for-byte unchanged.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;

struct Outcome {
  int status = -1;
  std::string out, err;
};

// Runs the executable with arguments (no shell quoting needed: no spaces in our paths).
Outcome Spherecal(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("cli_out_" + std::to_string(::getpid()));
  const fs::path err = fs::temp_directory_path() / ("cli_err_" + std::to_string(::getpid()));
  const std::string command = std::string(SPHERECAL_EXE) + " " + args + " >" + out.string() +
                              " 2>" + err.string() + " </dev/null";
  Outcome r;
  const int raw = std::system(command.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Every file of a folder with its content.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    files[fs::relative(e.path(), dir).string()] = ss.str();
  }
  return files;
}

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("spherecal_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    session_ = root_ / "session";
    const Outcome r = Spherecal("simulate --out " + session_.string() + " --seed 5 --background");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path root_, session_;
};
fs::path CliTest::root_, CliTest::session_;

TEST_F(CliTest, CheckPrintsCounts) {
  const Outcome r = Spherecal("check " + session_.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("samples: 30\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("groups (from session.json): 3\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pose convention: kuka_xyzabc"), std::string::npos);
  EXPECT_NE(r.out.find("OK\n"), std::string::npos);
}

TEST_F(CliTest, CalibrateWritesEveryOutputAndLeavesTheSessionUnchanged) {
  const auto before = Snapshot(session_);
  const fs::path out = root_ / "cal";
  fs::create_directories(out);
  const Outcome r =
      Spherecal("calibrate " + session_.string() + " -o " + (out / "result.json").string() +
                " --opencv-yaml " + (out / "he.yaml").string() + " --samples-csv " +
                (out / "samples.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Snapshot(session_), before);
  EXPECT_NE(r.out.find("flange_from_sensor (kuka_xyzabc"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("+- "), std::string::npos);
  const auto files = Snapshot(out);
  ASSERT_EQ(files.size(), 3u);  // No temporaries left.
  const auto j = nlohmann::json::parse(files.at("result.json"));
  EXPECT_EQ(j["format"], "spherecal-result/1");
  EXPECT_EQ(j["samples"].size(), 30u);
  // The sphere's 1 sigma, the 9x9 covariance verify reads, the sensor axes.
  EXPECT_EQ(j["sphere"]["std"].size(), 3u);
  EXPECT_GT(j["sphere"]["std"][0].get<double>(), 0.0);
  ASSERT_EQ(j["covariance"]["matrix"].size(), 9u);
  EXPECT_EQ(j["covariance"]["matrix"][8].size(), 9u);
  EXPECT_NEAR(std::sqrt(j["covariance"]["matrix"][3][3].get<double>()),
              j["hand_eye"]["std"]["translation"][0].get<double>(), 1e-9);
  EXPECT_EQ(j["profile_axes"], nlohmann::json({"y", "z"}));
  EXPECT_NE(files.at("he.yaml").find("R_cam2gripper"), std::string::npos);
  EXPECT_NE(files.at("he.yaml").find("%YAML:1.0"), std::string::npos);
  EXPECT_EQ(std::count(files.at("samples.csv").begin(), files.at("samples.csv").end(), '\n'), 31);
}

// --reject and the robust loss from the command line; --review takes the window's decisions
// file and gives the same result as those decisions typed as flags.
TEST_F(CliTest, RejectRobustLossAndReviewFile) {
  const fs::path out = root_ / "review";
  fs::create_directories(out);
  const Outcome flags =
      Spherecal("calibrate " + session_.string() + " -o " + (out / "flags.json").string() +
                " --reject x03,y07 --window 0.5,0.95 --robust-loss cauchy"
                " --robust-scale 2.5");
  ASSERT_EQ(flags.status, 0) << flags.err;
  EXPECT_NE(flags.out.find("robust loss cauchy at 2.5 sigma"), std::string::npos) << flags.out;
  const fs::path review = out / "review.json";
  std::ofstream(review) << R"({"format": "spherecal-review/1", "window": [0.5, 0.95],
    "method": "eiv", "estimate_radius": false, "robot_accuracy": {"mm": 0.05, "deg": 0.01},
    "robust_loss": "cauchy", "robust_scale_sigma": 2.5, "rejected": ["y07", "x03"]})";
  const Outcome file =
      Spherecal("calibrate " + session_.string() + " -o " + (out / "review_result.json").string() +
                " --review " + review.string());
  ASSERT_EQ(file.status, 0) << file.err;
  auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  };
  nlohmann::json a = read(out / "flags.json"), b = read(out / "review_result.json");
  // The covariance may differ in the last bits between two runs (Ceres); the pose may not.
  for (const char* part : {"translation", "rotation_deg"}) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a["hand_eye"]["std"][part][k].get<double>(),
                  b["hand_eye"]["std"][part][k].get<double>(), 1e-12);
    }
  }
  a["hand_eye"].erase("std");
  b["hand_eye"].erase("std");
  EXPECT_EQ(a["hand_eye"], b["hand_eye"]);
  int operator_rejected = 0;
  for (const auto& s : a["samples"]) {
    if (s["id"] == "x03" || s["id"] == "y07") {
      EXPECT_EQ(s["status"], "rejected");
      ++operator_rejected;
    }
  }
  EXPECT_EQ(operator_rejected, 2);

  // Each mistake: exit 2, one line naming what is wrong, nothing written.
  std::ofstream(out / "other.json") << R"({"format": "spherecal-review/1", "rejected": ["q99"]})";
  for (const std::string& bad :
       {std::string("--reject nope"), std::string("--robust-loss magic"),
        std::string("--robust-scale -1"), "--review " + (out / "other.json").string(),
        "--review " + (out / "missing.json").string(),
        "--review " + review.string() + " --method paper"}) {
    const Outcome r = Spherecal("calibrate " + session_.string() + " -o " +
                                (out / "bad.json").string() + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(out / "bad.json")) << bad;
  }
}

TEST_F(CliTest, OutputInsideTheSessionIsRefused) {
  const auto before = Snapshot(session_);
  const Outcome r =
      Spherecal("calibrate " + session_.string() + " -o " + (session_ / "result.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("inside the session folder"), std::string::npos) << r.err;
  EXPECT_EQ(Snapshot(session_), before);
}

TEST_F(CliTest, BadInputIsOneLineExit2AndWritesNothing) {
  const fs::path bad = root_ / "bad";
  fs::remove_all(bad);
  fs::copy(session_, bad, fs::copy_options::recursive);
  {
    auto j = nlohmann::json::parse(std::ifstream(bad / "session.json"));
    j["samples"][3]["pose"] = {1, 2};
    std::ofstream(bad / "session.json") << j.dump(1);
  }
  const auto before = Snapshot(bad);
  const fs::path out = root_ / "bad_out";
  fs::create_directories(out);
  for (const std::string command : {"check", "calibrate"}) {
    const Outcome r = Spherecal(command + " " + bad.string() + " -o " + (out / "r.json").string());
    if (command == "check") continue;  // check takes no -o: a usage error, also exit 2.
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(
        r.err.find("session.json: samples[3].pose: expected 6 numbers for kuka_xyzabc, got 2"),
        std::string::npos)
        << r.err;
  }
  EXPECT_TRUE(fs::is_empty(out));
  EXPECT_EQ(Snapshot(bad), before);
  const Outcome check = Spherecal("check " + bad.string());
  EXPECT_EQ(check.status, 2);
}

TEST_F(CliTest, UsageErrorsAreExit2) {
  for (const std::string& args :
       std::vector<std::string>{"", "frobnicate", "calibrate", "calibrate /nonexistent",
                                "calibrate " + session_.string() + " --window 0.9",
                                "calibrate " + session_.string() + " --method magic",
                                "calibrate " + session_.string() + " --robot-accuracy x",
                                "simulate --out " + (root_ / "s2").string() + " --convention nope",
                                "simulate --out " + (root_ / "s3").string() + " --outliers 2"}) {
    const Outcome r = Spherecal(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(root_ / "s2"));
  EXPECT_FALSE(fs::exists(root_ / "s3"));
}

TEST_F(CliTest, ImpossibleCalibrationIsExit3WithTheReason) {
  const fs::path one = root_ / "one_orientation";
  fs::remove_all(one);
  fs::copy(session_, one, fs::copy_options::recursive);
  auto j = nlohmann::json::parse(std::ifstream(one / "session.json"));
  nlohmann::json keep = nlohmann::json::array();
  for (const auto& s : j["samples"]) {
    if (s["group"] == "x") keep.push_back(s);
  }
  j["samples"] = keep;
  std::ofstream(one / "session.json") << j.dump(1);
  const Outcome r =
      Spherecal("calibrate " + one.string() + " -o " + (root_ / "never.json").string());
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("add poses rotated by >= 15 deg about two different axes"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(root_ / "never.json"));
}

TEST_F(CliTest, SimulateRefusesToOverwriteWithoutForce) {
  const Outcome r = Spherecal("simulate --out " + session_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos);
}

// Issue 20 #1, #3: --force only ever replaces a session folder and nothing else; never the
// current folder; devices are written, not replaced.
TEST_F(CliTest, ForceNeverDeletesOtherFiles) {
  const fs::path thesis = root_ / "thesis";
  fs::create_directories(thesis);
  std::ofstream(thesis / "thesis.tex") << "\\documentclass{article}";
  Outcome r = Spherecal("simulate --out " + thesis.string() + " --force");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no session.json"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(thesis / "thesis.tex"));
  r = Spherecal("simulate --out " + thesis.string() + "/. --force");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(fs::exists(thesis / "thesis.tex"));
  // From inside the folder: `--out .` is refused, whatever it holds.
  const std::string in_thesis = "cd " + thesis.string() + " && " + SPHERECAL_EXE;
  EXPECT_NE(std::system((in_thesis + " simulate --out . --force 2>/dev/null").c_str()), 0);
  EXPECT_TRUE(fs::exists(thesis / "thesis.tex"));
  // A simulated session is replaced with --force, staged beside it.
  const fs::path sim = root_ / "sim";
  ASSERT_EQ(Spherecal("simulate --out " + sim.string() + " --seed 1").status, 0);
  r = Spherecal("simulate --out " + sim.string() + "/. --seed 2 --force");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Spherecal("check " + sim.string()).status, 0);
  for (const auto& e : fs::directory_iterator(root_)) {
    EXPECT_NE(e.path().filename().string().rfind(".", 0), 0u) << e.path();
  }
  fs::remove_all(sim);
  fs::remove_all(thesis);
}

TEST_F(CliTest, DevicesAsOutputsAreWrittenNotReplaced) {
  Outcome r = Spherecal("calibrate " + session_.string() + " -o /dev/null");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  r = Spherecal("calibrate " + session_.string() + " -o /dev/full");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  // /dev/stdout reaches the caller's stdout (here a file) as the result.
  r = Spherecal("calibrate " + session_.string() + " -o /dev/stdout --samples-csv /dev/null");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{", 0), 0u) << r.out;  // The JSON first, then the summary.
  EXPECT_NE(r.out.find("\"hand_eye\""), std::string::npos) << r.out;
  EXPECT_FALSE(fs::is_regular_file(fs::symlink_status("/dev/stdout")));
}

TEST_F(CliTest, BundledSampleSessionChecksAndCalibrates) {
  const fs::path sample = fs::path(SPHERECAL_SOURCE_DIR) / "resources" / "sample-session";
  const Outcome check = Spherecal("check " + sample.string());
  EXPECT_EQ(check.status, 0) << check.err;
  EXPECT_NE(check.out.find("samples: 30\n"), std::string::npos);
  const Outcome cal =
      Spherecal("calibrate " + sample.string() + " -o " + (root_ / "sample.json").string());
  EXPECT_EQ(cal.status, 0) << cal.err;
  // Against the bundled truth: within the tolerance of the accuracy study (4x RMS).
  const auto truth = nlohmann::json::parse(std::ifstream(sample / "truth.json"));
  const auto result = nlohmann::json::parse(std::ifstream(root_ / "sample.json"));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(result["hand_eye"]["matrix"][k][3].get<double>(),
                truth["hand_eye"][k][3].get<double>(), 1.2);
  }
}

}  // namespace

namespace spherecal {
namespace {

// Issue 15: a verdict on every result; "fail" is exit 4 with the result still written.
TEST_F(CliTest, FailVerdictExitsFourAndStillWritesTheResult) {
  const fs::path sim = root_ / "radius-off";
  ASSERT_EQ(Spherecal("simulate --out " + sim.string() + " --seed 3").status, 0);
  nlohmann::json j;
  std::ifstream(sim / "session.json") >> j;
  j["sphere"]["radius"] = j["sphere"]["radius"].get<double>() * 1.03;
  std::ofstream(sim / "session.json") << j.dump(2);
  const fs::path out = root_ / "radius-off.json";
  const Outcome r = Spherecal("calibrate " + sim.string() + " -o " + out.string());
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(r.out.rfind("verdict: FAIL", 0), 0u) << r.out;
  ASSERT_TRUE(fs::exists(out));
  nlohmann::json result;
  std::ifstream(out) >> result;
  EXPECT_EQ(result["verdict"]["level"], "fail");
  EXPECT_NE(result["verdict"]["reasons"][0].get<std::string>().find("radius"), std::string::npos);
  // A good session passes: exit 0, verdict first.
  const Outcome good = Spherecal("calibrate " + session_.string() + " -o " + out.string());
  EXPECT_EQ(good.status, 0) << good.err;
  EXPECT_EQ(good.out.rfind("verdict: PASS", 0), 0u) << good.out;
  // --side and --target are checked and named.
  EXPECT_EQ(
      Spherecal("calibrate " + session_.string() + " -o " + out.string() + " --side x01=?").status,
      2);
  const Outcome t = Spherecal("calibrate " + session_.string() + " -o " + out.string() +
                              " --target 0.0001,0.00001");
  EXPECT_EQ(t.status, 4);
  EXPECT_NE(t.out.find("target"), std::string::npos) << t.out;
  fs::remove_all(sim);
}

}  // namespace
}  // namespace spherecal

// verify: the README's example (a calibration, then 5 poses of the same cell with the sensor
// moved by 0.5 mm / 0.1 deg): still valid exit 0, moved exit 4, bad input exit 2 and one line,
// --json written, the check session untouched.
TEST_F(CliTest, VerifyTellsStillValidFromMovedByExitStatus) {
  const fs::path old = root_ / "old.json";
  ASSERT_EQ(Spherecal("calibrate " + session_.string() + " -o " + old.string()).status, 0);
  const fs::path ok = root_ / "check-ok", moved = root_ / "check-moved";
  ASSERT_EQ(
      Spherecal("simulate --preset verify --extra-orientations 5 --seed 11 --out " + ok.string())
          .status,
      0);
  ASSERT_EQ(Spherecal("simulate --preset verify --extra-orientations 5 --seed 11 --move-mm 0.5 "
                      "--move-deg 0.1 --out " +
                      moved.string())
                .status,
            0);
  const auto before = Snapshot(moved);
  const Outcome still = Spherecal("verify " + ok.string() + " --result " + old.string());
  EXPECT_EQ(still.status, 0) << still.out << still.err;
  EXPECT_EQ(still.out.rfind("verify: still valid", 0), 0u) << still.out;
  // --report: the one-page PNG (spherecal-render), never inside the session.
  const fs::path png = root_ / "verify.png";
  const Outcome rep = Spherecal("verify " + ok.string() + " --result " + old.string() +
                                " --report " + png.string());
  EXPECT_EQ(rep.status, 0) << rep.out << rep.err;
  EXPECT_GT(fs::file_size(png), 10000u);
  const Outcome inside = Spherecal("verify " + ok.string() + " --result " + old.string() +
                                   " --report " + (ok / "v.png").string());
  EXPECT_EQ(inside.status, 2) << inside.err;
  EXPECT_NE(inside.err.find("inside the session folder"), std::string::npos) << inside.err;
  EXPECT_FALSE(fs::exists(ok / "v.png"));
  const fs::path json = root_ / "verify.json";
  const Outcome m = Spherecal("verify " + moved.string() + " --result " + old.string() +
                              " --json " + json.string());
  EXPECT_EQ(m.status, 4) << m.out << m.err;
  EXPECT_EQ(m.out.rfind("verify: moved by ", 0), 0u) << m.out;
  EXPECT_NE(m.out.find(": recalibrate"), std::string::npos) << m.out;
  EXPECT_EQ(Snapshot(moved), before);
  nlohmann::json j;
  std::ifstream(json) >> j;
  EXPECT_EQ(j["format"], "spherecal-verify/1");
  EXPECT_EQ(j["verdict"]["level"], "moved");
  EXPECT_EQ(j["samples"].size(), 5u);
  // Bad input: one line, exit 2, nothing written.
  fs::remove(json);
  for (const std::string& args :
       {"verify " + moved.string(), "verify " + moved.string() + " --tcp 1,2,3",
        "verify " + moved.string() + " --result " + (root_ / "missing.json").string() + " --json " +
            json.string(),
        "verify " + moved.string() + " --result " + old.string() + " --convention kuka_xyzabc",
        "verify " + moved.string() + " --result " + old.string() + " --reject nope",
        "verify " + moved.string() + " --result " + session_.string() + "/session.json"}) {
    const Outcome bad = Spherecal(args);
    EXPECT_EQ(bad.status, 2) << args << "\n" << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << args << "\n" << bad.err;
    EXPECT_FALSE(fs::exists(json));
  }
  // A typed tool frame (KUKA X Y Z A B C of the calibration), the sphere then free: a 2 mm /
  // 0.5 deg move is seen.
  nlohmann::json r;
  std::ifstream(old) >> r;
  std::string tcp;
  for (const auto& v : r["hand_eye"]["conventions"]["kuka_xyzabc"]) {
    tcp += (tcp.empty() ? "" : ",") + std::to_string(v.get<double>());
  }
  const fs::path far = root_ / "check-far";
  ASSERT_EQ(Spherecal("simulate --preset verify --extra-orientations 8 --seed 11 --move-mm 2 "
                      "--move-deg 0.5 --out " +
                      far.string())
                .status,
            0);
  const Outcome typed = Spherecal("verify " + far.string() + " --tcp " + tcp);
  EXPECT_EQ(typed.status, 4) << typed.out << typed.err;
  EXPECT_NE(typed.out.find("--tcp-std"), std::string::npos) << typed.out;
  fs::remove_all(ok);
  fs::remove_all(moved);
  fs::remove_all(far);
}

// plan: the sample cell's plan as a KUKA program and plan.json; bad input exit 2, limits that
// leave too few poses exit 3, both one line and nothing written.
TEST_F(CliTest, PlanWritesTheProgramAndPlanJson) {
  const std::string cell =
      "plan --sphere 1253.6,-12.5,599.7 --radius 34.75 --hand-eye "
      "2.371,-0.824,107.518,-42.49,6.28,-4.60 --start "
      "1339.1761,-69.5088,952.0712,-42.0399,21.9130,176.8667 --convention kuka_xyzabc";
  const fs::path dir = root_ / "plan";
  const Outcome r = Spherecal(cell + " --samples 30 --format kuka --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("predicted 1 sigma:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the paper's plan (30 poses):"), std::string::npos) << r.out;
  nlohmann::json j;
  std::ifstream(dir / "plan.json") >> j;
  EXPECT_EQ(j["format"], "spherecal-plan/1");
  EXPECT_EQ(j["pose_convention"], "kuka_xyzabc");
  ASSERT_EQ(j["poses"].size(), 30u);
  EXPECT_EQ(j["poses"][0]["pose"].size(), 6u);
  EXPECT_GT(j["poses"][0]["r_over_R"].get<double>(), 0.3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(j["predicted_std"]["translation_mm"][k].get<double>(),
              j["paper_plan_std"]["translation_mm"][k].get<double>());
  }
  EXPECT_TRUE(fs::exists(dir / "spherecal_plan.src"));
  EXPECT_TRUE(fs::exists(dir / "spherecal_plan.dat"));
  for (const std::string& args :
       {cell + " --format robot --out " + (root_ / "p2").string(),
        cell + " --format abb --samples 2 --out " + (root_ / "p2").string(),
        "plan --sphere 1,2 --radius 34.75 --hand-eye 0,0,100,0,0,0 --start 0,0,0,0,0,0 "
        "--convention kuka_xyzabc --format ur --out " +
            (root_ / "p2").string()}) {
    const Outcome bad = Spherecal(args);
    EXPECT_EQ(bad.status, 2) << args << "\n" << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  }
  const Outcome boxed =
      Spherecal(cell + " --format abb --box 0,0,0,1,1,1 --out " + (root_ / "p2").string());
  EXPECT_EQ(boxed.status, 3) << boxed.err;
  EXPECT_NE(boxed.err.find("--box"), std::string::npos) << boxed.err;
  EXPECT_FALSE(fs::exists(root_ / "p2"));
  fs::remove_all(dir);
}

// report and gui run in spherecal-render beside spherecal (app/render_cli.h), with the same
// flags, messages and exit statuses; without it, one line and exit 1.
TEST_F(CliTest, RenderCommandsRunInTheRendererBesideIt) {
  const fs::path png = root_ / "render.png";
  Outcome r = Spherecal("report " + session_.string() + " -o " + png.string() +
                        " --size 640x360 --method paper --window paper");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(fs::file_size(png), 1000u);
  r = Spherecal("report --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--estimate-radius"), std::string::npos) << r.out;
  r = Spherecal("gui " + session_.string() + " --screenshot " + png.string() + " --window 0.9");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("spherecal: --window"), std::string::npos) << r.err;
  // spherecal alone in a folder: the renderer cannot be found.
  const fs::path lonely = root_ / "lonely";
  fs::create_directories(lonely);
  fs::copy_file(SPHERECAL_EXE, lonely / "spherecal", fs::copy_options::overwrite_existing);
  const std::string command = (lonely / "spherecal").string() + " report " + session_.string() +
                              " -o " + (root_ / "x.png").string() + " 2>" +
                              (root_ / "lonely.err").string();
  const int raw = std::system(command.c_str());
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 1);
  std::ifstream in(root_ / "lonely.err");
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("cannot start " + (lonely / "spherecal-render").string()), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(root_ / "x.png"));
  // The commands that do not render still run there.
  EXPECT_EQ(
      std::system(((lonely / "spherecal").string() + " check " + session_.string() + " >/dev/null")
                      .c_str()),
      0);
}
