// `spherecal import`: a simulated cell exported to each controller's format and to OpenCV YAML
// and CSV profiles, imported, and calibrated as well as the original; and the error cases, which
// must write nothing.
#include "app/import_command.h"

#include <unistd.h>

#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "app/commands.h"
#include "core/calibration.h"
#include "core/error.h"
#include "core/session_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

const SimulatedSession& Cell() {
  static const SimulatedSession cell = [] {
    SimulatorOptions o;
    o.noise_free = true;
    return Simulate(o);
  }();
  return cell;
}

const CalibrationResult& OriginalResult() {
  static const CalibrationResult result = Calibrate(Cell().session, CalibrationOptions());
  return result;
}

std::string Join(const std::vector<double>& v, const std::string& separator) {
  std::string s;
  for (size_t k = 0; k < v.size(); ++k) s += (k ? separator : "") + FormatDouble(v[k]);
  return s;
}

std::vector<double> Values(PoseConvention c, size_t i, double length_to_mm = 1.0) {
  return ValuesFromPose(c, Cell().session.samples[i].base_from_flange, length_to_mm);
}

size_t Count() { return Cell().session.samples.size(); }

// The cell's poses as each controller writes them; the i-th sample is pose number i + 1.
std::string FanucListing() {
  std::ostringstream s;
  s << "/PROG  SPHERE\r\n/ATTR\r\nCOMMENT = \"simulated\";\r\n/MN\r\n";
  for (size_t i = 0; i < Count(); ++i) {
    s << "  " << i + 1 << ":L P[" << i + 1 << "] 100mm/sec FINE    ;\r\n";
  }
  s << "/POS\r\n";
  for (size_t i = Count(); i-- > 0;) {  // Declared backwards: the /MN order must win.
    const std::vector<double> v = Values(PoseConvention::kFanucXyzwpr, i);
    s << "P[" << i + 1 << "]{\r\n   GP1:\r\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\r\n"
      << "\tX = " << FormatDouble(v[0]) << "  mm,\tY = " << FormatDouble(v[1])
      << "  mm,\tZ = " << FormatDouble(v[2]) << "  mm,\r\n\tW = " << FormatDouble(v[3])
      << " deg,\tP = " << FormatDouble(v[4]) << " deg,\tR = " << FormatDouble(v[5])
      << " deg\r\n};\r\n";
  }
  s << "/END\r\n";
  return s.str();
}

std::string KukaDataList() {
  std::ostringstream s;
  s << "&ACCESS RVP\nDEFDAT SPHERE\n; simulated\n";
  for (size_t i = 0; i < Count(); ++i) {
    const std::vector<double> v = Values(PoseConvention::kKukaXyzabc, i);
    // Another field order than KUKA's, with extra fields.
    s << "DECL E6POS XP" << i + 1 << "={A " << FormatDouble(v[3]) << ",B " << FormatDouble(v[4])
      << ",C " << FormatDouble(v[5]) << ",X " << FormatDouble(v[0]) << ",Y " << FormatDouble(v[1])
      << ",Z " << FormatDouble(v[2]) << ",S 6,T 27,E1 0.0}\n";
  }
  s << "ENDDAT\n";
  return s.str();
}

std::string RapidModule() {
  std::ostringstream s;
  s << "MODULE Sphere\n";
  for (size_t i = 0; i < Count(); ++i) {
    const std::vector<double> v = Values(PoseConvention::kXyzQuatWxyz, i);
    s << "  CONST robtarget p" << i + 1 << ":=[[" << Join({v[0], v[1], v[2]}, ",") << "],\n    ["
      << Join({v[3], v[4], v[5], v[6]}, ",") << "],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n";
  }
  s << "  PROC main()\n";
  for (size_t i = 0; i < Count(); ++i) s << "    MoveL p" << i + 1 << ", v100, fine, tool0;\n";
  s << "  ENDPROC\nENDMODULE\n";
  return s.str();
}

