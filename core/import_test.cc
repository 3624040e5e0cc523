// The importers against hand-written fixtures (tests/fixtures/import/), whose expected values
// are read off the files by hand, and their error messages.
#include "core/import.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/import_poses_internal.h"
#include "core/import_text.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

const double kHalfSqrt2 = std::sqrt(0.5);

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
bool BeginsWith(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

fs::path Fixture(const std::string& name) {
  return fs::path(SPHERECAL_SOURCE_DIR) / "tests" / "fixtures" / "import" / name;
}

std::vector<std::string> Names(const std::vector<ImportedPose>& poses) {
  std::vector<std::string> names;
  for (const ImportedPose& p : poses) names.push_back(p.name);
  return names;
}

std::vector<int> Lines(const std::vector<ImportedPose>& poses) {
  std::vector<int> lines;
  for (const ImportedPose& p : poses) lines.push_back(p.line);
  return lines;
}

bool AnyContains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(text) != std::string::npos; });
}

// The InputError message of `f` ("" if none); checks it is one line.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  return "";
}

std::string PoseError(const std::string& text, const std::string& name,
                      const PoseImportOptions& options = PoseImportOptions()) {
  return ErrorOf([&] { ParsePoseText(text, name, options); });
}

void ExpectVectorNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected,
                      double tolerance) {
  EXPECT_LT((actual - expected).norm(), tolerance)
      << actual.transpose() << " vs " << expected.transpose();
}

// ------------------------------------------------------------------------------- text helpers

TEST(ImportTextTest, ParseDecimalAcceptsControllerNumbersOnly) {
  double v = 0;
  for (const auto& [text, value] : std::vector<std::pair<std::string, double>>{{"-.384", -0.384},
                                                                               {"9E9", 9e9},
                                                                               {"+1.5e-3", 1.5e-3},
                                                                               {"1.", 1.0},
                                                                               {".5", 0.5},
                                                                               {" 2 ", 2.0},
                                                                               {"9E+09", 9e9},
                                                                               {"-0", 0.0}}) {
    EXPECT_TRUE(import_text::ParseDecimal(text, &v)) << text;
    EXPECT_EQ(v, value) << text;
  }
  for (const std::string bad :
       {"1.2.3", "0x10", "inf", "nan", "", "-", "1e", "e5", "1,5", "7OO", "--1", "1e5.5", "."}) {
    EXPECT_FALSE(import_text::ParseDecimal(bad, &v)) << bad;
  }
}

TEST(ImportTextTest, SourceTextNormalisesLineEndingsAndByteOrderMark) {
  const import_text::SourceText src("f",
                                    "\xEF\xBB\xBF"
                                    "a\r\nb\rc\n\nd");
  ASSERT_EQ(src.LineCount(), 5);
  EXPECT_EQ(src.Line(1), "a");
  EXPECT_EQ(src.Line(2), "b");
  EXPECT_EQ(src.Line(3), "c");
  EXPECT_EQ(src.Line(4), "");
  EXPECT_EQ(src.Line(5), "d");
  EXPECT_EQ(src.LineAt(src.text().find('d')), 5);
  EXPECT_EQ(ErrorOf([&] { src.Fail(3, "what"); }), "f:3: what");
}

TEST(ImportTextTest, CsvFieldsSeparatorsQuotesAndDecimalComma) {
  EXPECT_EQ(import_text::DetectSeparator("a;b;\"c,d\""), ';');
  EXPECT_EQ(import_text::DetectSeparator("a,b"), ',');
  EXPECT_EQ(import_text::DetectSeparator("a\tb"), '\t');
  EXPECT_EQ(import_text::DetectSeparator("a  b"), ' ');
  EXPECT_EQ(import_text::SplitFields(" \"N U T, 0\" , 2,,", ','),
            (std::vector<std::string>{"N U T, 0", "2", "", ""}));
  EXPECT_EQ(import_text::SplitFields("  1   2\t3 ", ' '),
            (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(import_text::SplitFields("\"a \"\"b\"\"\";c", ';'),
            (std::vector<std::string>{"a \"b\"", "c"}));
  double v = 0;
  EXPECT_TRUE(import_text::ParseCsvNumber("600,5", ';', &v));
  EXPECT_EQ(v, 600.5);
  EXPECT_FALSE(import_text::ParseCsvNumber("600,5", ',', &v));
  EXPECT_FALSE(import_text::ParseCsvNumber("1,000.5", ';', &v));
}

// ------------------------------------------------------------------------------------ pairing

TEST(ImportPairingTest, NaturalOrderAndNumbersInNames) {
  std::vector<std::string> names = {"scan_10.yaml", "scan_2.yaml", "scan_1.yaml", "Scan_3.yaml",
                                    "scan_02.yaml"};
  std::sort(names.begin(), names.end(), NaturalLess);
  EXPECT_EQ(names, (std::vector<std::string>{"scan_1.yaml", "scan_02.yaml", "scan_2.yaml",
                                             "Scan_3.yaml", "scan_10.yaml"}));
  EXPECT_TRUE(NaturalLess("p2", "p10"));
  EXPECT_FALSE(NaturalLess("p10", "p2"));
  EXPECT_FALSE(NaturalLess("p2", "p2"));
  EXPECT_EQ(LastNumber("scan_12"), 12);
  EXPECT_EQ(LastNumber("P[12]"), 12);
  EXPECT_EQ(LastNumber("Waypoint_3_p"), 3);
  EXPECT_EQ(LastNumber("x0007"), 7);
  EXPECT_EQ(LastNumber("home"), std::nullopt);
  EXPECT_EQ(LastNumber("p12345678901"), std::nullopt);
  EXPECT_EQ(SampleIdFromName("P[12]"), "P12");
  EXPECT_EQ(SampleIdFromName("pts{2}"), "pts2");
  EXPECT_EQ(SampleIdFromName("*line26"), "line26");
  EXPECT_EQ(SampleIdFromName("P 1"), "P1");
  EXPECT_EQ(SampleIdFromName("../x"), "x");
}

std::vector<ImportedPose> NumberedPoses(const std::vector<int>& numbers) {
  std::vector<ImportedPose> poses;
  for (int n : numbers) {
    ImportedPose p;
    p.name = "P[" + std::to_string(n) + "]";
    p.number = n;
    p.line = 10 + n;
    poses.push_back(p);
  }
  return poses;
}

TEST(ImportPairingTest, ByOrder) {
  const std::vector<fs::path> profiles = {"s/scan_1.yaml", "s/scan_2.yaml", "s/scan_3.yaml"};
  Pairing p = PairPosesWithProfiles(NumberedPoses({1, 2, 3}), "prog.ls", profiles, PairBy::kOrder);
  EXPECT_EQ(p.pairs, (std::vector<std::pair<size_t, size_t>>{{0, 0}, {1, 1}, {2, 2}}));
  EXPECT_TRUE(p.warnings.empty());
  // Numbers that disagree with the order are pointed out.
  p = PairPosesWithProfiles(NumberedPoses({3, 2, 1}), "prog.ls", profiles, PairBy::kOrder);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_PRED2(Contains, p.warnings[0], "P[3] with scan_1.yaml");
  EXPECT_PRED2(BeginsWith, ErrorOf([&] {
                 PairPosesWithProfiles(NumberedPoses({1, 2}), "prog.ls", profiles, PairBy::kOrder);
               }),
               "prog.ls: 2 poses but 3 profile files");
}

TEST(ImportPairingTest, ByName) {
  const std::vector<fs::path> profiles = {"s/scan_12.yaml", "s/scan_3.yaml"};
  const Pairing p =
      PairPosesWithProfiles(NumberedPoses({1, 12, 3}), "prog.ls", profiles, PairBy::kName);
  EXPECT_EQ(p.pairs, (std::vector<std::pair<size_t, size_t>>{{1, 0}, {2, 1}}));
  EXPECT_EQ(p.unpaired_poses, std::vector<size_t>{0});  // P[1], e.g. home: not used.
  EXPECT_EQ(ErrorOf([&] {
              PairPosesWithProfiles(NumberedPoses({12}), "prog.ls", profiles, PairBy::kName);
            }),
            "s/scan_3.yaml: no pose numbered 3 in prog.ls");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 PairPosesWithProfiles(NumberedPoses({3, 12}), "prog.ls",
                                       {"a/scan_3.yaml", "b/p3.csv"}, PairBy::kName);
               }),
               "b/p3.csv: number 3 is also the number of a/scan_3.yaml");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 PairPosesWithProfiles(NumberedPoses({3}), "prog.ls", {"home.yaml"}, PairBy::kName);
               }),
               "home.yaml: no number in the file name");
  std::vector<ImportedPose> unnumbered = NumberedPoses({3});
  unnumbered[0].number.reset();
  EXPECT_EQ(ErrorOf([&] {
              PairPosesWithProfiles(unnumbered, "prog.ls", {"scan_3.yaml"}, PairBy::kName);
            }),
            "prog.ls:13: P[3] has no number to pair by");
}

// -------------------------------------------------------------------------------------- FANUC

