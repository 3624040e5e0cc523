// The program writers against the importers: every format's program of random poses (near
// gimbal lock too) is read back by ParsePoseText exactly, in order and without warnings.
#include "core/program_writer.h"

#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/import.h"

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d FromValues(PoseConvention convention, const std::vector<double>& values) {
  Eigen::Isometry3d pose;
  std::string error;
  EXPECT_TRUE(PoseFromValues(convention, values, 1.0, &pose, &error)) << error;
  return pose;
}

// 20 poses: gimbal lock and near it in the Euler conventions (KUKA B, FANUC P = Rz Ry Rx's
// middle angle; Staubli's ry), 180-degree turns, angles near +-180, then random rotations; the
// translations up to +-2000 mm.
std::vector<PlannedPose> RandomPoses(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> mm(-2000.0, 2000.0), deg(-180.0, 180.0), unit(-1.0, 1.0);
  auto xyz = [&] { return std::vector<double>{mm(rng), mm(rng), mm(rng)}; };
  auto euler = [&](PoseConvention c, double a, double b, double cc) {
    std::vector<double> v = xyz();
    v.insert(v.end(), {a, b, cc});
    return FromValues(c, v);
  };
  const PoseConvention kuka = PoseConvention::kKukaXyzabc;
  const PoseConvention staubli = PoseConvention::kStaubliXyzrxryrz;
  std::vector<Eigen::Isometry3d> transforms = {
      euler(kuka, deg(rng), 90.0, deg(rng)),
      euler(kuka, deg(rng), -90.0, deg(rng)),
      euler(kuka, deg(rng), 89.99999, deg(rng)),
      euler(kuka, deg(rng), -89.9999, deg(rng)),
      euler(kuka, 179.99999, 45.0, -179.99999),
      euler(kuka, -180.0, -135.0, 180.0),
      euler(staubli, deg(rng), 90.0, deg(rng)),
      euler(staubli, deg(rng), -89.99999, deg(rng)),
      euler(kuka, 0.0, 0.0, 0.0),
  };
  for (int k = 0; k < 3; ++k) {  // Half turns: quaternion w = 0, rotation vector of length pi.
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() =
        Eigen::AngleAxisd(kPi, Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized())
            .toRotationMatrix();
    t.translation() = Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    transforms.push_back(t);
  }
  while (transforms.size() < 20) {
    Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = q.normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    transforms.push_back(t);
  }
  std::vector<PlannedPose> poses;
  for (size_t i = 0; i < transforms.size(); ++i) {
    poses.push_back({"plan_" + std::to_string(i + 1), "g" + std::to_string(i % 3), transforms[i]});
  }
  return poses;
}

PoseFile ReadBack(const std::vector<ProgramFile>& files) {
  std::optional<CompanionText> companion;
  if (files.size() == 2) companion = CompanionText{files[1].text, files[1].name};
  return ParsePoseText(files[0].text, files[0].name, PoseImportOptions(), companion);
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// Writes `poses`, reads them back and compares.
void ExpectRoundTrip(ProgramFormat format, const std::vector<PlannedPose>& poses,
                     PoseConvention csv_convention) {
  const std::vector<ProgramFile> files =
      WriteProgram(format, poses, "spherecal_plan", csv_convention);
  const PoseFile file = ReadBack(files);
  EXPECT_TRUE(file.warnings.empty()) << Joined(file.warnings) << files[0].text;
  EXPECT_EQ(file.convention, ProgramConvention(format, csv_convention));
  EXPECT_EQ(file.units, ProgramUnits(format));
  EXPECT_FALSE(file.units_assumed);
  const std::vector<ImportedPose> read = file.Ordered();
  ASSERT_EQ(read.size(), poses.size()) << files[0].text;
  const std::vector<std::string> names = ProgramPoseNames(format, poses);
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Isometry3d& a = poses[i].base_from_flange;
    const Eigen::Isometry3d& b = read[i].transform;
    EXPECT_EQ(read[i].name, names[i]);
    EXPECT_LT((a.translation() - b.translation()).norm(), 1e-3) << names[i];
    const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
    EXPECT_LT(angle * 180.0 / kPi, 1e-4) << names[i];
  }
}