std::string UrScript() {
  std::ostringstream s;
  s << "def sphere():\n";
  for (size_t i = 0; i < Count(); ++i) {
    s << "  global Waypoint_" << i + 1 << "_p=p["
      << Join(Values(PoseConvention::kXyzRotvec, i, 1000.0), ", ") << "]\n";
  }
  for (size_t i = 0; i < Count(); ++i) {
    s << "  movel(Waypoint_" << i + 1 << "_p, a=1.2, v=0.25)\n";
  }
  s << "end\n";
  return s.str();
}

std::string QuaternionCsv() {
  std::string s = "id;x;y;z;qw;qx;qy;qz\n";
  for (size_t i = 0; i < Count(); ++i) {
    s += "P" + std::to_string(i + 1) + ";" + Join(Values(PoseConvention::kXyzQuatWxyz, i), ";") +
         "\n";
  }
  return s;
}

class ImportCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("spherecal_import_command_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scans");
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }

  // The cell's profiles as 3D sensor points (laser plane x = 0): scans/<prefix><n>.<ext>.
  void WriteProfiles(const std::string& prefix, const std::string& ext) {
    const Session& s = Cell().session;
    for (size_t i = 0; i < s.samples.size(); ++i) {
      const fs::path path = dir_ / "scans" / (prefix + std::to_string(i + 1) + "." + ext);
      cv::Mat m(static_cast<int>(s.samples[i].profile.size()), 3, CV_64F);
      for (int r = 0; r < m.rows; ++r) {
        const Eigen::Vector3d q = s.SensorPoint(s.samples[i].profile[r]);
        for (int k = 0; k < 3; ++k) m.at<double>(r, k) = q[k];
      }
      if (ext == "yaml") {
        cv::FileStorage storage(path.string(), cv::FileStorage::WRITE);
        storage << "sensor"
                << "simulated"
                << "profile" << m;
      } else {
        std::ofstream csv(path);
        csv << "# simulated profile\nx,y,z\n";
        for (int r = 0; r < m.rows; ++r) {
          csv << Join({m.at<double>(r, 0), m.at<double>(r, 1), m.at<double>(r, 2)}, ",") << "\n";
        }
      }
    }
  }

  ImportCommandOptions Options(const fs::path& poses) const {
    ImportCommandOptions o;
    o.poses = poses.string();
    o.profiles = {(dir_ / "scans").string()};
    o.radius_mm = Cell().session.sphere_radius_mm;
    o.out = (dir_ / "session").string();
    return o;
  }

  // Imports, reads the session back and calibrates it like the original.
  void ExpectRoundTrip(const ImportCommandOptions& o, const std::string& what) {
    std::ostringstream out;
    ASSERT_EQ(RunImportCommand(o, out), 0) << what;
    const Session imported = ReadSession(o.out);
    ASSERT_EQ(imported.samples.size(), Count()) << what;
    EXPECT_EQ(imported.profile_axes, (std::array<int, 2>{1, 2})) << what;  // Normal x found.
    for (size_t i = 0; i < Count(); ++i) {
      const Eigen::Isometry3d& a = imported.samples[i].base_from_flange;
      const Eigen::Isometry3d& b = Cell().session.samples[i].base_from_flange;
      ASSERT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-9) << what << " sample " << i;
      ASSERT_EQ(imported.samples[i].profile.size(), Cell().session.samples[i].profile.size());
    }
    const CalibrationResult r = Calibrate(imported, CalibrationOptions());
    const Eigen::Isometry3d& est = r.solution.flange_from_sensor;
    const Eigen::Isometry3d& original = OriginalResult().solution.flange_from_sensor;
    const Eigen::Isometry3d& truth = Cell().truth.flange_from_sensor;
    EXPECT_LT((est.translation() - original.translation()).norm(), 1e-6) << what;
    EXPECT_LT(Eigen::AngleAxisd(est.linear() * original.linear().transpose()).angle() * kRadToDeg,
              1e-6)
        << what;
    EXPECT_LT((est.translation() - truth.translation()).norm(), 1e-6) << what;
    EXPECT_LT(Eigen::AngleAxisd(est.linear() * truth.linear().transpose()).angle() * kRadToDeg,
              1e-6)
        << what;
    EXPECT_EQ(r.used, OriginalResult().used) << what;
    fs::remove_all(o.out);
  }

  // Runs the CLI; returns the exit code, with stdout and stderr.
  int Cli(std::vector<std::string> args, std::string* out, std::string* err) {
    args.insert(args.begin(), "spherecal");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    std::ostringstream o, e;
    const int code = RunCli(static_cast<int>(argv.size()), argv.data(), o, e);
    *out = o.str();
    *err = e.str();
    return code;
  }

  // Every path under dir_ (to see that a failure left nothing behind).
  std::vector<std::string> Tree() const {
    std::vector<std::string> paths;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) paths.push_back(e.path().string());
    std::sort(paths.begin(), paths.end());
    return paths;
  }

  fs::path dir_;
};

