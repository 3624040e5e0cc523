#include "core/session_io.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class SessionIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spherecal_io_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "profiles");
    root_ = {{"format", "spherecal-session/1"},
             {"name", "test"},
             {"units", "mm"},
             {"sphere", {{"radius", 34.75}}},
             {"pose_convention", "kuka_xyzabc"},
             {"samples",
              {{{"id", "a"},
                {"group", "x"},
                {"pose", {1, 2, 3, 90, 0, 0}},
                {"profile", "profiles/a.csv"}},
               {{"id", "b"},
                {"pose", {4, 5, 6, 0, 0, 0}},
                {"profile", "profiles/b.csv"},
                {"side", "-"}}}}};
    WriteProfile("a.csv", "# comment\ny,z\n1.5,2.5\n,3\nnan,4\n-.5,+6e1\n");
    WriteProfile("b.csv", "y,z\r\n1,2\r\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void WriteProfile(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / "profiles" / name, std::ios::binary) << text;
  }
  void Save() { std::ofstream(dir_ / "session.json") << root_.dump(1); }
  // Reads and returns the InputError message ("" if none).
  std::string ReadError() {
    Save();
    try {
      ReadSession(dir_);
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
      return m;
    }
    return "";
  }

  fs::path dir_;
  json root_;
};