TEST(ImportPosesTest, FanucListing) {
  const PoseFile f = ParsePoseFile(Fixture("fanuc_sphere.ls"));
  EXPECT_EQ(f.format, "FANUC TP listing");
  EXPECT_EQ(f.convention, PoseConvention::kFanucXyzwpr);
  EXPECT_EQ(f.units, "mm");
  EXPECT_FALSE(f.units_assumed);
  EXPECT_EQ(Names(f.declared), (std::vector<std::string>{"P[1]", "P[2]", "P[3]", "P[4]"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{32, 38, 48, 54}));
  const ImportedPose& p1 = f.declared[0];
  EXPECT_EQ(p1.values, (std::vector<double>{1180.2, -10.5, 700.3, 180.0, -0.384, 90.0}));
  EXPECT_EQ(p1.number, 1);
  EXPECT_EQ(p1.config, "N U T, 0, 0, 0");
  EXPECT_EQ(p1.frame, "UF 0, UT 1");
  // P[2]: E1 and the GP2 group are ignored; no leading zero.
  EXPECT_EQ(f.declared[1].values, (std::vector<double>{0.5, 0, 1000, 0, 0, 0}));
  EXPECT_EQ(f.declared[1].config, "F U T, 0, 0, 1");
  ExpectVectorNear(f.declared[1].transform.translation(), {0.5, 0, 1000}, 1e-12);
  EXPECT_TRUE(f.declared[1].transform.linear().isIdentity(1e-15));
  // P[3]: W -90, P 45, R -180: R = Rz(-180) Ry(45) Rx(-90) maps x to (-c, 0, -c), z to (0,-1,0).
  ExpectVectorNear(f.declared[2].transform.linear().col(0), {-kHalfSqrt2, 0, -kHalfSqrt2}, 1e-12);
  ExpectVectorNear(f.declared[2].transform.linear().col(2), {0, -1, 0}, 1e-12);
  // /MN: J P[2]; //L P[4] (commented out); L P[1:"start"]; C P[3] / : P[1] (a revisit); PR[5].
  ASSERT_TRUE(f.motion_order.has_value());
  EXPECT_EQ(Names(f.Ordered()), (std::vector<std::string>{"P[2]", "P[1]", "P[3]"}));
  EXPECT_TRUE(AnyContains(f.warnings, "fanuc_sphere.ls:28: P[1] is moved to again"));
  EXPECT_TRUE(AnyContains(f.warnings, "not of the flange"));  // UT 1.
  // Issue 16: the move to PR[5], the unused P[4] and P[2]'s E1 are said.
  const std::string path = Fixture("fanuc_sphere.ls").string();
  EXPECT_TRUE(AnyContains(f.warnings, path + ":30: a move to the position register PR[5], which is "
                                             "set at run time, not in this listing; skipped"));
  EXPECT_TRUE(AnyContains(f.warnings, path + ": 1 of 4 declared positions are not used by any "
                                             "motion and are left out: P[4]"));
  EXPECT_TRUE(AnyContains(f.warnings, path + ":38: P[2] carries an extended axis E1 of 250 mm; the "
                                             "poses are of the arm only unless the rail is "
                                             "integrated into the world frame"));
}

const char* kFanucHead = "/PROG T\n/MN\n   1:L P[1] 100mm/sec FINE ;\n/POS\n";
const char* kFanucPosition =
    "P[1]{\n   GP1:\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\n"
    "\tX = 1180.2 mm,\tY = 0 mm,\tZ = 700 mm,\n\tW = 180 deg,\tP = 0 deg,\tR = 0 deg\n};\n";

std::string FanucWith(const std::string& from, const std::string& to) {
  std::string text = std::string(kFanucHead) + kFanucPosition + "/END\n";
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(ImportPosesTest, FanucErrorsNameFileAndLine) {
  EXPECT_EQ(ParsePoseText(FanucWith("", ""), "t.ls").declared.size(), 1u);
  EXPECT_EQ(PoseError(FanucWith("Z = 700 mm", "Z = 7.0.0 mm"), "t.ls"),
            "t.ls:8: P[1] Z: expected a number, got '7.0.0'");
  EXPECT_EQ(PoseError(FanucWith("Z = 700 mm", "Z = 700 in"), "t.ls"),
            "t.ls:8: P[1] Z: expected the unit mm, got 'in'");
  EXPECT_EQ(PoseError(FanucWith(",\tR = 0 deg", ""), "t.ls"),
            "t.ls:5: P[1]: missing R (expected X, Y, Z mm and W, P, R deg)");
  EXPECT_PRED2(BeginsWith,
               PoseError(FanucWith("X = 1180.2 mm,\tY = 0 mm,\tZ = 700 mm,\n\tW = 180 deg,\tP = 0 "
                                   "deg,\tR = 0 deg",
                                   "J1 = 10 deg, J2 = 0 deg"),
                         "t.ls"),
               "t.ls:8: P[1] is in joint representation (J1)");
  // Without the robot's kinematics joints give no pose: the message says how to convert.
  EXPECT_PRED2(Contains,
               PoseError(FanucWith("X = 1180.2 mm,\tY = 0 mm,\tZ = 700 mm,\n\tW = 180 deg,\tP = 0 "
                                   "deg,\tR = 0 deg",
                                   "J1 = 10 deg, J2 = 0 deg"),
                         "t.ls"),
               "convert the program to Cartesian representation on the controller");
  EXPECT_EQ(PoseError(FanucWith("L P[1]", "L P[7]"), "t.ls"),
            "t.ls:3: P[7] is moved to but not declared in this file");
  EXPECT_EQ(PoseError(FanucWith("/END", std::string(kFanucPosition) + "/END"), "t.ls"),
            "t.ls:11: P[1] is declared twice (first at line 5)");
  // Two user frames in one data set.
  std::string two = FanucWith("/END", std::string(kFanucPosition) + "/END");
  two.replace(two.rfind("P[1]"), 4, "P[2]");
  two.replace(two.rfind("UF : 0"), 6, "UF : 1");
  two.replace(two.find("1:L P[1] 100mm/sec FINE ;"), 25,
              "1:L P[1] 100mm/sec FINE ;\n 2:L P[2] FINE ;");
  EXPECT_PRED2(BeginsWith, PoseError(two, "t.ls"),
               "t.ls:12: P[2] is in 'UF 1, UT 0' but P[1] (line 6) is in 'UF 0, UT 0'");
  PoseImportOptions metres;
  metres.units = "m";
  EXPECT_EQ(PoseError(FanucWith("", ""), "t.ls", metres),
            "t.ls: a FANUC TP listing's positions are in mm, not m");
  PoseImportOptions kuka;
  kuka.convention = PoseConvention::kKukaXyzabc;
  EXPECT_EQ(PoseError(FanucWith("", ""), "t.ls", kuka),
            "t.ls: a FANUC TP listing holds fanuc_xyzwpr poses, not kuka_xyzabc");
  EXPECT_PRED2(Contains, PoseError(std::string("\0\1\2", 3), "prog.tp"),
               "print it as an ASCII .ls");
}

// --------------------------------------------------------------------------------------- KUKA

TEST(ImportPosesTest, KukaDataList) {
  const PoseFile f = ParsePoseFile(Fixture("kuka_sphere.dat"));
  EXPECT_EQ(f.convention, PoseConvention::kKukaXyzabc);
  EXPECT_EQ(f.units, "mm");
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"XP1", "xp2", "P_TABLE", "F_SPHERE", "XPTS[1]", "XPTS[2]"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{15, 18, 21, 22, 24, 25}));
  EXPECT_FALSE(f.motion_order.has_value());  // A .dat has no motions: declaration order.
  EXPECT_EQ(f.declared[0].values, (std::vector<double>{1180.2, -10.5, 700.3, 12.0, -3.5, 178.2}));
  EXPECT_EQ(f.declared[0].config, "S 6, T 27");
  EXPECT_EQ(f.declared[0].frame, "BASE_NO 0, TOOL_NO 1");  // From FDAT FP1.
  // Fields in another order, lower case, no leading zeros, S as a binary literal.
  EXPECT_EQ(f.declared[1].values, (std::vector<double>{1200, 20, 650, -90, 0.25, -0.5}));
  EXPECT_EQ(f.declared[1].config, "S 'B110', T 2");
  EXPECT_EQ(f.declared[1].number, 2);
  EXPECT_EQ(f.declared[3].config, "");  // A FRAME has no S and T.
  EXPECT_EQ(f.declared[5].number, 2);
  // XPTS[2]: A 45 is Rz(45): x -> (c, c, 0).
  ExpectVectorNear(f.declared[5].transform.linear().col(0), {kHalfSqrt2, kHalfSqrt2, 0}, 1e-12);
  ExpectVectorNear(f.declared[5].transform.translation(), {4.5, 5.5, 6.5}, 1e-12);
  EXPECT_TRUE(AnyContains(f.warnings, "kuka_sphere.dat:20: XHOME is an E6AXIS"));
  // Issue 16: a lone .dat says its order is not the motion order; FDAT's TOOL_NO 1 is a tool.
  EXPECT_TRUE(AnyContains(f.warnings,
                          "kuka_sphere.dat: the poses are listed in declaration order, which need "
                          "not be the order the robot visited them; give the program's .src"));
  EXPECT_TRUE(AnyContains(f.warnings,
                          "kuka_sphere.dat: the poses are of the tool in 'BASE_NO 0, TOOL_NO 1', "
                          "not of the flange"));
}

TEST(ImportPosesTest, KukaErrors) {
  EXPECT_EQ(PoseError("DECL E6POS XP1={X 1,Y 2,Z 3,A 0,B 0}\n", "t.dat"),
            "t.dat:1: XP1: missing C (a E6POS needs numbers X, Y, Z, A, B, C)");
  EXPECT_EQ(PoseError("\n\nDECL POS P1={X 1,Y 2,Z 3,A 0,B .0.,C 0}\n", "t.dat"),
            "t.dat:3: P1 B: expected a number, got '.0.'");
  EXPECT_EQ(PoseError("DECL POS P1={X 1,Y 2,Z 3,A 0,B 0,C 0,X 5}\n", "t.dat"),
            "t.dat:1: P1: X is given twice");
  EXPECT_EQ(PoseError("DEFDAT X\nDECL INT I\nENDDAT\n", "t.dat"),
            "t.dat: no poses found in this KUKA data list");
}

// -------------------------------------------------------------------------------------- RAPID

TEST(ImportPosesTest, AbbRapidModule) {
  const PoseFile f = ParsePoseFile(Fixture("abb_sphere.mod"));
  EXPECT_EQ(f.convention, PoseConvention::kXyzQuatWxyz);
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"p10", "p20", "pApproach", "row{1}", "row{2}", "*line26"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{8, 9, 13, 16, 17, 26}));
  EXPECT_EQ(f.declared[0].values, (std::vector<double>{600, -200, 500, 0.707107, 0, 0.707107, 0}));
  EXPECT_EQ(f.declared[0].config, "[0,0,0,0]");
  EXPECT_EQ(f.declared[1].config, "[-1,0,-1,0]");  // Spans four lines, with a comment.
  EXPECT_EQ(f.declared[2].values, (std::vector<double>{0.5, -0.25, 1000, 0, 0, 1, 0}));
  // q = (0, 0, 1, 0), q1 the scalar: 180 degrees about y.
  ExpectVectorNear(f.declared[2].transform.linear().col(0), {-1, 0, 0}, 1e-12);
  ExpectVectorNear(f.declared[2].transform.linear().col(2), {0, 0, -1}, 1e-12);
  // q = (.5, .5, .5, .5): 120 degrees about (1, 1, 1): x -> y.
  ExpectVectorNear(f.declared[4].transform.linear().col(0), {0, 1, 0}, 1e-12);
  EXPECT_EQ(f.declared[4].number, 2);
  // MoveAbsJ (joints) and a commented MoveL are not poses; Offs(...) is skipped; an inline
  // target is one; the second MoveJ pApproach is a revisit.
  EXPECT_EQ(Names(f.Ordered()), (std::vector<std::string>{"pApproach", "p20", "p10", "*line26"}));
  EXPECT_EQ(f.declared[1].frame, "tool0, wobj0");
  EXPECT_TRUE(AnyContains(f.warnings, "abb_sphere.mod:24: MoveL moves to an expression"));
  EXPECT_TRUE(AnyContains(f.warnings, "abb_sphere.mod:27: pApproach is moved to again"));
  EXPECT_FALSE(AnyContains(f.warnings, "not of the flange"));
  EXPECT_TRUE(AnyContains(f.warnings,
                          "abb_sphere.mod: 2 of 6 declared positions are not used by any motion "
                          "and are left out: row{1}, row{2}"));
}

TEST(ImportPosesTest, AbbRapidErrors) {
  EXPECT_EQ(PoseError("MODULE M\n  CONST robtarget p1:=[[1,2,3],[0.9,0,0,0],[0,0,0,0],"
                      "[9E9,9E9,9E9,9E9,9E9,9E9]];\nENDMODULE\n",
                      "t.mod"),
            "t.mod:2: p1: quaternion norm 0.9000 differs from 1 by more than 0.001");
  EXPECT_EQ(PoseError("CONST robtarget p1:=[[1,2,3],[1,0,0,0],[0,0,0,0]];\n", "t.mod"),
            "t.mod:1: p1: expected a robtarget [[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],"
            "[eax_a,...]]");
  EXPECT_EQ(PoseError("CONST robtarget p1:=[[1,2,3],\n[1,0,0,0],[0,0,O,0],[9E9]];\n", "t.mod"),
            "t.mod:2: p1: expected a number, got 'O'");
  const std::string two_tools =
      "CONST robtarget p1:=[[1,2,300],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
      "CONST robtarget p2:=[[1,2,300],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
      "PROC main()\n  MoveL p1, v100, fine, tool0;\n  MoveL p2, v100, fine, tGripper;\nENDPROC\n";
  EXPECT_EQ(PoseError(two_tools, "t.mod"),
            "t.mod:2: p2 is in 'tGripper, wobj0' but p1 (line 1) is in 'tool0, wobj0'; all "
            "poses must share one user/base frame and one tool");
}