TEST(ImportCellTest, TheSimulatedCellIsUsable) {
  ASSERT_EQ(Count(), 30u);
  EXPECT_EQ(OriginalResult().used, 30);
}

TEST_F(ImportCommandTest, RoundTripFanucWithYamlProfiles) {
  WriteProfiles("scan_", "yaml");  // scan_1 .. scan_30: natural order pairs them.
  const ImportCommandOptions o = Options(Write("sphere.ls", FanucListing()));
  ExpectRoundTrip(o, "fanuc");
  std::ostringstream out;
  // P[10] is the 21st block declared (backwards) after /POS at line 35, 6 lines each.
  RunImportCommand(o, out);
  const Session s = ReadSession(o.out);
  EXPECT_EQ(s.convention, PoseConvention::kFanucXyzwpr);
  EXPECT_EQ(s.samples[0].id, "P1");
  EXPECT_EQ(s.samples[0].config, "N U T, 0, 0, 0");  // Kept as metadata.
  EXPECT_NE(out.str().find("P[10] (line 156) <- " + (dir_ / "scans" / "scan_10.yaml").string()),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("groups found by flange orientation: 3"), std::string::npos);
}

TEST_F(ImportCommandTest, RoundTripFanucWithCsvProfiles) {
  WriteProfiles("scan_", "csv");
  ExpectRoundTrip(Options(Write("sphere.ls", FanucListing())), "fanuc csv");
}

TEST_F(ImportCommandTest, RoundTripKukaPairedByName) {
  WriteProfiles("XP", "yaml");
  ImportCommandOptions o = Options(Write("sphere.dat", KukaDataList()));
  o.pair_by = "name";
  ExpectRoundTrip(o, "kuka");
}

TEST_F(ImportCommandTest, RoundTripAbbRapid) {
  WriteProfiles("scan_", "yaml");
  ExpectRoundTrip(Options(Write("sphere.mod", RapidModule())), "abb");
}

TEST_F(ImportCommandTest, RoundTripUniversalRobotsInMetres) {
  WriteProfiles("scan_", "yaml");
  ImportCommandOptions o = Options(Write("sphere.script", UrScript()));
  ExpectRoundTrip(o, "ur");
  std::ostringstream out;
  RunImportCommand(o, out);
  EXPECT_EQ(ReadSession(o.out).units, "m");  // Poses and profiles in metres.
}

TEST_F(ImportCommandTest, RoundTripCsvTableWithGlob) {
  WriteProfiles("scan_", "csv");
  ImportCommandOptions o = Options(Write("poses.csv", QuaternionCsv()));
  o.profiles = {(dir_ / "scans" / "scan_*.csv").string()};
  ExpectRoundTrip(o, "csv");
}