TEST_F(SessionIoTest, ReadsAValidSession) {
  Save();
  const Session s = ReadSession(dir_);
  EXPECT_EQ(s.name, "test");
  EXPECT_DOUBLE_EQ(s.sphere_radius_mm, 34.75);
  ASSERT_EQ(s.samples.size(), 2u);
  const Sample& a = s.samples[0];
  EXPECT_EQ(a.group, "x");
  ASSERT_EQ(a.profile.size(), 2u);  // Two no-return points skipped.
  EXPECT_EQ(a.skipped_points, 2);
  EXPECT_DOUBLE_EQ(a.profile[1].x(), -0.5);
  EXPECT_DOUBLE_EQ(a.profile[1].y(), 60.0);
  // KUKA A = 90: x axis to y axis.
  EXPECT_TRUE((a.base_from_flange.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(a.base_from_flange.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(a.side.has_value());
  EXPECT_EQ(*s.samples[1].side, -1);
  EXPECT_EQ(s.samples[1].profile.size(), 1u);  // CRLF handled.
  EXPECT_EQ(s.NormalAxis(), 0);
}

TEST_F(SessionIoTest, MetresAreConvertedToMillimetres) {
  root_["units"] = "m";
  root_["sphere"]["radius"] = 0.03475;
  Save();
  const Session s = ReadSession(dir_);
  EXPECT_NEAR(s.sphere_radius_mm, 34.75, 1e-12);
  EXPECT_NEAR(s.samples[0].base_from_flange.translation().z(), 3000.0, 1e-9);
  EXPECT_NEAR(s.samples[0].profile[0].x(), 1500.0, 1e-9);
}

TEST_F(SessionIoTest, ProfileAxesChooseTheHeaderAndNormal) {
  root_["profile_axes"] = {"z", "x"};
  WriteProfile("a.csv", "z,x\n1,2\n");
  WriteProfile("b.csv", "Z, X\n1,2\n");
  Save();
  const Session s = ReadSession(dir_);
  EXPECT_EQ(s.NormalAxis(), 1);
  EXPECT_TRUE(s.SensorPoint(s.samples[0].profile[0]).isApprox(Eigen::Vector3d(2, 0, 1)));
}

TEST_F(SessionIoTest, FieldErrorsNameTheFieldAndExpectation) {
  struct Case {
    std::function<void(json&)> mutate;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("format"); }, "format: missing"},
      {[](json& j) { j["format"] = "spherecal-session/2"; },
       "format: 'spherecal-session/2' is not supported"},
      {[](json& j) { j["format"] = 1; }, "format: expected a string, got a number"},
      {[](json& j) { j["units"] = "inch"; }, "units: 'inch' is not a unit; expected 'mm' or 'm'"},
      {[](json& j) { j.erase("sphere"); }, "sphere: missing"},
      {[](json& j) { j["sphere"] = 5; }, "sphere: expected an object"},
      {[](json& j) { j["sphere"]["radius"] = -1; }, "sphere.radius: expected a positive number"},
      {[](json& j) { j["sphere"]["radius"] = "34"; },
       "sphere.radius: expected a number, got a string"},
      {[](json& j) { j["pose_convention"] = "abb"; },
       "pose_convention: 'abb' is unknown; expected one of matrix"},
      {[](json& j) { j.erase("pose_convention"); }, "pose_convention: missing"},
      {[](json& j) { j["profile_axes"] = {"y"}; }, "profile_axes: expected two axis names"},
      {[](json& j) {
         j["profile_axes"] = {"y", "w"};
       },
       "profile_axes[1]: 'w' is not x, y or z"},
      {[](json& j) {
         j["profile_axes"] = {"y", "y"};
       },
       "profile_axes: the two axes must differ"},
      {[](json& j) { j["samples"] = json::array(); }, "samples: expected at least one sample"},
      {[](json& j) { j["samples"] = 3; }, "samples: expected an array, got a number"},
      {[](json& j) { j["samples"][1] = 3; }, "samples[1]: expected an object, got a number"},
      {[](json& j) { j["samples"][1]["id"] = "a"; },
       "samples[1].id: 'a' is used by an earlier sample"},
      {[](json& j) { j["samples"][1]["id"] = ""; }, "samples[1].id: expected a non-empty id"},
      {[](json& j) { j["samples"][0].erase("id"); }, "samples[0].id: missing"},
      {[](json& j) { j["samples"][0]["group"] = 4; }, "samples[0].group: expected a string"},
      {[](json& j) {
         j["samples"][0]["pose"] = {1, 2, 3};
       },
       "samples[0].pose: expected 6 numbers for kuka_xyzabc, got 3"},
      {[](json& j) { j["samples"][0]["pose"][2] = "x"; },
       "samples[0].pose[2]: expected a number, got a string"},
      {[](json& j) { j["samples"][0]["pose"] = "1 2 3"; },
       "samples[0].pose: expected an array of numbers"},
      {[](json& j) { j["samples"][0]["pose"][0] = 1e300; },
       "samples[0].pose: translation out of range"},
      {[](json& j) { j["samples"][0].erase("profile"); }, "samples[0].profile: missing"},
      {[](json& j) { j["samples"][0]["profile"] = "profiles/none.csv"; },
       "samples[0].profile: file 'profiles/none.csv' not found"},
      {[](json& j) { j["samples"][0]["profile"] = "../x.csv"; },
       "samples[0].profile: '../x.csv' leaves the session folder"},
      {[](json& j) { j["samples"][0]["profile"] = "/etc/passwd"; },
       "samples[0].profile: '/etc/passwd' is absolute"},
      {[](json& j) { j["samples"][0]["profile"] = "profiles"; },
       "samples[0].profile: 'profiles' is not a regular file"},
      {[](json& j) { j["samples"][1]["side"] = "left"; }, "samples[1].side: 'left' is not a side"},
      {[](json& j) {
         j["pose_convention"] = "xyz_quat_wxyz";
         j["samples"][0]["pose"] = {0, 0, 0, 2, 0, 0, 0};
       },
       "samples[0].pose: quaternion norm"},
  };
  for (const Case& c : cases) {
    SetUp();
    c.mutate(root_);
    const std::string message = ReadError();
    EXPECT_NE(message.find((dir_ / "session.json").string() + ": " + c.expected), std::string::npos)
        << "got: " << message << "\nexpected: " << c.expected;
  }
}

TEST_F(SessionIoTest, JsonSyntaxErrorsNameTheLine) {
  std::ofstream(dir_ / "session.json") << "{\n \"format\": \"spherecal-session/1\",\n oops\n}";
  try {
    ReadSession(dir_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("session.json:3: invalid JSON"), std::string::npos)
        << e.what();
  }
}

TEST_F(SessionIoTest, DeepNestingAndMissingFileAreErrors) {
  std::ofstream(dir_ / "session.json") << std::string(100000, '[') << std::string(100000, ']');
  EXPECT_THROW(ReadSession(dir_), InputError);
  EXPECT_THROW(ReadSession(dir_ / "nothing"), InputError);
}

TEST_F(SessionIoTest, ProfileErrorsNameTheLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"x,z\n1,2\n", "a.csv:1: header 'x,z' does not match profile_axes; expected 'y,z'"},
      {"y,z\n1,2\n3\n", "a.csv:3: expected 2 comma-separated values (y,z), got '3'"},
      {"y,z\n1,2,3\n", "a.csv:2: expected 2 comma-separated values"},
      {"y,z\n1,abc\n", "a.csv:2: column z: expected a finite number, empty or nan, got 'abc'"},
      {"y,z\ninf,1\n", "a.csv:2: column y: expected a finite number"},
      {"y,z\n1e30,1\n", "a.csv:2: column y: 1e30 is out of range"},
      {"", "a.csv: empty file; expected a header 'y,z'"},
      {"# only a comment\n", "a.csv: empty file"},
      {std::string("y,z\n1,\0", 7) + "2\n", "a.csv:2: binary data"},
  };
  for (const auto& [text, expected] : cases) {
    WriteProfile("a.csv", text);
    const std::string message = ReadError();
    EXPECT_NE(message.find(expected), std::string::npos)
        << "got: " << message << "\nexpected: " << expected;
  }
}