TEST(ProgramWriter, RoundTripsEveryFormat) {
  const std::map<ProgramFormat, std::string> format_names = {
      {ProgramFormat::kFanuc, "FANUC TP listing"},
      {ProgramFormat::kKuka, "KUKA program"},
      {ProgramFormat::kAbb, "ABB RAPID module"},
      {ProgramFormat::kUr, "Universal Robots script"},
      {ProgramFormat::kCsv, "CSV table"}};
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<PlannedPose> poses = RandomPoses(seed);
    for (ProgramFormat format : AllProgramFormats()) {
      SCOPED_TRACE(ProgramFormatName(format) + " seed " + std::to_string(seed));
      ExpectRoundTrip(format, poses, PoseConvention::kKukaXyzabc);
      EXPECT_EQ(ReadBack(WriteProgram(format, poses, "spherecal_plan")).format,
                format_names.at(format));
    }
  }
}

TEST(ProgramWriter, CsvRoundTripsEveryConvention) {
  const std::vector<PlannedPose> poses = RandomPoses(4);
  for (PoseConvention convention : AllPoseConventions()) {
    SCOPED_TRACE(PoseConventionName(convention));
    ExpectRoundTrip(ProgramFormat::kCsv, poses, convention);
  }
}

TEST(ProgramWriter, FilesAreNamedAfterTheProgram) {
  const std::vector<PlannedPose> poses = RandomPoses(5);
  auto names = [&](ProgramFormat f, const std::string& program) {
    std::vector<std::string> n;
    for (const ProgramFile& file : WriteProgram(f, poses, program)) n.push_back(file.name);
    return n;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(names(ProgramFormat::kFanuc, "spherecal_plan"), V{"SPHERECAL_PLAN.ls"});
  EXPECT_EQ(names(ProgramFormat::kKuka, "spherecal_plan"),
            (V{"spherecal_plan.src", "spherecal_plan.dat"}));
  EXPECT_EQ(names(ProgramFormat::kAbb, "spherecal_plan"), V{"spherecal_plan.mod"});
  EXPECT_EQ(names(ProgramFormat::kUr, "spherecal_plan"), V{"spherecal_plan.script"});
  EXPECT_EQ(names(ProgramFormat::kCsv, "spherecal_plan"), V{"spherecal_plan.csv"});
  // Made a valid name: '_' for other characters, a letter first, the language's length.
  EXPECT_EQ(names(ProgramFormat::kKuka, "2nd plan-b"), (V{"p2nd_plan_b.src", "p2nd_plan_b.dat"}));
  EXPECT_EQ(names(ProgramFormat::kFanuc, "2nd plan-b"), V{"P2ND_PLAN_B.ls"});
  EXPECT_EQ(names(ProgramFormat::kKuka, std::string(30, 'k'))[0], std::string(24, 'k') + ".src");
  EXPECT_EQ(names(ProgramFormat::kAbb, "main"), V{"main_module.mod"});
  const std::string src = WriteProgram(ProgramFormat::kKuka, poses, "2nd plan-b")[0].text;
  EXPECT_NE(src.find("DEF p2nd_plan_b( )"), std::string::npos);
}

TEST(ProgramWriter, IdsBecomeValidUniqueNames) {
  std::vector<PlannedPose> poses = RandomPoses(6);
  const std::vector<std::string> ids = {"p-01",
                                        "1st",
                                        "a b",
                                        "a_b",
                                        "A B",
                                        "",
                                        "P-01",
                                        std::string(40, 'x'),
                                        std::string(40, 'x') + "y",
                                        "\xc3\xbc",
                                        "say \"hi\"",
                                        "#7",
                                        "c,d",
                                        "e]f:g",
                                        "  ",
                                        "x;y",
                                        "line\nbreak",
                                        "//",
                                        "plan_19",
                                        "plan_19"};
  for (size_t i = 0; i < poses.size(); ++i) poses[i].id = ids[i];
  const std::regex identifier("[A-Za-z][A-Za-z0-9_]{0,31}");
  for (ProgramFormat format : AllProgramFormats()) {
    SCOPED_TRACE(ProgramFormatName(format));
    ExpectRoundTrip(format, poses, PoseConvention::kFanucXyzwpr);
    const std::vector<std::string> names = ProgramPoseNames(format, poses);
    std::set<std::string> lower;
    for (const std::string& n : names) {
      std::string l = n;
      for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      lower.insert(l);
      if (format == ProgramFormat::kAbb || format == ProgramFormat::kUr) {
        EXPECT_TRUE(std::regex_match(n, identifier)) << n;
      }
    }
    if (format != ProgramFormat::kCsv) {
      EXPECT_EQ(lower.size(), poses.size());
    }
  }
  const std::vector<std::string> abb = ProgramPoseNames(ProgramFormat::kAbb, poses);
  EXPECT_EQ(abb[0], "p_p_01");
  EXPECT_EQ(abb[1], "p_1st");
  EXPECT_EQ(abb[2], "p_a_b");
  EXPECT_EQ(abb[3], "p_a_b_2");
  EXPECT_EQ(abb[4], "p_A_B_3");
  EXPECT_EQ(abb[5], "p_6");  // No id: the pose's number.
  EXPECT_EQ(abb[7], "p_" + std::string(30, 'x'));
  EXPECT_EQ(abb[8], "p_" + std::string(28, 'x') + "_2");
  const std::vector<std::string> csv = ProgramPoseNames(ProgramFormat::kCsv, poses);
  EXPECT_EQ(csv[2], "a b");
  EXPECT_EQ(csv[4], "A B");
  EXPECT_EQ(csv[5], "pose_6");
  EXPECT_EQ(csv[10], "say \"hi\"");
  EXPECT_EQ(csv[11], "#7");
  EXPECT_EQ(csv[14], "pose_15");
  EXPECT_EQ(csv[16], "line_break");
  EXPECT_EQ(csv[18], "plan_19");
  EXPECT_EQ(csv[19], "plan_19_2");
}

TEST(ProgramWriter, ProgramsSayWhatToCheckAndUseTheFlange) {
  const std::vector<PlannedPose> poses = RandomPoses(7);
  const std::map<ProgramFormat, std::vector<std::string>> expected = {
      {ProgramFormat::kFanuc, {"UF : 0, UT : 0", "UTOOL_NUM=0", "UFRAME_NUM=0", "J P[1:plan_1]"}},
      {ProgramFormat::kKuka, {"$TOOL = $NULLFRAME", "$BASE = $NULLFRAME", "PTP XP1"}},
      {ProgramFormat::kAbb, {"PROC main()", "MoveJ p_plan_1, v100, fine, tool0\\WObj:=wobj0;"}},
      {ProgramFormat::kUr, {"def spherecal_plan():", "movej(p_plan_1, a=0.5, v=0.25)"}},
      {ProgramFormat::kCsv, {"id,x [mm],y [mm],z [mm],A [deg],B [deg],C [deg]\n"}}};
  for (ProgramFormat format : AllProgramFormats()) {
    const std::string text = WriteProgram(format, poses, "spherecal_plan")[0].text;
    EXPECT_NE(text.find("spherecal plan"), std::string::npos) << text;
    for (const char* word : {"reach", "collisions"}) {
      EXPECT_NE(text.find(word), std::string::npos) << ProgramFormatName(format) << ": " << word;
    }
    for (const std::string& s : expected.at(format)) {
      EXPECT_NE(text.find(s), std::string::npos) << ProgramFormatName(format) << ": " << s;
    }
  }
  const std::string dat = WriteProgram(ProgramFormat::kKuka, poses, "spherecal_plan")[1].text;
  EXPECT_NE(dat.find("DECL FDAT FP1={TOOL_NO 0,BASE_NO 0,IPO_FRAME #BASE}"), std::string::npos);
}

TEST(ProgramWriter, RefusesNoPosesAndNonFinitePoses) {
  EXPECT_THROW(WriteProgram(ProgramFormat::kAbb, {}, "x"), std::invalid_argument);
  std::vector<PlannedPose> poses = RandomPoses(8);
  poses[3].base_from_flange.translation().x() = std::nan("");
  EXPECT_THROW(WriteProgram(ProgramFormat::kUr, poses, "x"), std::invalid_argument);
}

TEST(ProgramWriter, ParsesFormatNames) {
  for (ProgramFormat format : AllProgramFormats()) {
    EXPECT_EQ(ParseProgramFormat(ProgramFormatName(format)), format);
  }
  EXPECT_EQ(ParseProgramFormat("fanuc"), ProgramFormat::kFanuc);
  EXPECT_EQ(ParseProgramFormat("kuka"), ProgramFormat::kKuka);
  EXPECT_EQ(ParseProgramFormat("abb"), ProgramFormat::kAbb);
  EXPECT_EQ(ParseProgramFormat("ur"), ProgramFormat::kUr);
  EXPECT_EQ(ParseProgramFormat("csv"), ProgramFormat::kCsv);
  EXPECT_EQ(ParseProgramFormat("KUKA"), ProgramFormat::kKuka);
  for (const char* bad : {"", "rapid", "fanuc ", "urscript", "ls", "k", "csvs"}) {
    EXPECT_EQ(ParseProgramFormat(bad), std::nullopt) << bad;
  }
}

}  // namespace
}  // namespace spherecal