// ----------------------------------------------------------------------------------------- UR

TEST(ImportPosesTest, UniversalRobotsScript) {
  const PoseFile f = ParsePoseFile(Fixture("ur_sphere.script"));
  EXPECT_EQ(f.convention, PoseConvention::kXyzRotvec);
  EXPECT_EQ(f.units, "m");
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"Waypoint_1_p", "Waypoint_2_p", "Waypoint_3_p", "pose_1"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{5, 7, 8, 15}));
  EXPECT_EQ(f.declared[2].values, (std::vector<double>{0.42, -0.2, 0.3, 1.2, -1.2, 0.0}));
  // Metres to mm; rotation vector (0, pi, 0) is 180 degrees about y.
  ExpectVectorNear(f.declared[0].transform.translation(), {400, -200, 300}, 1e-9);
  ExpectVectorNear(f.declared[0].transform.linear().col(0), {-1, 0, 0}, 1e-9);
  EXPECT_EQ(Names(f.Ordered()),
            (std::vector<std::string>{"Waypoint_1_p", "Waypoint_3_p", "Waypoint_2_p", "pose_1"}));
  EXPECT_TRUE(AnyContains(f.warnings, "ur_sphere.script:3: p[...] inside set_tcp"));
  EXPECT_TRUE(AnyContains(f.warnings, "ur_sphere.script:13: a move to the expression"));
  EXPECT_TRUE(AnyContains(f.warnings, "ur_sphere.script:16: a move to joint positions"));
}

TEST(ImportPosesTest, UniversalRobotsPoseLines) {
  const PoseFile f = ParsePoseFile(Fixture("ur_poses.txt"));
  EXPECT_EQ(f.format, "Universal Robots script");
  EXPECT_EQ(Names(f.declared), (std::vector<std::string>{"pose_1", "pose_2", "pose_3"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(f.declared[1].values, (std::vector<double>{0.41, -0.2, 0.3, 0, 3.1415926535, 0}));
  EXPECT_EQ(f.declared[2].number, 3);
  EXPECT_EQ(PoseError("p[0.1, 0.2, 0.3, 0, 0]\n", "t.txt"),
            "t.txt:1: pose_1: expected p[x, y, z, rx, ry, rz] (6 numbers), got 5 numbers");
  PoseImportOptions mm;
  mm.units = "mm";
  EXPECT_EQ(PoseError("p[0.1, 0.2, 0.3, 0, 0, 0]\n", "t.txt", mm),
            "t.txt: a Universal Robots script's positions are in m, not mm");
}

// ---------------------------------------------------------------------------------------- CSV

TEST(ImportPosesTest, CsvColumnsInAnyOrderWithUnitsAndIds) {
  const PoseFile f = ParsePoseFile(Fixture("poses_kuka.csv"));
  EXPECT_EQ(f.convention, PoseConvention::kKukaXyzabc);
  EXPECT_EQ(f.units, "mm");
  EXPECT_FALSE(f.units_assumed);  // "x [mm]".
  EXPECT_EQ(Names(f.declared), (std::vector<std::string>{"XP7", "XP3"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{4, 5}));
  EXPECT_EQ(f.declared[0].values, (std::vector<double>{1200, 20, 650, -90, 0.25, -0.5}));
  EXPECT_EQ(f.declared[0].number, 7);
  EXPECT_TRUE(AnyContains(f.warnings, "ignored columns: timestamp"));
}

TEST(ImportPosesTest, CsvSemicolonsDecimalCommaQuotedNamesCrlf) {
  const PoseFile f = ParsePoseFile(Fixture("poses_quat_semicolon.csv"));
  EXPECT_EQ(f.convention, PoseConvention::kXyzQuatWxyz);  // q1..q4 is ABB's w x y z.
  EXPECT_TRUE(f.units_assumed);
  EXPECT_EQ(Names(f.declared), (std::vector<std::string>{"P 1", "P 2"}));
  EXPECT_EQ(f.declared[0].values,
            (std::vector<double>{600.5, -200, 500, 0.707107, 0, 0.707107, 0}));
}

TEST(ImportPosesTest, CsvRxRyRzNeedsTheConvention) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePoseFile(Fixture("poses_rotvec.csv")); }),
               "poses_rotvec.csv:1: columns x,y,z,rx,ry,rz are Universal Robots'");
  PoseImportOptions ur;
  ur.convention = PoseConvention::kXyzRotvec;
  const PoseFile f = ParsePoseFile(Fixture("poses_rotvec.csv"), ur);
  EXPECT_EQ(f.units, "m");  // UR's unit, assumed.
  EXPECT_TRUE(f.units_assumed);
  EXPECT_EQ(f.declared[1].values, (std::vector<double>{0.41, -0.2, 0.3, 1.2, -1.2, 0}));
  // As Staubli's degrees the unit would be assumed mm, and 0.4 mm is no robot pose.
  PoseImportOptions staubli;
  staubli.convention = PoseConvention::kStaubliXyzrxryrz;
  EXPECT_PRED2(Contains, ErrorOf([&] { ParsePoseFile(Fixture("poses_rotvec.csv"), staubli); }),
               "they look like metres (units mm were assumed)");
  staubli.units = "m";
  EXPECT_EQ(ParsePoseFile(Fixture("poses_rotvec.csv"), staubli).convention,
            PoseConvention::kStaubliXyzrxryrz);
  EXPECT_EQ(ParsePoseText("x,y,z,rx [deg],ry,rz\n1000,0,0,0,0,90\n", "t.csv").convention,
            PoseConvention::kStaubliXyzrxryrz);
}

TEST(ImportPosesTest, CsvUniversalRobotsRtdeLog) {
  const PoseFile f = ParsePoseFile(Fixture("ur_rtde.csv"));
  EXPECT_EQ(f.convention, PoseConvention::kXyzRotvec);
  EXPECT_EQ(f.units, "m");
  EXPECT_FALSE(f.units_assumed);
  EXPECT_EQ(f.declared[1].values, (std::vector<double>{0.41, -0.2, 0.3, 1.2, -1.2, 0}));
  EXPECT_TRUE(AnyContains(f.warnings, "using actual_TCP_pose"));
}

TEST(ImportPosesTest, CsvErrors) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePoseFile(Fixture("bad_number.csv")); }),
               "bad_number.csv:2: column z: expected a number, got '7OO.3'");
  EXPECT_EQ(PoseError("x,y,z,A,B,C\n1,2,3,4,5\n", "t.csv"),
            "t.csv:2: expected 6 fields (as the header), got 5");
  EXPECT_PRED2(BeginsWith, PoseError("u,v,w\n1,2,3\n", "t.csv"),
               "t.csv:1: header 'u,v,w' names no pose convention's columns");
  EXPECT_EQ(PoseError("1000,2,3,4,5,6\n", "t.csv"),
            "t.csv:1: no header naming the columns (e.g. id,x,y,z,A,B,C) and no convention given");
  EXPECT_EQ(PoseError("x,y,z,A,B,C,W,P,R\n", "t.csv"),
            "t.csv:1: header names the columns of both kuka_xyzabc and fanuc_xyzwpr; keep one set");
  PoseImportOptions kuka;
  kuka.convention = PoseConvention::kKukaXyzabc;
  EXPECT_EQ(ParsePoseText("# no header\n1000,2,3,4,5,6\n", "t.csv", kuka).declared[0].line, 2);
  EXPECT_EQ(PoseError("x,y,z,W,P,R\n1000,2,3,4,5,6\n", "t.csv", kuka),
            "t.csv:1: the header names fanuc_xyzwpr columns but the convention asked for is "
            "kuka_xyzabc");
}

TEST(ImportPosesTest, UnknownFormat) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePoseFile(Fixture("poses.unknown")); }),
               "poses.unknown: unknown pose file format '.unknown'");
  // Recognised by content when the extension says nothing.
  EXPECT_EQ(ParsePoseText(FanucWith("", ""), "prog.bak").format, "FANUC TP listing");
}

// ----------------------------------------------------------------------------------- profiles

TEST(ImportProfilesTest, OpenCvYamlMatrixWithNanAndCrlf) {
  const ImportedProfile p = ReadProfileFile(Fixture("profile_mat.yaml"));
  EXPECT_EQ(p.format, "OpenCV YAML node 'profile' (4x3 matrix)");
  EXPECT_EQ(p.columns, 3);
  EXPECT_EQ(p.skipped_points, 1);
  EXPECT_EQ(p.normal_axis, 0);  // x is 0 throughout.
  const auto points = ProfileInPlane(p, {1, 2});
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0], Eigen::Vector2d(1.5, 200));
  EXPECT_EQ(points[1], Eigen::Vector2d(2.5, 201));
  EXPECT_EQ(points[2], Eigen::Vector2d(-3, 202.5));
}

TEST(ImportProfilesTest, OpenCvSequencesAndXml) {
  const ImportedProfile seq = ReadProfileFile(Fixture("profile_seq.yml"));
  EXPECT_EQ(seq.format, "OpenCV YAML node 'scan_line' (sequence of 3 points)");
  EXPECT_EQ(seq.normal_axis, 1);  // y.
  EXPECT_EQ(seq.skipped_points, 1);
  const auto xz = ProfileInPlane(seq, {0, 2});
  ASSERT_EQ(xz.size(), 2u);
  EXPECT_EQ(xz[1], Eigen::Vector2d(3, 301));
  const ImportedProfile xml = ReadProfileFile(Fixture("profile.xml"));
  EXPECT_EQ(xml.format, "OpenCV XML node 'profile' (2x3 matrix)");
  EXPECT_EQ(ProfileInPlane(xml, {1, 2})[1], Eigen::Vector2d(11.5, 251));
  const ImportedProfile flat = ReadProfileFile(Fixture("profile_flat.yaml"));
  EXPECT_EQ(ProfileInPlane(flat, {1, 2})[1], Eigen::Vector2d(3, 4));
  ProfileReadOptions key;
  key.key = "nope";
  EXPECT_EQ(ErrorOf([&] { ReadProfileFile(Fixture("profile_seq.yml"), key); }),
            Fixture("profile_seq.yml").string() + ": no node 'nope' (nodes: exposure, scan_line)");
}

// A compressed FileStorage profile is refused by name, before anything is decompressed: its
// size limit would only see the compressed bytes (a gzip bomb) and the parser checks none of it.
TEST(ImportProfilesTest, CompressedProfilesAreRefused) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "spherecal_gz_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path gz = dir / "profile.yml.gz";
  std::ofstream(gz, std::ios::binary) << std::string("\x1f\x8b\x08\x00", 4) << "anything";
  EXPECT_EQ(ErrorOf([&] { ReadProfileFile(gz); }),
            gz.string() +
                ": compressed (.gz) profiles are not read, because the checks of size, nesting "
                "and structure cannot see inside them; decompress first (gunzip -k)");
  std::filesystem::remove_all(dir);
}