// Issue 20 #11: a file with CR-only line ends (old Mac editors) was one comment line, "empty".
TEST_F(SessionIoTest, LineEndsLfCrLfAndLoneCrAreAllLineEnds) {
  for (const std::string eol : {"\n", "\r\n", "\r"}) {
    WriteProfile("a.csv", "# written by a sensor tool" + eol + "y,z" + eol + "1,2" + eol + "3,4" +
                              eol + eol + "5,6");
    Save();
    const Session s = ReadSession(dir_);
    ASSERT_EQ(s.samples[0].profile.size(), 3u) << "line end " << (eol == "\r" ? "CR" : eol);
    EXPECT_DOUBLE_EQ(s.samples[0].profile[2].x(), 5.0);
    EXPECT_DOUBLE_EQ(s.samples[0].profile[2].y(), 6.0);
  }
  // Lines are still counted: the bad value is on line 4 whatever ends the lines.
  WriteProfile("a.csv", "# c\ry,z\r1,2\rx,3\r");
  EXPECT_NE(ReadError().find("a.csv:4: column y"), std::string::npos) << ReadError();
}

TEST_F(SessionIoTest, ByteOrderMarkIsAccepted) {
  WriteProfile("a.csv", "\xEF\xBB\xBFy,z\n1,2\n");
  Save();
  EXPECT_EQ(ReadSession(dir_).samples[0].profile.size(), 1u);
}

TEST_F(SessionIoTest, LinkLeavingTheFolderIsRefused) {
  const fs::path outside = dir_.string() + "_outside.csv";
  std::ofstream(outside) << "y,z\n1,2\n";
  fs::create_symlink(outside, dir_ / "profiles" / "link.csv");
  root_["samples"][0]["profile"] = "profiles/link.csv";
  EXPECT_NE(ReadError().find("is a link that leaves the session folder"), std::string::npos);
  fs::remove(outside);
}

TEST_F(SessionIoTest, PointLimitIsEnforced) {
  Save();
  SessionReadOptions options;
  options.max_points_per_profile = 1;
  EXPECT_THROW(ReadSession(dir_, options), InputError);
  options = SessionReadOptions();
  options.max_profile_bytes = 10;
  EXPECT_THROW(ReadSession(dir_, options), InputError);
}

// Issue 20 #9: two samples pointing at one profile file (by name, by another path, or by a
// link) count one measurement twice: an error naming both samples.
TEST_F(SessionIoTest, OneProfileForTwoSamplesIsRefused) {
  root_["samples"][1]["profile"] = "profiles/a.csv";
  std::string m = ReadError();
  EXPECT_NE(m.find("samples[1].profile"), std::string::npos) << m;
  EXPECT_NE(m.find("already the profile of sample 'a'"), std::string::npos) << m;
  root_["samples"][1]["profile"] = "profiles/./a.csv";
  EXPECT_NE(ReadError().find("already the profile of sample 'a'"), std::string::npos);
  fs::create_symlink("a.csv", dir_ / "profiles" / "alias.csv");
  root_["samples"][1]["profile"] = "profiles/alias.csv";
  EXPECT_NE(ReadError().find("already the profile of sample 'a'"), std::string::npos);
  root_["samples"][1]["profile"] = "profiles/b.csv";
  EXPECT_EQ(ReadError(), "");
}