// Issue 20 #11: names that collide once cleaned up ("P 1" and "P1") named a staging file that was
// never written; a third pose named like the first's renamed id ("P1-2") collided again.
TEST_F(ImportCommandTest, PoseNamesCollidingAfterCleanUpGetDistinctIds) {
  WriteProfiles("scan_", "csv");
  std::string csv = QuaternionCsv();
  const auto rename_row = [&](size_t row, const std::string& name) {
    size_t at = 0;
    for (size_t r = 0; r <= row; ++r) at = csv.find('\n', at) + 1;  // Row 0 follows the header.
    csv.replace(at, csv.find(';', at) - at, name);
  };
  rename_row(0, "\"P 1\"");
  rename_row(1, "P1");
  rename_row(2, "P1-2");
  ImportCommandOptions o = Options(Write("poses.csv", csv));
  std::ostringstream out;
  ASSERT_EQ(RunImportCommand(o, out), 0) << out.str();
  const Session s = ReadSession(o.out);
  ASSERT_EQ(s.samples.size(), Count());
  EXPECT_EQ(s.samples[0].id, "P1");
  EXPECT_EQ(s.samples[1].id, "P1-2");
  EXPECT_EQ(s.samples[2].id, "P1-2-2");
  std::set<std::string> ids, files;
  for (const Sample& sample : s.samples) {
    ids.insert(sample.id);
    files.insert(sample.profile_path);
  }
  EXPECT_EQ(ids.size(), Count());
  EXPECT_EQ(files.size(), Count());
  EXPECT_NE(out.str().find("note: pose 'P1' is sample P1-2 (P1 is taken)"), std::string::npos)
      << out.str();
  // The profiles went to the right samples: pose i keeps profile i.
  for (size_t i = 0; i < Count(); ++i) {
    EXPECT_EQ(s.samples[i].profile.size(), Cell().session.samples[i].profile.size()) << i;
  }
}