// Issue 20 #10: units in a profile CSV header are honoured; mixed ones are refused.
TEST(ImportProfilesTest, CsvHeaderUnitsAreHonouredAndMixedOnesRefused) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("spherecal_units_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const ImportedProfile m = ReadProfileFile(write("m.csv", "y [m],z [m]\n0.01,0.25\n-0.02,0.26\n"));
  ASSERT_EQ(m.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(m.rows[0][0], 10.0);
  EXPECT_DOUBLE_EQ(m.rows[0][1], 250.0);
  EXPECT_NE(m.format.find("m from the header"), std::string::npos) << m.format;
  const ImportedProfile mm = ReadProfileFile(write("mm.csv", "y_mm,z_mm\n10,250\n"));
  EXPECT_DOUBLE_EQ(mm.rows[0][1], 250.0);
  const std::string mixed =
      ErrorOf([&] { ReadProfileFile(write("mixed.csv", "y [m],z [mm]\n1,2\n")); });
  EXPECT_NE(mixed.find("mixed.csv:1: the header's units disagree (m and mm)"), std::string::npos)
      << mixed;
  const std::string some = ErrorOf([&] { ReadProfileFile(write("some.csv", "y [m],z\n1,2\n")); });
  EXPECT_NE(some.find("for some columns only"), std::string::npos) << some;
  const std::string feet =
      ErrorOf([&] { ReadProfileFile(write("ft.csv", "y [ft],z [ft]\n1,2\n")); });
  EXPECT_NE(feet.find("unit 'ft' is not mm or m"), std::string::npos) << feet;
  std::filesystem::remove_all(dir);
}

TEST(ImportProfilesTest, CsvTwoAndThreeColumns) {
  const ImportedProfile two = ReadProfileFile(Fixture("profile_2col.csv"));
  EXPECT_EQ(two.columns, 2);
  EXPECT_EQ(two.normal_axis, 0);  // Header "y , z".
  EXPECT_EQ(two.skipped_points, 2);
  EXPECT_EQ(ProfileInPlane(two, {1, 2}),
            (std::vector<Eigen::Vector2d>{Eigen::Vector2d(1.5, 200), Eigen::Vector2d(-0.5, 200)}));
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ProfileInPlane(two, {0, 2});
               }),
               "the columns are y,z, which do not include the profile axes x,z");
  const ImportedProfile three = ReadProfileFile(Fixture("profile_3col_noheader.csv"));
  EXPECT_EQ(three.normal_axis, 0);
  EXPECT_EQ(three.skipped_points, 1);
  std::vector<std::string> warnings;
  EXPECT_EQ(ChooseProfileAxes({three}, std::nullopt, &warnings), (std::array<int, 2>{1, 2}));
  EXPECT_TRUE(AnyContains(warnings, "the laser plane is at x = 12.5 mm, not 0"));
  ProfileReadOptions metres;
  metres.length_to_mm = 1000;
  EXPECT_EQ(ProfileInPlane(ReadProfileFile(Fixture("profile_2col.csv"), metres), {1, 2})[0],
            Eigen::Vector2d(1500, 200000));
  EXPECT_EQ(ErrorOf([] { ReadProfileFile(Fixture("profile_bad.csv")); }),
            Fixture("profile_bad.csv").string() +
                ":3: column 2: expected a number, empty or nan, got 'abc'");
}

class ImportFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spherecal_import_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(ImportFilesTest, ChooseProfileAxes) {
  const ImportedProfile x = ReadProfileFile(Write("a.csv", "x,y,z\n0,1,2\n0,2,3\n"));
  const ImportedProfile y = ReadProfileFile(Write("b.csv", "x,y,z\n1,0,2\n2,0,3\n"));
  const ImportedProfile none = ReadProfileFile(Write("c.csv", "x,y,z\n1,0,2\n2,1,3\n"));
  const ImportedProfile one = ReadProfileFile(Write("d.csv", "x,y,z\n1,0,2\n"));
  std::vector<std::string> warnings;
  EXPECT_EQ(ChooseProfileAxes({x, one}, std::nullopt, &warnings), (std::array<int, 2>{1, 2}));
  EXPECT_EQ(ChooseProfileAxes({y}, std::nullopt, &warnings), (std::array<int, 2>{0, 2}));
  EXPECT_EQ(ErrorOf([&] {
              ChooseProfileAxes({x, y}, std::nullopt, &warnings);
            }),
            (dir_ / "b.csv").string() +
                ": the laser-plane normal (the constant column) is y, but x"
                " in " +
                (dir_ / "a.csv").string() + "; profiles must share their axes");
  EXPECT_PRED2(Contains, ErrorOf([&] { ChooseProfileAxes({none}, std::nullopt, &warnings); }),
               "c.csv: cannot tell the laser-plane normal: no column is constant");
  EXPECT_PRED2(Contains, ErrorOf([&] { ChooseProfileAxes({one}, std::nullopt, &warnings); }),
               "columns x and y and z are all constant");
  warnings.clear();
  EXPECT_EQ(ChooseProfileAxes({none}, std::array<int, 2>{2, 0}, &warnings),
            (std::array<int, 2>{2, 0}));
  EXPECT_TRUE(AnyContains(warnings, "the y column (dropped as the laser-plane normal) is not"));
  EXPECT_EQ(ProfileInPlane(none, {2, 0})[1], Eigen::Vector2d(3, 2));
}

TEST_F(ImportFilesTest, FileStorageErrorsNameFileAndLine) {
  const fs::path bad = Write("bad.yaml", "%YAML:1.0\nprofile: [ 1, 2,\n   3 ]\n  x: : ]\n");
  EXPECT_PRED2(BeginsWith, ErrorOf([&] { ReadProfileFile(bad); }), bad.string() + ":");
  const fs::path shape =
      Write("shape.yaml",
            "%YAML:1.0\nprofile: !!opencv-matrix\n  rows: 4\n  cols: 4\n"
            "  dt: d\n  data: [1, 2, 3, 4, 5, 6, 7, 8, 1, 2, 3, 4, 5, 6, 7, 8]\n");
  EXPECT_EQ(ErrorOf([&] { ReadProfileFile(shape); }),
            shape.string() + ": node 'profile': a 4x4 matrix; expected Nx3 (x, y, z) or Nx2");
  const fs::path odd = Write("odd.yaml", "%YAML:1.0\npoints: [1, 2, 3, 4]\n");
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(odd); }), "not a multiple of 3");
  const fs::path two = Write("two.yaml", "%YAML:1.0\na: [1, 2, 3]\nb: [1, 2, 3]\n");
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(two); }),
               "several nodes could hold the profile (nodes: a, b)");
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(Write("p.bmp", "BM")); }),
               "p.bmp: unknown profile format '.bmp'");
}

TEST_F(ImportFilesTest, ListProfileFilesInNaturalOrder) {
  for (const char* name : {"scan_10.yaml", "scan_2.yaml", "scan_1.yaml", ".hidden.yaml"}) {
    Write(name, "%YAML:1.0\n");
  }
  Write("notes.md", "x");
  const std::vector<fs::path> expected = {dir_ / "scan_1.yaml", dir_ / "scan_2.yaml",
                                          dir_ / "scan_10.yaml"};
  EXPECT_EQ(ListProfileFiles({dir_.string()}), expected);
  EXPECT_EQ(ListProfileFiles({(dir_ / "scan_*.yaml").string()}), expected);
  // As a shell expands a glob: in byte order; sorted again.
  EXPECT_EQ(ListProfileFiles({expected[0].string(), expected[2].string(), expected[1].string()}),
            expected);
  EXPECT_PRED2(Contains, ErrorOf([&] { ListProfileFiles({(dir_ / "x_*.csv").string()}); }),
               "x_*.csv: no file matches");
  EXPECT_PRED2(Contains, ErrorOf([&] { ListProfileFiles({(dir_ / "missing.yaml").string()}); }),
               "missing.yaml: not found");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ListProfileFiles({expected[0].string(), dir_.string()});
               }),
               "scan_1.yaml: given twice");
}

// Found by the profile_filestorage fuzz target (tests/fuzz/regressions/profile_filestorage/):
// OpenCV allocated rows x cols before checking the data (a non-number rows reads as INT_MAX), a
// negative rows made it copy `sizes` into a fixed array of 32, and keys() threw a cv::Exception
// on a top level that is not a map. Each is now an InputError naming the file.
TEST_F(ImportFilesTest, FileStorageMatrixHeaderCheckedBeforeOpenCvAllocates) {
  const std::string head = "%YAML:1.0\n---\nprofile: !!opencv-matrix\n";
  EXPECT_PRED2(
      Contains, ErrorOf([&] {
        ReadProfileFile(Write("rows-text.yaml", head + "   rows: <x>1\n   cols: 3\n" +
                                                    "   dt: d\n   data: [ 0., 1., 2. ]\n"));
      }),
      "rows-text.yaml: node 'profile': rows and cols must be non-negative integers");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("rows-huge.yaml", head + "   rows: 2000000000\n" +
                                                             "   cols: 3\n   dt: d\n" +
                                                             "   data: [ 0., 1., 2. ]\n"));
               }),
               "needs 6000000000 values; data has 3");
  std::string sizes = "   sizes: [ 1";
  for (int i = 0; i < 40; ++i) sizes += ", 1";
  EXPECT_PRED2(
      Contains, ErrorOf([&] {
        ReadProfileFile(Write("rows-negative.yaml", head + "   rows: -1\n   cols: 3\n" + sizes +
                                                        " ]\n   dt: d\n" + "   data: [ 0. ]\n"));
      }),
      "rows and cols must be non-negative integers");
  EXPECT_PRED2(
      Contains, ErrorOf([&] {
        ReadProfileFile(Write("dt.yaml", head + "   rows: 1\n   cols: 1\n" +
                                             "   dt: \"5d\"\n   data: [ 1, 2, 3, 4, 5 ]\n"));
      }),
      "dt '5d': expected a matrix element type such as d, f or 3d");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("seq.yaml", "%YAML:1.0\n- [ 1., 2., 3. ]\n"));
               }),
               "seq.yaml:2: expected a map of named nodes at the top level");
  // The checks keep what OpenCV writes readable: 3 channels, and a 3xN matrix (transposed).
  const ImportedProfile channels =
      ReadProfileFile(Write("ok.yaml", head + "   rows: 1\n   cols: 2\n   dt: \"3d\"\n" +
                                           "   data: [ 0., 1., 200., 0., 2., 201. ]\n"));
  EXPECT_EQ(channels.rows.size(), 2u);
  const ImportedProfile wide = ReadProfileFile(
      Write("wide.yaml", head + "   rows: 3\n   cols: 4\n   dt: f\n" +
                             "   data: [ 0, 0, 0, 0, 1, 2, 3, 4, 200, 201, 202, 203 ]\n"));
  EXPECT_EQ(wide.rows.size(), 4u);
}