// Issue 20 #11: ids and groups with control characters would forge terminal lines.
TEST_F(SessionIoTest, ControlCharactersInIdsAreRefused) {
  root_["samples"][0]["id"] = "a\nOK: all good";
  EXPECT_NE(ReadError().find("samples[0].id: "), std::string::npos);
  root_["samples"][0]["id"] = std::string("a\x1b[2J");
  EXPECT_NE(ReadError().find("contains a control character"), std::string::npos);
  root_["samples"][0]["id"] = "a";
  root_["samples"][0]["group"] = std::string("x\0y", 3);
  EXPECT_NE(ReadError().find("samples[0].group: "), std::string::npos);
  root_["samples"][0]["group"] = "x y é";
  EXPECT_EQ(ReadError(), "");
}

TEST_F(SessionIoTest, TotalPointLimitIsEnforcedAndNamed) {
  Save();
  SessionReadOptions options;
  options.max_total_points = 2;  // a.csv has 2 points (two are "no return"), b.csv 1.
  try {
    ReadSession(dir_, options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-total-points"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("samples[1].profile"), std::string::npos) << e.what();
  }
  options.max_total_points = 3;
  EXPECT_NO_THROW(ReadSession(dir_, options));
}

TEST_F(SessionIoTest, OwnSessionsReadBackUnchanged) {
  Save();
  const Session s = ReadSession(dir_);
  const fs::path copy = dir_.string() + "_copy";
  fs::remove_all(copy);
  WriteSession(s, copy, false);
  const Session t = ReadSession(copy);
  ASSERT_EQ(t.samples.size(), s.samples.size());
  for (size_t i = 0; i < s.samples.size(); ++i) {
    EXPECT_EQ(t.samples[i].id, s.samples[i].id);
    EXPECT_EQ(t.samples[i].group, s.samples[i].group);
    EXPECT_EQ(t.samples[i].pose_values, s.samples[i].pose_values);
    EXPECT_EQ(t.samples[i].side, s.samples[i].side);
    EXPECT_EQ(t.samples[i].profile, s.samples[i].profile);  // Exact: shortest round-trip text.
  }
  // An existing folder is not overwritten unless asked.
  EXPECT_THROW(WriteSession(s, copy, false), InputError);
  WriteSession(s, copy, true);
  fs::remove_all(copy);
}

TEST_F(SessionIoTest, WriteFileAtomicallyLeavesNoTemporary) {
  WriteFileAtomically(dir_ / "out.txt", "hello");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_THROW(WriteFileAtomically(dir_ / "missing" / "out.txt", "x"), InputError);
}

}  // namespace
}  // namespace spherecal

namespace spherecal {
namespace {

// Profiles are parsed in batches on several threads: the error reported is still the first in
// session order, a profile's before a later sample's field, and every profile is read.
TEST_F(SessionIoTest, FirstErrorInSessionOrderWithProfilesParsedInParallel) {
  json samples = json::array();
  for (int i = 0; i < 40; ++i) {
    const std::string id = "s" + std::to_string(i);
    samples.push_back(
        {{"id", id}, {"pose", {1.0 * i, 2, 3, 0, 0, 0}}, {"profile", "profiles/" + id + ".csv"}});
    WriteProfile(id + ".csv", "y,z\n" + std::to_string(i) + ",2\n3,4\n");
  }
  root_["samples"] = samples;
  Save();
  const Session s = ReadSession(dir_);
  ASSERT_EQ(s.samples.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    ASSERT_EQ(s.samples[i].profile.size(), 2u);
    EXPECT_EQ(s.samples[i].profile[0].x(), static_cast<double>(i));
  }
  WriteProfile("s30.csv", "y,z\nbad,1\n");
  WriteProfile("s3.csv", "y,z\n1,2,3\n");
  EXPECT_NE(ReadError().find("s3.csv:2: expected 2 comma-separated values"), std::string::npos);
  // A later sample's field error does not hide an earlier profile's (s3, in the same batch).
  root_["samples"][5]["pose"] = {1, 2};
  EXPECT_NE(ReadError().find("s3.csv:2:"), std::string::npos);
  WriteProfile("s3.csv", "y,z\n1,2\n");
  const std::string field = ReadError();
  EXPECT_NE(field.find("samples[5].pose"), std::string::npos) << field;
  root_["samples"][5]["pose"] = {1, 2, 3, 0, 0, 0};
  EXPECT_NE(ReadError().find("s30.csv:2: column y"), std::string::npos);
}

}  // namespace
}  // namespace spherecal