TEST_F(ImportCommandTest, ListPrintsBothOrdersAndWritesNothing) {
  WriteProfiles("scan_", "csv");
  Write("sphere.ls", FanucListing());
  const std::vector<std::string> before = Tree();
  std::string out, err;
  EXPECT_EQ(Cli({"import", "--poses", (dir_ / "sphere.ls").string(), "--profiles",
                 (dir_ / "scans").string(), "--list"},
                &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("declaration order (30):\n  P[30]  line"), std::string::npos) << out;
  EXPECT_NE(out.find("motion order (30, used): P[1] P[2] P[3]"), std::string::npos) << out;
  EXPECT_NE(out.find("P[1] (line"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing written"), std::string::npos);
  EXPECT_EQ(Tree(), before);
}

TEST_F(ImportCommandTest, ErrorsAreOneLineExitTwoAndWriteNothing) {
  WriteProfiles("scan_", "csv");
  const fs::path poses = Write("sphere.ls", FanucListing());
  std::string bad = FanucListing();
  const size_t x = bad.find("X = ");
  bad.replace(x, bad.find(" ", x + 4) - x, "X = 1.2.3");
  const int bad_line = 1 + static_cast<int>(std::count(bad.begin(), bad.begin() + x, '\n'));
  Write("bad.ls", bad);
  Write("poses.unknown", "some\nnotes\n");
  fs::remove(dir_ / "scans" / "scan_30.csv");
  const std::vector<std::string> before = Tree();
  const std::string scans = (dir_ / "scans").string(), out_dir = (dir_ / "session").string();
  const std::string radius = "34.75";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--poses", poses.string()}, "30 poses but 29 profile files"},
      {{"--poses", (dir_ / "poses.unknown").string()}, "unknown pose file format '.unknown'"},
      {{"--poses", (dir_ / "bad.ls").string()},
       (dir_ / "bad.ls").string() + ":" + std::to_string(bad_line) +
           ": P[30] X: expected a number, got '1.2.3'"},
      {{"--poses", poses.string(), "--pair-by", "name", "--units", "m"},
       "sphere.ls: a FANUC TP listing's positions are in mm, not m"},
      {{"--poses", poses.string(), "--profile-axes", "y,y"}, "--profile-axes: 'y,y'"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"import", "--profiles", scans,  "--radius",
                                     radius,   "--out",      out_dir};
    args.insert(args.end(), c.args.begin(), c.args.end());
    std::string out, err;
    EXPECT_EQ(Cli(args, &out, &err), kExitBadInput) << c.message;
    EXPECT_NE(err.find(c.message), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(Tree(), before) << c.message;  // Nothing written, inputs untouched.
  }
  // Without --radius nothing is read.
  std::string out, err;
  EXPECT_EQ(
      Cli({"import", "--poses", poses.string(), "--profiles", scans, "--out", out_dir}, &out, &err),
      kExitBadInput);
  EXPECT_NE(err.find("--radius: the certified sphere radius in mm is required"), std::string::npos);
  EXPECT_EQ(Tree(), before);
}

TEST_F(ImportCommandTest, OutputFolderRules) {
  WriteProfiles("scan_", "csv");
  const fs::path poses = Write("sphere.ls", FanucListing());
  ImportCommandOptions o = Options(poses);
  o.side = "-";
  std::ostringstream out;
  ASSERT_EQ(RunImportCommand(o, out), 0);
  EXPECT_EQ(ReadSession(o.out).samples[3].side, -1);
  // An existing session is replaced only with --force.
  o.side = "";
  auto error = [&](const ImportCommandOptions& options) -> std::string {
    try {
      std::ostringstream ignored;
      RunImportCommand(options, ignored);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error(o).find("already exists; pass --force"), std::string::npos);
  EXPECT_EQ(ReadSession(o.out).samples[3].side, -1);  // Unchanged.
  o.force = true;
  ASSERT_EQ(RunImportCommand(o, out), 0);
  EXPECT_FALSE(ReadSession(o.out).samples[3].side.has_value());
  // Not over a folder that is no session, nor over the inputs.
  fs::create_directories(dir_ / "photos");
  Write("photos/keep.jpg", "x");
  o.out = (dir_ / "photos").string();
  EXPECT_NE(error(o).find("is not a session folder"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "photos" / "keep.jpg"));
  o.out = dir_.string();
  EXPECT_NE(error(o).find("holds the input"), std::string::npos);
  EXPECT_TRUE(fs::exists(poses));
  // No temporary folder is left beside the output.
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().rfind(".", 0), std::string::npos) << e.path();
  }
}

// Issue 20 #1: `--out DIR/.` and `--out .` inside an existing session emptied the folder
// (the staging folder was made inside the target and deleted with it).
TEST_F(ImportCommandTest, ForceNeverEmptiesTheFolderItIsGiven) {
  WriteProfiles("scan_", "csv");
  const fs::path poses = Write("sphere.ls", FanucListing());
  ImportCommandOptions o = Options(poses);
  std::ostringstream out;
  ASSERT_EQ(RunImportCommand(o, out), 0);
  const fs::path session = o.out;
  Write(fs::relative(session / "notes.txt", dir_).string(), "the operator's notes");
  auto error = [&](const ImportCommandOptions& options) -> std::string {
    try {
      std::ostringstream ignored;
      RunImportCommand(options, ignored);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  o.force = true;
  o.out = (session / ".").string();
  EXPECT_NE(error(o).find("notes.txt"), std::string::npos) << error(o);
  EXPECT_TRUE(fs::exists(session / "notes.txt"));
  EXPECT_TRUE(fs::exists(session / "session.json"));
  const fs::path cwd = fs::current_path();
  fs::current_path(session);
  o.out = ".";
  const std::string inside = error(o);
  fs::remove(session / "notes.txt");
  const std::string inside_pure = error(o);  // Not even a pure session, from inside it.
  fs::current_path(cwd);
  EXPECT_NE(inside.find("current folder"), std::string::npos) << inside;
  EXPECT_NE(inside_pure.find("current folder"), std::string::npos) << inside_pure;
  EXPECT_TRUE(fs::exists(session / "session.json"));
  // A pure session given as DIR/. is replaced, staged beside it.
  o.out = (session / ".").string();
  EXPECT_EQ(error(o), "");
  EXPECT_NO_THROW(ReadSession(session));
  for (const auto& e : fs::directory_iterator(session.parent_path())) {
    EXPECT_NE(e.path().filename().string().rfind(".", 0), 0u) << e.path();
  }
}

}  // namespace
}  // namespace spherecal