// Found by the profile_filestorage fuzz target: OpenCV's YAML parser looped forever (and kept
// allocating) on a document whose top level starts indented, as in " -a-\n-\n".
TEST_F(ImportFilesTest, YamlIndentedTopLevelIsAnErrorNotAHang) {
  EXPECT_PRED2(Contains,
               ErrorOf([&] { ReadProfileFile(Write("hang.yaml", "%YAML:1.0\n -a-\n-\n")); }),
               "hang.yaml:2: the top level of a YAML document must start in column 1, not 2");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("same-line.yaml", "%YAML:1.0\n--- profile: [ 1, 2, 3 ]\n"));
               }),
               "same-line.yaml:2: content after '---' on the same line");
  // Comments, blank lines and the directive may be indented or anywhere.
  const ImportedProfile ok = ReadProfileFile(
      Write("ok.yaml", "%YAML:1.0\n  # comment\n\n---   # start\npoints: [ 0, 1, 2 ]\n"));
  EXPECT_EQ(ok.rows.size(), 1u);
}

// Found by the profile_filestorage fuzz target: for an empty key OpenCV's YAML parser read
// before its line buffer and threw std::length_error, which escaped ReadProfileFile.
TEST_F(ImportFilesTest, YamlEmptyKeyIsAnInputError) {
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("key.yaml", "%YAML:1.0\na:\n   b: 1\n   :c\n"));
               }),
               "key.yaml:4: an empty key (':' at column 4)");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("flow.yaml", "%YAML:1.0\nprofile: { a: 1,  : 2 }\n"));
               }),
               "flow.yaml: not a readable OpenCV FileStorage file");
}

// Found by the profile_filestorage fuzz target: OpenCV's XML parser dereferenced a null pointer
// (SIGSEGV) when the text ended after an attribute's '=', as in "<?xml versio2n=", also when a
// CR ended what it reads of that line.
TEST_F(ImportFilesTest, XmlAttributeWithoutQuotedValueIsAnInputError) {
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(Write("end.xml", "<?xml versio2n=")); }),
               "end.xml:1: attribute 'versio2n': expected a quoted value after '=' on the same "
               "line, e.g. versio2n=\"...\"");
  const std::string head = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(Write("tag.xml", head + "<a b= \t\n\n")); }),
               "tag.xml:3: attribute 'b': expected a quoted value after '='");
  // After a CR OpenCV reads nothing more of the line: refused as such (CheckLineEnds).
  EXPECT_PRED2(Contains,
               ErrorOf([&] { ReadProfileFile(Write("cr.xml", head + "<a b=\r\"1\">1</a>\n")); }),
               "cr.xml:3: a carriage return (CR) inside a line");
  // Quoted values may hold '=' and '>', and may follow "= " or a space before '='.
  const ImportedProfile ok = ReadProfileFile(
      Write("ok.xml", head + "<note x = 'a=>b'>1</note>\n<profile type_id=\"opencv-matrix\">\n"
                             "<rows>1</rows><cols>3</cols><dt>d</dt><data>1 2 3</data></profile>\n"
                             "</opencv_storage>\n"));
  EXPECT_EQ(ok.rows.size(), 1u);
}

// OpenCV's base64 reader spun forever on a header of zero bytes, in every format (found by
// hand, reading OpenCV's parsers after the XML finding above): base64 nodes are refused.
TEST_F(ImportFilesTest, Base64NodesAreRefusedNotAHang) {
  const std::string zeros(48, 'A');
  EXPECT_PRED2(
      Contains, ErrorOf([&] {
        ReadProfileFile(Write("b.json", "{\n  \"profile\": \"$base64$" + zeros + "\"\n}\n"));
      }),
      "b.json:2: base64-encoded data (written with cv::FileStorage::BASE64) is not read");
  EXPECT_PRED2(
      Contains, ErrorOf([&] {
        ReadProfileFile(Write("b.yaml", "%YAML:1.0\n---\nprofile: !!binary |\n  " + zeros + "\n"));
      }),
      "b.yaml:3: base64-encoded data");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("b.xml",
                                       "<?xml version=\"1.0\"?>\n<opencv_storage>\n"
                                       "<profile type_id='binary'>" +
                                           zeros + "</profile>\n</opencv_storage>\n"));
               }),
               "b.xml:3: base64-encoded data");
}

// Found by reading OpenCV's parsers (a review of the checks above): what follows a CR on its line
// is never parsed by OpenCV but was read by the checks, so a "<!--" or a quote after a CR hid
// the crash above from them; YAML reads "!^binary" and "!<tag:yaml.org,2002:binary>" as
// "!!binary"; and a "/* */" comment holding ",'" hid JSON's brackets from the nesting count
// (OpenCV then overflowed its stack).
TEST_F(ImportFilesTest, WhatOpenCvParsesIsWhatIsChecked) {
  const std::string head = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  EXPECT_PRED2(Contains,
               ErrorOf([&] { ReadProfileFile(Write("cr.xml", head + "<a>1</a>\r<!--\n<a b=")); }),
               "cr.xml:3: a carriage return (CR) inside a line; expected LF or CRLF line ends");
  // CRLF, and a CR at the very end, are line ends.
  EXPECT_EQ(ReadProfileFile(Write("crlf.xml",
                                  "<?xml version=\"1.0\"?>\r\n<opencv_storage>\r\n"
                                  "<p>1 2 3</p>\r\n</opencv_storage>\r"))
                .rows.size(),
            1u);
  for (const char* tag : {"!^binary", "!<tag:yaml.org,2002:binary>", "!!binary"}) {
    EXPECT_PRED2(Contains, ErrorOf([&] {
                   ReadProfileFile(Write("tag.yaml", "%YAML:1.0\n---\na: 1\nprofile: " +
                                                         std::string(tag) + " |\n  AAAA\n"));
                 }),
                 "tag.yaml:4: base64-encoded data")
        << tag;
  }
  const std::string deep = "{\"a\": /*,'*/ " + std::string(200000, '[') + "'\n";
  EXPECT_PRED2(Contains, ErrorOf([&] { ReadProfileFile(Write("deep.json", deep)); }),
               "deep.json:1: nesting deeper than 64 levels");
  // Brackets in strings and comments are not counted; a '[' after a comment is.
  const ImportedProfile ok =
      ReadProfileFile(Write("ok.json",
                            "{ // [[[ {\n  \"note\": \"[[[\\\"[[\", /* [[[[\n ]]] */\n"
                            "  \"profile\": [ [1, 2, 3], [4, 5, 6] ]\n}\n"));
  EXPECT_EQ(ok.rows.size(), 2u);
  ProfileReadOptions two;
  two.max_nesting = 2;
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("three.json", "{ /* ]] */ \"p\": [ [1, 2, 3] ] }\n"), two);
               }),
               "three.json:1: nesting deeper than 2 levels");
}

// Found by the pose_fanuc fuzz target: a motion to P[699999999999999999] converted the number to
// int (undefined behaviour), and P[2.5] was taken as P[2].
TEST(ImportPosesTest, FanucMotionPositionNumberMustBeWhole) {
  EXPECT_EQ(PoseError(FanucWith("L P[1]", "L P[699999999999999999]"), "t.ls"),
            "t.ls:3: P[699999999999999999]: expected a whole position number");
  EXPECT_EQ(PoseError(FanucWith("L P[1]", "L P[1.5]"), "t.ls"),
            "t.ls:3: P[1.5]: expected a whole position number");
  EXPECT_EQ(ParsePoseText(FanucWith("L P[1]", "L P[1.0]"), "t.ls").motion_order->size(), 1u);
}

// Found by the profile_filestorage fuzz target: OpenCV's YAML parser spun forever on a second
// document starting with '-' (after "  %YAML:1.0", which inside a document is a key).
TEST_F(ImportFilesTest, YamlOneDocumentOnly) {
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("two.yaml", "%YAML:1.0\n---\n  %YAML:1.0\n---\n-v-7.9\n"));
               }),
               "two.yaml:3: the top level of a YAML document must start in column 1, not 3");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("second.yaml", "%YAML:1.0\na: [ 0, 1, 2 ]\n...\n-x\n"));
               }),
               "second.yaml:4: a second YAML document");
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("flow.yaml", "%YAML:1.0\n---\n[ 0, 1, 2 ]\nab\n"));
               }),
               "flow.yaml:3: expected a map of named nodes at the top level");
  // A CR ends what OpenCV parses of a line: "line:" after "---\r" would never be read.
  EXPECT_PRED2(Contains, ErrorOf([&] {
                 ReadProfileFile(Write("cr.yaml", "%YAML:1.0\n---\rline:\n   - [ 1, 2, 3 ]\n"));
               }),
               "cr.yaml:2: a carriage return (CR) inside a line; expected LF or CRLF line ends");
  const ImportedProfile ok = ReadProfileFile(
      Write("ok.yaml", "%YAML:1.0\r\n---\r\npoints: [ 0, 1, 2 ]\r\n...\r\n# end\r\n"));
  EXPECT_EQ(ok.rows.size(), 1u);
}

// ------------------------------------------------------------------ issue 16: robot programs

// A program text, one string a line: line N is lines[N - 1].
std::string Program(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

// A RAPID robtarget at x, y, z with the identity orientation.
std::string Robtarget(const std::string& xyz) {
  return "[[" + xyz + "],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]";
}

std::vector<double> Xs(const std::vector<ImportedPose>& poses) {
  std::vector<double> xs;
  for (const ImportedPose& p : poses) xs.push_back(p.values.at(0));
  return xs;
}

// Issue 16 #1: a MoveC's two inline targets got the same name ("*line81 is declared twice").
TEST(ImportPosesTest, AbbMoveCWithTwoInlineTargets) {
  const PoseFile f =
      ParsePoseText(Program({"MODULE M", "  CONST robtarget p1:=" + Robtarget("600,0,500") + ";",
                             "  PROC main()", "    MoveJ p1, v100, fine, tool0;",
                             "    MoveC " + Robtarget("610,10,500") + ", " +
                                 Robtarget("620,0,500") + ", v100, fine, tool0;",
                             "    MoveC " + Robtarget("630,10,500") + ",",
                             "          " + Robtarget("640,0,500") + ", v100, z10, tool0;",
                             "  ENDPROC", "ENDMODULE"}),
                    "t.mod");
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"p1", "*line5", "*line5b", "*line6", "*line7"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{2, 5, 5, 6, 7}));
  EXPECT_EQ(Names(f.Ordered()), Names(f.declared));
  EXPECT_EQ(Xs(f.Ordered()), (std::vector<double>{600, 610, 620, 630, 640}));
  EXPECT_EQ(f.declared[2].frame, "tool0, wobj0");
  EXPECT_TRUE(f.warnings.empty()) << f.warnings[0];
}

// Issue 16 #2: arc welding and the other instructions that take a robtarget were not read.
TEST(ImportPosesTest, AbbEveryInstructionThatTakesARobtarget) {
  std::vector<std::string> lines = {"%%%", "  VERSION:1", "  LANGUAGE:ENGLISH", "%%%",
                                    "MODULE Weld"};
  int x = 600;
  for (const char* name : {"pA", "pB", "pC", "pD", "pE", "pF", "pG", "pH", "pI", "pJ"}) {
    lines.push_back("  CONST robtarget " + std::string(name) +
                    ":=" + Robtarget(std::to_string(x) + ",0,500") + ";");  // Lines 6 to 15.
    x += 10;
  }
  for (const std::string& l : std::vector<std::string>{
           "  PERS robtarget sp:=" + Robtarget("1,2,3") + ";",  // 16: SearchL's output.
           "  VAR robtarget pTmp;",
           "  PROC main()",
           "    ArcLStart pA, v100, seam1, weld1, fine, tool0;",  // 19
           "    ArcL pB, v100, seam1, weld1\\Weave:=weave1, z1, tool0;",
           "    ArcC pC, pD, v100, seam1, weld1, z1, tool0;",
           "    ArcLEnd pE, v100, seam1, weld1, fine, tool0;",
           "    MoveLDO pF, v100, fine, tool0, do1, 1;",
           "    TriggL pG, v100, gunon, fine, tool0;",
           "    SearchL \\Stop, di1, sp, pH, v100, tool0;",  // 25
           "    IF di1 = 1 MoveLSync pI, v100, z10, tool0, \"proc1\";",
           "    MyWeldMove pJ, v100;",
           "    pTmp := Offs(pA, 0, 0, 10);",  // 28
           "    MyWeldMove pTmp, v100;",
           "    ArcL Offs(pB, 0, 0, 5), v100, seam1, weld1, z1, tool0;",
           "    MyProbe 5, 7, pA;",
           "    PDispOn \\ExeP:=pB, pC, tool0;",  // 32
           "    IF reg1 > 2 THEN",
           "      MoveJ pA, v100, fine, tool0;",
           "    ENDIF",
           "  ENDPROC",
           "ENDMODULE"}) {
    lines.push_back(l);
  }
  const PoseFile f = ParsePoseText(Program(lines), "t.mod");
  EXPECT_EQ(f.declared.size(), 11u);
  EXPECT_EQ(Names(f.Ordered()),
            (std::vector<std::string>{"pA", "pB", "pC", "pD", "pE", "pF", "pG", "pH", "pI", "pJ"}));
  EXPECT_EQ(f.declared[0].frame, "tool0, wobj0");  // ArcLStart: the last argument is the tool.
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                "t.mod:25: SearchL is a search: the robot stops where the signal changes (stored "
                "in sp), not necessarily at pH, which is listed",
                "t.mod:28: pTmp is assigned here: moves to it after this need not go to its "
                "declared value",
                "t.mod:30: ArcL moves to an expression 'Offs(pB,0,0,5)', not to a declared "
                "robtarget; skipped",
                "t.mod:31: MyProbe names the robtarget pA in 'pA', which is not read as a target; "
                "skipped",
                "t.mod:32: PDispOn sets a program displacement: the moves after it do not go to "
                "their robtargets' declared values",
                "t.mod:29: pTmp is moved to but is a robtarget without a value in this file (a "
                "parameter, or set at run time) (t.mod:17); skipped",
                "t.mod:34: pA is moved to again (first at line 19); it is listed once",
                "t.mod: 1 of 11 declared positions are not used by any motion and are left out: "
                "sp"}));
}

// Issue 16 #3: a computed p[...] in a variable stopped the import; default arguments and zero
// placeholders were listed.
TEST(ImportPosesTest, UniversalRobotsComputedDefaultAndZeroPosesAreSkipped) {
  const PoseFile f = ParsePoseText(
      Program({"def prog():", "  def approach(pose = p[0, 0, 0, 0, 0, 0], speed = 0.1):",
               "    movel(pose, a=1.2, v=speed)", "  end", "  frame = get_actual_tcp_pose()",
               "  p_tcp = p[frame[0], frame[1], 0.3, 0, 3.14159, 0]",
               "  p_up = p[0.1 * 4, -0.2, 0.3, 0, 3.14159, 0]", "  zero_p = p[0, 0, 0, 0, 0, 0]",
               "  Waypoint_1_p = p[0.4, -0.2, 0.3, 0, 3.14159, 0]",
               "  movel(Waypoint_1_p, a=1.2, v=0.25)", "  movel(p_tcp, a=1.2, v=0.25)",
               "  movel(zero_p, a=1.2, v=0.25)", "  movel(p[0, 0, 0, 0, 0, 0], a=1.2, v=0.25)",
               "end"}),
      "t.script");
  EXPECT_EQ(Names(f.declared), std::vector<std::string>{"Waypoint_1_p"});
  EXPECT_EQ(Names(f.Ordered()), std::vector<std::string>{"Waypoint_1_p"});
  EXPECT_EQ(
      f.warnings,
      (std::vector<std::string>{
          "t.script:2: p[...] as a default argument of def approach(...) is not a robot "
          "pose; ignored",
          "t.script:6: p_tcp = p[...] is computed at run time "
          "('p[frame[0],frame[1],0.3,0,3.14159,0]'), not a literal pose; skipped",
          "t.script:7: p_up = p[...] is computed at run time ('p[0.1*4,-0.2,0.3,0,3.14159,0]'), "
          "not a literal pose; skipped",
          "t.script:8: zero_p = p[...] is all zero, a placeholder, not a pose; skipped",
          "t.script:13: p[...] is all zero, a placeholder, not a pose; skipped",
          "t.script:3: pose is moved to but not declared in this file; skipped",
          "t.script:11: p_tcp is moved to but is computed at run time (t.script:6); skipped",
          "t.script:12: zero_p is moved to but is an all-zero placeholder (t.script:8); "
          "skipped"}));
  // Metres that look like millimetres are still said of a script (no robot reaches 50 m).
  EXPECT_EQ(ParsePoseText("p[400, -200, 300, 0, 3.14, 0]\n", "t.txt").warnings,
            std::vector<std::string>{"t.txt: translations are at most 400 m: they look like "
                                     "millimetres"});
  // A malformed literal is still an error, not a computed one.
  EXPECT_EQ(PoseError("x = p[nan, 0, 0, 0, 0, 0]\n", "t.script"),
            "t.script:1: x: expected a number, got 'nan'");
  EXPECT_EQ(PoseError("x = p[0.1, 0.2\ny = 1\n", "t.script"),
            "t.script:2: x: expected ']', got 'y'");
}

// Issue 17 #3: the pose-format registry. Every format has a name and extensions of its own, and a
// file with one of them is read as that format (a claimed extension too, when the content says so).
TEST(ImportPosesTest, RegistryPicksEachFormatByItsExtension) {
  const std::map<std::string, std::string> examples = {
      {"FANUC TP listing", FanucWith("", "")},
      {"KUKA data list", "DECL E6POS XP1={X 1000,Y 0,Z 600,A 0,B 90,C 0}\n"},
      {"KUKA program", "PTP {X 1100, Y 10, Z 600, A 0, B 90, C 0}\n"},
      {"ABB RAPID module",
       "CONST robtarget p1:=[[600,0,500],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"},
      {"Universal Robots script", "p1 = p[0.4, -0.2, 0.3, 0, 3.14, 0]\n"},
      {"CSV table", "x,y,z,A,B,C\n1000,0,600,0,90,0\n"},
  };
  std::set<std::string> names, extensions;
  for (const pose_import::PoseFormat& f : pose_import::PoseFormats()) {
    ASSERT_NE(f.name, nullptr);
    ASSERT_NE(std::string(f.name), "");
    EXPECT_TRUE(names.insert(f.name).second) << f.name << " is registered twice";
    EXPECT_FALSE(f.extensions.empty()) << f.name;
    EXPECT_NE(f.parse, nullptr) << f.name;
    ASSERT_TRUE(examples.count(f.name)) << f.name << ": add an example file here";
    for (const std::string& ext : f.extensions) {
      EXPECT_TRUE(extensions.insert(ext).second) << ext << " is also another format's";
      EXPECT_TRUE(ext.size() > 1 && ext[0] == '.' && import_text::Lower(ext) == ext) << ext;
      EXPECT_EQ(ParsePoseText(examples.at(f.name), "t" + ext).format, f.name) << ext;
    }
    for (const std::string& ext : f.claimed_extensions) {
      EXPECT_EQ(ParsePoseText(examples.at(f.name), "t" + ext).format, f.name) << ext;
    }
  }
  EXPECT_EQ(names.size(), examples.size());
}

// A FANUC position, with `extra` fields after R (",\n\tE1 = ... mm"): 6 lines, or more.
std::string FanucPosition(int n, const std::string& x, const std::string& extra = "",
                          const std::string& config_key = "CONFIG") {
  return "P[" + std::to_string(n) + "]{\n   GP1:\n\tUF : 0, UT : 0,\t\t" + config_key +
         " : 'N U T, 0, 0, 0',\n\tX = " + x +
         " mm,\tY = 0 mm,\tZ = 700 mm,\n\tW = 180 deg,\tP = 0 deg,\tR = 0 deg" + extra + "\n};\n";
}

// Issue 16 #4: an integrated rail (E1) was ignored without a word.
TEST(ImportPosesTest, FanucExtendedAxisIsWarnedWithItsRange) {
  const std::string head =
      "/PROG RAIL\n/MN\n   1:L P[1] 100mm/sec FINE ;\n   2:L P[2] 100mm/sec FINE ;\n"
      "   3:L P[3] 100mm/sec FINE ;\n/POS\n";  // P[1] at line 7.
  const PoseFile f = ParsePoseText(head + FanucPosition(1, "1000", ",\n\tE1 = 172.000 mm") +
                                       FanucPosition(2, "1010", ",\n\tE1 = 9039.000 mm") +
                                       FanucPosition(3, "1020", ",\n\tE1 = 4000 mm") + "/END\n",
                                   "rail.ls");
  EXPECT_EQ(f.declared.size(), 3u);
  EXPECT_EQ(f.warnings, std::vector<std::string>{
                            "rail.ls:7: P[1] to P[3] carry an extended axis E1 from 172 to 9039 "
                            "mm; the poses are of the arm only unless the rail is integrated into "
                            "the world frame"});
  // An axis at zero throughout says nothing.
  const PoseFile zero = ParsePoseText(head + FanucPosition(1, "1000", ",\n\tE1 = 0 mm") +
                                          FanucPosition(2, "1010", ",\n\tE1 = 0 mm") +
                                          FanucPosition(3, "1020", ",\n\tE1 = 0.000 mm") + "/END\n",
                                      "rail.ls");
  EXPECT_TRUE(zero.warnings.empty()) << zero.warnings[0];
}

// Issue 16 #4, the same for KUKA's E1..E6 and ABB's eax_a..eax_f (9E9: not in use).
TEST(ImportPosesTest, KukaAndAbbExtendedAxesAreWarned) {
  const PoseFile kuka = ParsePoseText(
      "DECL E6POS XP1={X 1000,Y 0,Z 600,A 0,B 90,C 0,E1 172.0,E2 0.0}\n"
      "DECL E6POS XP2={X 1010,Y 0,Z 600,A 0,B 90,C 0,E1 9039.0,E2 0.0}\n",
      "t.dat");
  EXPECT_TRUE(AnyContains(kuka.warnings,
                          "t.dat:1: XP1 to XP2 carry an extended axis E1 from 172 to 9039; the "
                          "poses are of the arm only unless the extended axis is integrated into "
                          "the world frame"));
  EXPECT_FALSE(AnyContains(kuka.warnings, "axis E2"));
  const PoseFile abb = ParsePoseText(
      "CONST robtarget p1:=[[600,0,500],[1,0,0,0],[0,0,0,0],[1500,9E9,9E9,9E9,9E9,9E9]];\n"
      "CONST robtarget p2:=[[610,0,500],[1,0,0,0],[0,0,0,0],[2500,9E9,9E9,9E9,9E9,9E9]];\n",
      "t.mod");
  EXPECT_EQ(abb.warnings, std::vector<std::string>{
                              "t.mod:1: p1 to p2 carry an extended axis eax_a from 1500 to 2500; "
                              "the poses are of the arm only unless the extended axis is "
                              "integrated into the world frame"});
}

// Issue 16 #5: moves to PR[] (and Skip moves) were dropped silently; an all-zero P[] said "they
// look like metres" of a listing whose unit is mm.
TEST(ImportPosesTest, FanucRegisterAndSkipMovesAreWarned) {
  const PoseFile f = ParsePoseText(
      "/PROG PR\n/MN\n"
      "   1:J PR[5:HOME] 100% FINE ;\n"
      "   2:L P[1] 100mm/sec FINE Skip,LBL[10],PR[7]=LPOS ;\n"
      "   3:L PR[R[2]] 100mm/sec FINE ;\n"
      "/POS\n"
      "P[1]{\n   GP1:\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\n"
      "\tX = 0 mm,\tY = 0 mm,\tZ = 0 mm,\n\tW = 0 deg,\tP = 0 deg,\tR = 0 deg\n};\n"
      "/END\n",
      "t.ls");
  ASSERT_EQ(f.declared.size(), 1u);
  EXPECT_EQ(f.declared[0].values, (std::vector<double>{0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                "t.ls:3: a move to the position register PR[5], which is set at run time, not in "
                "this listing; skipped",
                "t.ls:4: a Skip (search) move: the robot stops where the skip condition is met "
                "(recorded in PR[7]), not necessarily at P[1], which is listed",
                "t.ls:5: a move to the position register PR[R[2]], which is set at run time, not "
                "in this listing; skipped"}));
}

// Issue 16 #6: an inch mark in a register comment gave "unterminated string".
TEST(ImportPosesTest, FanucRegisterCommentsMayHoldAnyCharacter) {
  EXPECT_EQ(PoseError("/PROG EDGE\n/MN\n   1:L PR[100:2\" EDGE SEARCH 1] 100mm/sec FINE ;\n"
                      "/POS\n/END\n",
                      "t.ls"),
            "t.ls: no poses found in this FANUC TP listing");
  std::string position = FanucPosition(1, "1180");
  position.replace(0, 4, "P[1:2\" 'edge]");
  const PoseFile f = ParsePoseText(
      "/PROG EDGE\n/MN\n   1:L P[1:2\" 'edge] 100mm/sec FINE ;\n/POS\n" + position + "/END\n",
      "t.ls");
  EXPECT_EQ(Names(f.Ordered()), std::vector<std::string>{"P[1]"});
  EXPECT_EQ(f.declared[0].line, 5);
}

// Issue 16 #7: $config.dat's tool and base tables were listed as poses, zero placeholders
// accepted, and KUKA files got no "poses are of the tool" warning.
TEST(ImportPosesTest, KukaTablesAndPlaceholdersAreNotPoses) {
  const PoseFile f = ParsePoseText(
      Program(
          {"DEFDAT $CONFIG", "DECL FRAME TOOL_DATA[16]",
           "TOOL_DATA[1]={X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}",
           "TOOL_DATA[2]={X 12.5,Y 0.0,Z 180.0,A 0.0,B 0.0,C 0.0}", "DECL FRAME BASE_DATA[32]",
           "BASE_DATA[1]={X 1000.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}", "DECL LOAD LOAD_DATA[16]",
           "LOAD_DATA[1]={M -1.0,CM {X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0},J {X 0.0,Y 0.0,Z 0.0}}",
           "DECL E6POS XP1={X 1180.2,Y -10.5,Z 700.3,A 12.0,B -3.5,C 178.2,S 6,T 27}",
           "DECL E6POS XP2={X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0,S 0,T 0}",
           "DECL POS XP3={X 0,Y 0,Z 0,A 0,B 0,C 0}", "DECL FRAME F4={X 0,Y 0,Z 0,A 0,B 0,C 0}",
           "DECL E6POS XP5={X 1200,Y 20,Z 650,A -90,B 0.25,C -0.5}", "ENDDAT"}),
      "c.dat");
  EXPECT_EQ(Names(f.declared), (std::vector<std::string>{"XP1", "XP5"}));
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                "c.dat:2: TOOL_DATA[] (2 entries), BASE_DATA[] (1 entry), LOAD_DATA[] (1 entry) "
                "are the controller's tool/base/load data, not poses; skipped",
                "c.dat:10: 3 all-zero positions are placeholders, not poses; skipped: XP2, XP3, F4",
                "c.dat: the poses are listed in declaration order, which need not be the order "
                "the robot visited them; give the program's .src (with this .dat beside it) to "
                "follow its motions",
                "c.dat: the poses are of the tool (TCP) they were taught with, which the file "
                "does not name (no FDAT), not of the flange unless that was TOOL_NO 0: the result "
                "is that tool's pose of the sensor (zero the tool or re-record with the flange "
                "tool if you need flange_from_sensor)"}));
  // FDAT with TOOL_NO 0 (the flange): no tool warning; TOOL_NO 2: the FANUC/ABB wording.
  const std::string dat =
      "DECL E6POS XP1={X 1180.2,Y -10.5,Z 700.3,A 12.0,B -3.5,C 178.2}\n"
      "DECL FDAT FP1={TOOL_NO 0,BASE_NO 0,IPO_FRAME #BASE}\n";
  EXPECT_FALSE(AnyContains(ParsePoseText(dat, "t.dat").warnings, "the poses are of the tool"));
  std::string tool2 = dat;
  tool2.replace(tool2.find("TOOL_NO 0"), 9, "TOOL_NO 2");
  EXPECT_EQ(ParsePoseText(tool2, "t.dat").warnings,
            std::vector<std::string>{
                "t.dat: the poses are of the tool in 'BASE_NO 0, TOOL_NO 2', not of the flange: "
                "the result is that tool's pose of the sensor (zero the tool or re-record with "
                "the flange tool if you need flange_from_sensor)"});
  EXPECT_EQ(
      PoseError("DECL FRAME TOOL_DATA[16]\nTOOL_DATA[1]={X 0,Y 0,Z 0,A 0,B 0,C 0}\n", "t.dat"),
      "t.dat: no poses found in this KUKA data list");
}

// Issue 16 #8: two-dimensional arrays were refused ("expected ']', got ','").
TEST(ImportPosesTest, KukaTwoDimensionalArrays) {
  const PoseFile f =
      ParsePoseText(Program({"DEFDAT BLOCK", "DECL GLOBAL FRAME gfBlockBaseStart[3,3]",
                             "gfBlockBaseStart[1,1]={X 100,Y 0,Z 500,A 0,B 0,C 0}",
                             "gfBlockBaseStart[1, 2]={X 200,Y 0,Z 500,A 0,B 0,C 0}",
                             "gfBlockBaseStart[3,3]={X 300,Y 0,Z 500,A 0,B 0,C 0}", "ENDDAT"}),
                    "block.dat");
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"gfBlockBaseStart[1,1]", "gfBlockBaseStart[1,2]",
                                      "gfBlockBaseStart[3,3]"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(Xs(f.declared), (std::vector<double>{100, 200, 300}));
}

// Issue 16 #9: a German listing's KONFIG and WKZ_Offset.
TEST(ImportPosesTest, FanucGermanListing) {
  const PoseFile f = ParsePoseText(
      "/PROG DE\n/MN\n   1:L P[1] 100mm/sec FINE WKZ_Offset,PR[2] ;\n"
      "/POS\n" +
          FanucPosition(1, "1180.2", "", "KONFIG") + "/END\n",
      "t.ls");
  ASSERT_EQ(f.declared.size(), 1u);
  EXPECT_EQ(f.declared[0].config, "N U T, 0, 0, 0");
  EXPECT_EQ(f.warnings,
            std::vector<std::string>{"t.ls:3: this motion has an offset (WKZ_Offset): the robot "
                                     "was not at the recorded position"});
}

// Issue 16 #10: positions that no motion uses were left out without a word.
TEST(ImportPosesTest, UnusedPositionsAreNamed) {
  std::string text = "/PROG ONE\n/MN\n   1:L P[5] 100mm/sec FINE ;\n/POS\n";
  for (int n = 1; n <= 12; ++n) text += FanucPosition(n, std::to_string(1000 + n));
  const PoseFile f = ParsePoseText(text + "/END\n", "t.ls");
  EXPECT_EQ(Names(f.Ordered()), std::vector<std::string>{"P[5]"});
  EXPECT_EQ(f.warnings,
            std::vector<std::string>{
                "t.ls: 11 of 12 declared positions are not used by any motion and are left out: "
                "P[1], P[2], P[3], P[4], P[6], P[7], P[8], P[9], P[10], P[11] and 1 more"});
}

const char* kKukaProgramData =
    "DEFDAT PROG\n"                                         // 1
    "DECL E6POS XP0={X 1000,Y 0,Z 600,A 0,B 90,C 0}\n"      // 2
    "DECL E6POS XP1={X 1010,Y 0,Z 600,A 0,B 90,C 0,S 6}\n"  // 3
    "DECL E6POS XP2={X 1020,Y 0,Z 600,A 0,B 90,C 0}\n"      // 4
    "DECL E6POS XP3={X 1030,Y 0,Z 600,A 0,B 90,C 0}\n"      // 5
    "DECL E6POS XP4={X 1040,Y 0,Z 600,A 0,B 90,C 0}\n"      // 6
    "DECL POS P5={X 1050,Y 0,Z 600,A 0,B 90,C 0}\n"         // 7
    "DECL FRAME G[2,2]\n"                                   // 8
    "G[1,2]={X 1060,Y 0,Z 600,A 0,B 90,C 0}\n"              // 9
    "ENDDAT\n";

// Issue 16, KUKA: the motion order comes from the .src (the .dat's order is not the robot's).
// Local subroutines are read in file order, which is not always the call order: said.
TEST(ImportPosesTest, KukaProgramWithLocalSubroutinesIsWarned) {
  const std::string program =
      Program({"DEF prog( )", "second( )", "first( )", "END", "", "DEF first( )", "PTP XP1", "END",
               "", "GLOBAL DEF second( )", "LIN XP2", "END"});
  const PoseFile f = ParsePoseText(program, "prog.src", PoseImportOptions(),
                                   CompanionText{kKukaProgramData, "prog.dat"});
  EXPECT_TRUE(AnyContains(f.warnings,
                          "prog.src:1: 2 local subroutines after prog: first (line 6), second "
                          "(line 10); their motions are listed in file order"))
      << ::testing::PrintToString(f.warnings);
  const PoseFile one =
      ParsePoseText(Program({"DEF prog( )", "PTP XP1", "END"}), "prog.src", PoseImportOptions(),
                    CompanionText{kKukaProgramData, "prog.dat"});
  EXPECT_FALSE(AnyContains(one.warnings, "subroutine"));
}

TEST(ImportPosesTest, KukaProgramGivesTheMotionOrder) {
  const std::string program = Program(
      {"DEF prog( )",
       ";FOLD PTP P1 Vel=100 % PDAT1 Tool[1] Base[0];%{PE}%R 8.3.31,%MKUKATPBASIS,%CMOVE,%VPTP,%P "
       "1:PTP, 2:P1, 3:, 5:100, 7:PDAT1",
       "$BWDSTART=FALSE", "PDAT_ACT=PPDAT1", "FDAT_ACT=FP1", "BAS(#PTP_PARAMS,100)",
       "PTP XP1",  // 7
       ";ENDFOLD", "LIN XP2 C_DIS", "CIRC XP3, XP4", "LIN G[1,2]", "PTP XP0", "LIN P5", "END"});
  const PoseFile f = ParsePoseText(program, "prog.src", PoseImportOptions(),
                                   CompanionText{kKukaProgramData, "prog.dat"});
  EXPECT_EQ(f.format, "KUKA program");
  EXPECT_EQ(f.convention, PoseConvention::kKukaXyzabc);
  EXPECT_EQ(Names(f.declared),
            (std::vector<std::string>{"XP0", "XP1", "XP2", "XP3", "XP4", "P5", "G[1,2]"}));
  EXPECT_EQ(Lines(f.declared), (std::vector<int>{2, 3, 4, 5, 6, 7, 9}));
  EXPECT_EQ(f.declared[1].file, "prog.dat");
  EXPECT_EQ(f.declared[1].config, "S 6");
  ASSERT_TRUE(f.motion_order.has_value());
  EXPECT_EQ(*f.motion_order, (std::vector<size_t>{1, 2, 3, 4, 6, 0, 5}));
  EXPECT_EQ(Names(f.Ordered()),
            (std::vector<std::string>{"XP1", "XP2", "XP3", "XP4", "G[1,2]", "XP0", "P5"}));
  EXPECT_FALSE(AnyContains(f.warnings, "moved to again"));  // The ;FOLD line is a comment.
  EXPECT_FALSE(AnyContains(f.warnings, "declaration order"));
  // A target neither in the .dat nor inline is an error naming the line and the target.
  EXPECT_EQ(ErrorOf([&] {
              ParsePoseText("DEF prog( )\nLIN XP9 C_DIS\nEND\n", "prog.src", PoseImportOptions(),
                            CompanionText{kKukaProgramData, "prog.dat"});
            }),
            "prog.src:2: LIN XP9: XP9 is not declared in prog.dat (nor inline)");
  EXPECT_EQ(PoseError("DEF prog( )\nPTP XP1\nEND\n", "prog.src"),
            "prog.src:2: PTP XP1: XP1 is not inline and no .dat was read with this program "
            "(expected prog.dat beside it)");
  // The .dat's errors name the .dat.
  EXPECT_EQ(ErrorOf([&] {
              ParsePoseText("PTP XP1\n", "prog.src", PoseImportOptions(),
                            CompanionText{"DECL E6POS XP1={X 1,Y 2,Z 3,A 0,B 0}\n", "prog.dat"});
            }),
            "prog.dat:1: XP1: missing C (a E6POS needs numbers X, Y, Z, A, B, C)");
  const std::string two_tools =
      "DECL E6POS XP1={X 1010,Y 0,Z 600,A 0,B 90,C 0}\n"
      "DECL FDAT FP1={TOOL_NO 1,BASE_NO 0,IPO_FRAME #BASE}\n"
      "DECL E6POS XP2={X 1020,Y 0,Z 600,A 0,B 90,C 0}\n"
      "DECL FDAT FP2={TOOL_NO 2,BASE_NO 0,IPO_FRAME #BASE}\n";
  EXPECT_EQ(ErrorOf([&] {
              ParsePoseText("PTP XP1\nPTP XP2\n", "prog.src", PoseImportOptions(),
                            CompanionText{two_tools, "prog.dat"});
            }),
            "prog.dat:3: XP2 is in 'BASE_NO 0, TOOL_NO 2' but XP1 (line 1) is in 'BASE_NO 0, "
            "TOOL_NO 1'; all poses must share one user/base frame and one tool");
}

// Issue 16, KUKA: inline targets, axis-space targets, system variables, relative motions,
// expressions and CA, each said with its line.
TEST(ImportPosesTest, KukaProgramTargetsThatAreNotPoses) {
  const PoseFile f =
      ParsePoseText(Program({"DEF prog( )",
                             "PTP HOME",                                                // 2
                             "PTP {X 1100.5, Y 10, Z 600, A 0, B 90, C 0, S 2, T 10}",  // 3
                             "LIN {X 1100, Y 20, Z 600, A 0, B 90, C 0} C_DIS",         // 4
                             "PTP {A1 0, A2 -90, A3 90, A4 0, A5 0, A6 0}",             // 5
                             "PTP {X 1200}",                                            // 6
                             "PTP $POS_ACT",                                            // 7
                             "LIN_REL {Z 10}",                                          // 8
                             "LIN XP1:{X 10}",                                          // 9
                             "LIN XP0 WITH $VEL.CP = 0.2",                              // 10
                             "CIRC XP2, XP3, CA 90",                                    // 11
                             "SLIN XP4",                                                // 12
                             "END"}),
                    "prog.src", PoseImportOptions(), CompanionText{kKukaProgramData, "prog.dat"});
  EXPECT_EQ(Names(f.Ordered()),
            (std::vector<std::string>{"*line3", "*line4", "XP0", "XP2", "XP4"}));
  EXPECT_EQ(f.Ordered()[0].values, (std::vector<double>{1100.5, 10, 600, 0, 90, 0}));
  EXPECT_EQ(f.Ordered()[0].config, "S 2, T 10");
  EXPECT_EQ(f.Ordered()[0].file, "");  // Declared in the .src.
  const std::vector<std::string> expected = {
      "prog.src:2: PTP HOME: the home position, an axis-space target (joint angles), not a "
      "Cartesian pose; skipped",
      "prog.src:5: PTP to {A1 ...}: an axis-space target (joint angles), not a Cartesian pose; "
      "skipped",
      "prog.src:6: PTP to '{X1200}': without all of X, Y, Z, A, B, C the rest is the current "
      "position's, not known here; skipped",
      "prog.src:7: PTP to the system variable $POS_ACT, which is set at run time (an axis-space "
      "or current position), not a pose of this program; skipped",
      "prog.src:8: LIN_REL is a relative motion, not to a pose; skipped",
      "prog.src:9: LIN to the expression 'XP1:{X10}', not to a declared position; skipped",
      "prog.src:11: CIRC with CA (a circular angle) ends where the angle says, not at 'XP3'; the "
      "end point is skipped",
      "prog.src: 4 of 9 declared positions are not used by any motion and are left out: XP1, XP3, "
      "P5, G[1,2]",
      "prog.src: the poses are of the tool (TCP) they were taught with, which the file does not "
      "name (no FDAT), not of the flange unless that was TOOL_NO 0: the result is that tool's pose "
      "of the sensor (zero the tool or re-record with the flange tool if you need "
      "flange_from_sensor)"};
  EXPECT_EQ(f.warnings, expected);
}

// Issue 16, KUKA: ParsePoseFile reads the .dat beside a .src (a fixture pair in the editor's
// inline forms, CRLF).
TEST(ImportPosesTest, KukaProgramFileWithItsDataList) {
  const PoseFile f = ParsePoseFile(Fixture("kuka_sphere.src"));
  const std::string src = Fixture("kuka_sphere.src").string();
  const std::string dat = Fixture("kuka_sphere.dat").string();
  EXPECT_EQ(f.format, "KUKA program");
  EXPECT_EQ(Names(f.Ordered()),
            (std::vector<std::string>{"xp2", "XP1", "P_TABLE", "XPTS[2]", "F_SPHERE", "*line34"}));
  EXPECT_EQ(f.declared[0].file, dat);
  EXPECT_EQ(f.declared[0].frame, "BASE_NO 0, TOOL_NO 1");  // FDAT FP1.
  EXPECT_EQ(f.warnings,
            (std::vector<std::string>{
                dat + ":20: XHOME is an E6AXIS (joint angles), not a Cartesian pose; skipped",
                src + ":35: PTP to {A1 ...}: an axis-space target (joint angles), not a "
                      "Cartesian pose; skipped",
                src + ":36: PTP to the system variable $AXIS_ACT, which is set at run time (an "
                      "axis-space or current position), not a pose of this program; skipped",
                src + ":37: LIN_REL is a relative motion, not to a pose; skipped",
                src +
                    ":15: XHOME is moved to but is an E6AXIS (joint angles), not a Cartesian "
                    "pose (" +
                    dat + ":20); skipped",
                src + ":38: xp2 is moved to again (first at line 23); it is listed once",
                src +
                    ":39: XHOME is moved to but is an E6AXIS (joint angles), not a Cartesian "
                    "pose (" +
                    dat + ":20); skipped",
                src + ": 1 of 7 declared positions are not used by any motion and are left out: "
                      "XPTS[1]",
                src + ": the poses are of the tool in 'BASE_NO 0, TOOL_NO 1', not of the flange: "
                      "the result is that tool's pose of the sensor (zero the tool or re-record "
                      "with the flange tool if you need flange_from_sensor)"}));
}

TEST_F(ImportFilesTest, KukaProgramFindsItsDataListInAnyCase) {
  const fs::path src = Write("cal.src", "DEF cal( )\nLIN XP2\nPTP XP1\nEND\n");
  Write("cal.DAT",
        "DECL E6POS XP1={X 1010,Y 0,Z 600,A 0,B 90,C 0}\n"
        "DECL E6POS XP2={X 1020,Y 0,Z 600,A 0,B 90,C 0}\n");
  Write("other.dat", "DECL E6POS XP1={X 1,Y 0,Z 600,A 0,B 90,C 0}\n");
  const PoseFile f = ParsePoseFile(src);
  EXPECT_EQ(Names(f.Ordered()), (std::vector<std::string>{"XP2", "XP1"}));
  EXPECT_EQ(f.declared[0].file, (dir_ / "cal.DAT").string());
  // No .dat beside it: only inline targets can be read.
  const fs::path alone = Write("alone.src", "PTP {X 1100, Y 10, Z 600, A 0, B 90, C 0}\nLIN XP1\n");
  EXPECT_EQ(ErrorOf([&] { ParsePoseFile(alone); }),
            alone.string() +
                ":2: LIN XP1: XP1 is not inline and no .dat was read with this program (expected "
                "alone.dat beside it)");
  // Two candidates: refused rather than guessed (on a case-sensitive file system).
  Write("cal.dat", "DECL E6POS XP1={X 1,Y 0,Z 600,A 0,B 90,C 0}\n");
  if (fs::exists(dir_ / "cal.dat") && fs::exists(dir_ / "cal.DAT") &&
      !fs::equivalent(dir_ / "cal.dat", dir_ / "cal.DAT")) {
    EXPECT_EQ(ErrorOf([&] { ParsePoseFile(src); }),
              src.string() + ": both " + (dir_ / "cal.DAT").string() + " and " +
                  (dir_ / "cal.dat").string() + " are beside it; keep the program's one .dat");
  }
}

}  // namespace
}  // namespace spherecal
