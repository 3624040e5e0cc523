// No NaN or Inf in any output (issue #7, part 4): every text file that `spherecal calibrate`
// writes (result.json, hand_eye.yaml, samples.csv) and what it prints, for the bundled sample
// session, simulator variants (noise-free, outliers, background, recorded sides, arbitrary
// poses, radius estimation, windows that reject many samples, every method and convention),
// sessions imported from each robot-program format and from the import fixtures; `report
// --result` on a subset (PNGs only). And numerical faults the CLI must refuse with exit status
// 3, the reason on one line and no output file: a window that rejects every sample, a rotation
// about one axis only, arcs that all fail, a radius far too small, a rank-deficient closed
// form, the paper method without translation groups, too few samples. (One flange orientation
// is tests/cli_test.cc's.)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

// This process's scratch folder (each ctest test is one process), removed at exit.
const fs::path& Root() {
  static const fs::path root = [] {
    const fs::path r =
        fs::temp_directory_path() / ("spherecal_output_scan_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

class RemoveRoot : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(Root()); }
};
const auto* const kRemoveRoot = ::testing::AddGlobalTestEnvironment(new RemoveRoot);

struct Outcome {
  int status = -1;
  std::string out, err;
};

// Runs the executable (no shell quoting needed: no spaces in our paths), killed after 600 s.
Outcome Spherecal(const std::string& args) {
  static int count = 0;
  const fs::path out = Root() / ("stdout_" + std::to_string(++count));
  const fs::path err = Root() / ("stderr_" + std::to_string(count));
  const std::string command = "timeout 600 " + std::string(SPHERECAL_EXE) + " " + args + " >" +
                              out.string() + " 2>" + err.string() + " </dev/null";
  const int raw = std::system(command.c_str());
  Outcome r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// "nan", "inf", "infinity" (any case, any sign: -nan, +Inf, -Infinity) as whole tokens, and
// the C runtimes' "1.#INF" / "nan(ind)" spellings. Returns the offending token or "".
std::string NonFiniteToken(const std::string& line) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (size_t i = 0; i < line.size();) {
    if (!word(line[i])) {
      ++i;
      continue;
    }
    size_t e = i;
    while (e < line.size() && word(line[e])) ++e;
    std::string token = line.substr(i, e - i);
    for (char& c : token) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool after_hash = i > 0 && line[i - 1] == '#';
    if (token == "nan" || token == "inf" || token == "infinity" || (after_hash && token == "inf") ||
        (after_hash && token == "ind")) {
      return line.substr(i > 0 && (line[i - 1] == '-' || line[i - 1] == '+') ? i - 1 : i, e - i);
    }
    i = e;
  }
  return "";
}

// What the scans covered (printed by each test; the sums are in the README's test notes).
struct Coverage {
  int files = 0;
  long lines = 0;
};

bool IsPng(const fs::path& p) { return Slurp(p).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0; }

// Scans `text` (named `name`) line by line; fails with NAME:LINE and the token.
void ScanText(const std::string& name, const std::string& text, Coverage* coverage) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string token = NonFiniteToken(line);
    EXPECT_TRUE(token.empty()) << name << ":" << number << ": '" << token << "' in: " << line;
  }
  coverage->files += 1;
  coverage->lines += number;
}

// Scans every file under `dir` except PNG images.
void ScanFolder(const fs::path& dir, Coverage* coverage) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || IsPng(e.path())) continue;
    ScanText(e.path().string(), Slurp(e.path()), coverage);
  }
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

// ------------------------------------------------------------------------------ sessions

const fs::path kSample = fs::path(SPHERECAL_SOURCE_DIR) / "resources" / "sample-session";
const fs::path kFixtures = fs::path(SPHERECAL_SOURCE_DIR) / "tests" / "fixtures" / "import";

// `spherecal simulate --out ROOT/name FLAGS`, once per process.
fs::path Simulated(const std::string& name, const std::string& flags) {
  const fs::path dir = Root() / name;
  if (!fs::exists(dir / "session.json")) {
    const Outcome r = Spherecal("simulate --out " + dir.string() + " " + flags);
    EXPECT_EQ(r.status, 0) << flags << "\n" << r.err;
    // The simulator's outputs too (not the profiles: "nan" is a no-return point there).
    Coverage ignored;
    ScanText("simulate stdout", r.out, &ignored);
    ScanText((dir / "session.json").string(), Slurp(dir / "session.json"), &ignored);
    ScanText((dir / "truth.json").string(), Slurp(dir / "truth.json"), &ignored);
  }
  return dir;
}

// A session's samples: pose numbers and profile points (the two CSV columns, session units).
struct Cell {
  json session;
  std::vector<std::vector<double>> poses;
  std::vector<std::vector<std::array<double, 2>>> profiles;
};

Cell ReadCell(const fs::path& dir) {
  Cell c;
  c.session = json::parse(Slurp(dir / "session.json"));
  for (const json& s : c.session["samples"]) {
    c.poses.push_back(s["pose"].get<std::vector<double>>());
    std::istringstream in(Slurp(dir / s["profile"].get<std::string>()));
    std::string line;
    std::vector<std::array<double, 2>> points;
    while (std::getline(in, line)) {
      double a = 0, b = 0;
      if (std::sscanf(line.c_str(), "%lf,%lf", &a, &b) == 2) points.push_back({a, b});
    }
    c.profiles.push_back(points);
  }
  return c;
}

// Profile files for `spherecal import` in `kind`: yaml (Nx3 matrix), xml, seq (YAML sequence of
// [x, y, z]), csv3 (x,y,z) or csv2 (y,z). The laser plane is sensor x = 0.
void WriteProfiles(const Cell& c, const fs::path& dir, const std::string& kind) {
  for (size_t i = 0; i < c.profiles.size(); ++i) {
    const auto& pts = c.profiles[i];
    const std::string stem = (dir / ("scan_" + std::to_string(i + 1))).string();
    std::string t;
    if (kind == "yaml" || kind == "xml") {
      std::string data;
      for (const auto& p : pts) data += " 0. " + Number(p[0]) + " " + Number(p[1]);
      if (kind == "yaml") {
        std::string comma;
        for (const auto& p : pts)
          comma += (comma.empty() ? "" : ", ") + std::string("0., ") + Number(p[0]) + ", " +
                   Number(p[1]);
        t = "%YAML:1.0\n---\nprofile: !!opencv-matrix\n   rows: " + std::to_string(pts.size()) +
            "\n   cols: 3\n   dt: d\n   data: [ " + comma + " ]\n";
      } else {
        t = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<profile type_id=\"opencv-matrix\">\n"
            "  <rows>" +
            std::to_string(pts.size()) +
            "</rows>\n  <cols>3</cols>\n  <dt>d</dt>\n"
            "  <data>" +
            data + "</data></profile>\n</opencv_storage>\n";
      }
      WriteText(stem + "." + kind, t);
    } else if (kind == "seq") {
      t = "%YAML:1.0\nscan_line:\n";
      for (const auto& p : pts) t += "   - [ 0., " + Number(p[0]) + ", " + Number(p[1]) + " ]\n";
      WriteText(stem + ".yml", t);
    } else {
      t = kind == "csv3" ? "x,y,z\n" : "y,z\n";
      for (const auto& p : pts) {
        t += (kind == "csv3" ? "0," : "") + Number(p[0]) + "," + Number(p[1]) + "\n";
      }
      WriteText(stem + ".csv", t);
    }
  }
}

std::string Join(const std::vector<double>& v, const std::string& separator) {
  std::string s;
  for (size_t k = 0; k < v.size(); ++k) s += (k ? separator : "") + Number(v[k]);
  return s;
}

// A simulated cell written as `format`'s robot program (in its controller's convention),
// with its profiles in one of the profile formats, then `spherecal import`ed.
fs::path Imported(const std::string& format) {
  const fs::path dir = Root() / ("imported_" + format);
  if (fs::exists(dir / "session.json")) return dir;
  struct Spec {
    std::string convention, units, pose_file, profiles;
  };
  static const std::map<std::string, Spec> specs = {
      {"fanuc", {"fanuc_xyzwpr", "mm", "cell.ls", "yaml"}},
      {"kuka", {"kuka_xyzabc", "mm", "cell.dat", "xml"}},
      {"abb", {"xyz_quat_wxyz", "mm", "cell.mod", "csv3"}},
      {"ur", {"xyz_rotvec", "m", "cell.script", "seq"}},
      {"rtde", {"xyz_rotvec", "m", "rtde.csv", "csv2"}},
      {"csv", {"xyz_quat_wxyz", "mm", "poses.csv", "csv2"}},
  };
  const Spec& spec = specs.at(format);
  const Cell c =
      ReadCell(Simulated("cell_" + format, "--seed 11 --background --convention " +
                                               spec.convention + " --units " + spec.units));
  const size_t n = c.poses.size();
  std::ostringstream s;
  if (format == "fanuc") {
    s << "/PROG  CELL\n/ATTR\n/MN\n";
    for (size_t i = 0; i < n; ++i) s << "  " << i + 1 << ":L P[" << i + 1 << "] 100mm/sec FINE ;\n";
    s << "/POS\n";
    for (size_t i = 0; i < n; ++i) {
      const auto& v = c.poses[i];
      s << "P[" << i + 1 << "]{\n   GP1:\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\n"
        << "\tX = " << Number(v[0]) << " mm,\tY = " << Number(v[1]) << " mm,\tZ = " << Number(v[2])
        << " mm,\n\tW = " << Number(v[3]) << " deg,\tP = " << Number(v[4])
        << " deg,\tR = " << Number(v[5]) << " deg\n};\n";
    }
    s << "/END\n";
  } else if (format == "kuka") {
    s << "DEFDAT CELL\n";
    for (size_t i = 0; i < n; ++i) {
      const auto& v = c.poses[i];
      s << "DECL E6POS XP" << i + 1 << "={X " << Number(v[0]) << ",Y " << Number(v[1]) << ",Z "
        << Number(v[2]) << ",A " << Number(v[3]) << ",B " << Number(v[4]) << ",C " << Number(v[5])
        << ",S 6,T 27}\n";
    }
    s << "ENDDAT\n";
  } else if (format == "abb") {
    s << "MODULE Cell\n";
    for (size_t i = 0; i < n; ++i) {
      const auto& v = c.poses[i];
      s << "  CONST robtarget p" << i + 1 << ":=[[" << Join({v[0], v[1], v[2]}, ",") << "],["
        << Join({v[3], v[4], v[5], v[6]}, ",") << "],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n";
    }
    s << "  PROC main()\n";
    for (size_t i = 0; i < n; ++i) s << "    MoveL p" << i + 1 << ", v100, fine, tool0;\n";
    s << "  ENDPROC\nENDMODULE\n";
  } else if (format == "ur") {
    s << "def cell():\n";
    for (size_t i = 0; i < n; ++i) {
      s << "  global Waypoint_" << i + 1 << "_p=p[" << Join(c.poses[i], ", ") << "]\n";
    }
    for (size_t i = 0; i < n; ++i) s << "  movel(Waypoint_" << i + 1 << "_p, a=1.2, v=0.25)\n";
    s << "end\n";
  } else if (format == "rtde") {
    s << "timestamp";
    for (int k = 0; k < 6; ++k) s << " actual_TCP_pose_" << k;
    s << "\n";
    for (size_t i = 0; i < n; ++i) s << 1736935200 + i << ".5 " << Join(c.poses[i], " ") << "\n";
  } else {
    s << "id;x;y;z;qw;qx;qy;qz\n";
    for (size_t i = 0; i < n; ++i) s << "P" << i + 1 << ";" << Join(c.poses[i], ";") << "\n";
  }
  const fs::path input = Root() / ("input_" + format);
  WriteText(input / spec.pose_file, s.str());
  WriteProfiles(c, input / "profiles", spec.profiles);
  const double radius_mm =
      c.session["sphere"]["radius"].get<double>() * (spec.units == "m" ? 1000.0 : 1.0);
  const Outcome r =
      Spherecal("import --poses " + (input / spec.pose_file).string() + " --profiles " +
                (input / "profiles").string() + " --radius " + Number(radius_mm) +
                " --profile-units " + spec.units + " --out " + dir.string());
  EXPECT_EQ(r.status, 0) << format << "\n" << r.err << r.out;
  Coverage ignored;
  ScanText("import stdout", r.out, &ignored);
  ScanText((dir / "session.json").string(), Slurp(dir / "session.json"), &ignored);
  return dir;
}

// A fixture pose file of tests/fixtures/import/ with as many of the sample session's profiles
// as it has poses, imported (its poses are few and not a calibration: calibrate may refuse).
fs::path ImportedFixture(const std::string& file, const std::string& flags) {
  const fs::path dir = Root() / ("fixture_" + fs::path(file).stem().string());
  if (fs::exists(dir / "session.json")) return dir;
  const Outcome list =
      Spherecal("import --poses " + (kFixtures / file).string() + " --list " + flags);
  EXPECT_EQ(list.status, 0) << list.err;
  size_t n = 0;
  for (const char* key : {"motion order (", "declaration order ("}) {
    const size_t at = list.out.find(key);
    if (at != std::string::npos && n == 0) n = std::stoul(list.out.substr(at + std::strlen(key)));
  }
  EXPECT_GT(n, 0u) << list.out;
  Cell c = ReadCell(kSample);
  c.profiles.resize(n);
  const fs::path profiles = Root() / ("input_fixture_" + fs::path(file).stem().string());
  WriteProfiles(c, profiles, "csv2");
  const Outcome r =
      Spherecal("import --poses " + (kFixtures / file).string() + " --profiles " +
                profiles.string() + " --radius 34.75 --out " + dir.string() + " " + flags);
  EXPECT_EQ(r.status, 0) << file << "\n" << r.err;
  return dir;
}

// Every session of the scan, made on first use.
fs::path SessionFolder(const std::string& name) {
  static const std::map<std::string, std::function<fs::path()>> sessions = {
      {"sample", [] { return kSample; }},
      {"default", [] { return Simulated("default", "--seed 21"); }},
      {"noise_free", [] { return Simulated("noise_free", "--seed 22 --noise-free"); }},
      {"outliers", [] { return Simulated("outliers", "--seed 23 --outliers 0.3"); }},
      {"background",
       [] { return Simulated("background", "--seed 24 --background --outliers 0.05"); }},
      {"record_side", [] { return Simulated("record_side", "--seed 25 --record-side"); }},
      {"arbitrary", [] { return Simulated("arbitrary", "--seed 26 --extra-orientations 12"); }},
      {"robot_dominated",
       [] {
         return Simulated("robot_dominated",
                          "--seed 27 --sensor-noise 0.01 --robot-repeatability 0.03 "
                          "--robot-error 0.25 --robot-orientation-error 0.01");
       }},
      {"matrix", [] { return Simulated("matrix", "--seed 31 --convention matrix"); }},
      {"quat_m",
       [] { return Simulated("quat_m", "--seed 32 --convention xyz_quat_wxyz --units m"); }},
      {"rotvec_m",
       [] { return Simulated("rotvec_m", "--seed 33 --convention xyz_rotvec --units m"); }},
      {"kuka_xz",
       [] {
         return Simulated("kuka_xz", "--seed 34 --convention kuka_xyzabc --profile-axes x,z");
       }},
      {"fanuc_zy",
       [] {
         return Simulated("fanuc_zy", "--seed 35 --convention fanuc_xyzwpr --profile-axes z,y");
       }},
      {"staubli",
       [] {
         return Simulated("staubli", "--seed 36 --convention staubli_xyzrxryrz --background");
       }},
      {"imported_fanuc", [] { return Imported("fanuc"); }},
      {"imported_kuka", [] { return Imported("kuka"); }},
      {"imported_abb", [] { return Imported("abb"); }},
      {"imported_ur", [] { return Imported("ur"); }},
      {"imported_rtde", [] { return Imported("rtde"); }},
      {"imported_csv", [] { return Imported("csv"); }},
      {"fixture_fanuc", [] { return ImportedFixture("fanuc_sphere.ls", ""); }},
      {"fixture_kuka", [] { return ImportedFixture("kuka_sphere.dat", ""); }},
      {"fixture_abb", [] { return ImportedFixture("abb_sphere.mod", ""); }},
      {"fixture_ur_script", [] { return ImportedFixture("ur_sphere.script", ""); }},
      {"fixture_ur_lines", [] { return ImportedFixture("ur_poses.txt", ""); }},
      {"fixture_ur_rtde", [] { return ImportedFixture("ur_rtde.csv", ""); }},
      {"fixture_csv_kuka", [] { return ImportedFixture("poses_kuka.csv", ""); }},
      {"fixture_csv_quat", [] { return ImportedFixture("poses_quat_semicolon.csv", ""); }},
      {"fixture_csv_rotvec",
       [] { return ImportedFixture("poses_rotvec.csv", "--convention xyz_rotvec"); }},
  };
  return sessions.at(name)();
}

// ------------------------------------------------------------------------ calibrate scans

struct ScanRun {
  std::string session;
  std::string options;
  bool may_be_impossible = false;  // The fixtures: a few poses, not a calibration.
};

std::vector<ScanRun> ScanRuns() {
  std::vector<ScanRun> runs;
  for (const char* s :
       {"sample",        "default",      "noise_free",      "outliers",      "background",
        "record_side",   "arbitrary",    "robot_dominated", "matrix",        "quat_m",
        "rotvec_m",      "kuka_xz",      "fanuc_zy",        "staubli",       "imported_fanuc",
        "imported_kuka", "imported_abb", "imported_ur",     "imported_rtde", "imported_csv"}) {
    runs.push_back({s, ""});
  }
  for (const char* s : {"sample", "noise_free", "outliers", "background", "arbitrary"}) {
    for (const char* o : {"--method paper", "--method closed_form", "--method joint",
                          "--window paper", "--window 0.85,0.95", "--estimate-radius",
                          "--method joint --estimate-radius", "--robot-accuracy 0.2,0.05"}) {
      runs.push_back({s, o});
    }
  }
  for (const char* s : {"record_side", "robot_dominated", "staubli", "rotvec_m", "imported_ur"}) {
    for (const char* o : {"--method paper --window paper", "--method closed_form",
                          "--method joint --window 0.5,0.97"}) {
      runs.push_back({s, o});
    }
  }
  for (const char* s :
       {"fixture_fanuc", "fixture_kuka", "fixture_abb", "fixture_ur_script", "fixture_ur_lines",
        "fixture_ur_rtde", "fixture_csv_kuka", "fixture_csv_quat", "fixture_csv_rotvec"}) {
    runs.push_back({s, "", true});
    runs.push_back({s, "--method closed_form", true});
  }
  return runs;
}

std::string RunName(const ScanRun& r) {
  std::string name = r.session + (r.options.empty() ? "" : "_" + r.options);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class OutputScan : public ::testing::TestWithParam<size_t> {};

TEST_P(OutputScan, CalibrateWritesNoNanOrInf) {
  const ScanRun run = ScanRuns()[GetParam()];
  const fs::path session = SessionFolder(run.session);
  ASSERT_TRUE(fs::exists(session / "session.json"));
  const fs::path out = Root() / ("out_" + RunName(run));
  fs::create_directories(out);
  const Outcome r =
      Spherecal("calibrate " + session.string() + " -o " + (out / "result.json").string() +
                " --opencv-yaml " + (out / "hand_eye.yaml").string() + " --samples-csv " +
                (out / "samples.csv").string() + " " + run.options);
  Coverage coverage;
  if (run.may_be_impossible && r.status == 3) {
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("calibration impossible: "), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(out));
    ScanText("stderr", r.err, &coverage);
  } else {
    ASSERT_EQ(r.status, 0) << run.options << "\n" << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_TRUE(fs::exists(out / "result.json") && fs::exists(out / "hand_eye.yaml") &&
                fs::exists(out / "samples.csv"));
    ScanFolder(out, &coverage);
    ScanText("stdout", r.out, &coverage);
    // The numbers are numbers: result.json parses, and every number in it is finite.
    const json result = json::parse(Slurp(out / "result.json"));
    std::function<void(const json&, const std::string&)> finite = [&](const json& j,
                                                                      const std::string& at) {
      if (j.is_number()) {
        EXPECT_TRUE(std::isfinite(j.get<double>())) << at;
      }
      if (j.is_structured()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
          finite(*it, at + "/" + (j.is_object() ? it.key() : std::string("[]")));
        }
      }
    };
    finite(result, "result.json");
  }
  std::printf("[ scanned  ] %s %s: %d files, %ld lines\n", run.session.c_str(), run.options.c_str(),
              coverage.files, coverage.lines);
}

INSTANTIATE_TEST_SUITE_P(Sessions, OutputScan, ::testing::Range<size_t>(0, ScanRuns().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           return RunName(ScanRuns()[info.param]);
                         });

TEST(OutputScanTokens, FindsEverySpellingAndOnlyWholeTokens) {
  for (const char* bad : {"nan", "-nan", "NaN", "x: inf", "[1, -Infinity]", "1.#INF", "+inf,",
                          "\"r\": NAN", "-nan(ind)"}) {
    EXPECT_FALSE(NonFiniteToken(bad).empty()) << bad;
  }
  for (const char* good : {"nanometre", "info", "infinite", "banana", "Finland", "1e-5", "sin",
                           "max_nan_count", "inference"}) {
    EXPECT_TRUE(NonFiniteToken(good).empty()) << good;
  }
}

// `report --result`: rendering is slow, so on two sessions; it writes PNGs only.
TEST(OutputScanReport, ReportFromResultWritesOnlyPngs) {
  for (const char* name : {"sample", "imported_kuka"}) {
    const fs::path session = SessionFolder(name);
    const fs::path out = Root() / (std::string("report_") + name);
    fs::create_directories(out);
    const Outcome cal =
        Spherecal("calibrate " + session.string() + " -o " + (out / "result.json").string());
    ASSERT_EQ(cal.status, 0) << cal.err;
    const Outcome r =
        Spherecal("report " + session.string() + " --result " + (out / "result.json").string() +
                  " -o " + (out / "report.png").string() + " --size 960x540 --outliers 3");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(IsPng(out / "report.png"));
    EXPECT_TRUE(IsPng(out / "report-outliers.png"));
    Coverage coverage;
    ScanFolder(out, &coverage);  // result.json; the PNGs are skipped.
    ScanText("stdout", r.out, &coverage);
    EXPECT_EQ(coverage.files, 2);
  }
}

// ------------------------------------------------------------------------ numerical faults

// A copy of a session with session.json and profiles changed by `edit`.
fs::path Broken(const std::string& name, const fs::path& from,
                const std::function<void(json*, const fs::path&)>& edit) {
  const fs::path dir = Root() / ("fault_" + name);
  fs::remove_all(dir);
  fs::copy(from, dir, fs::copy_options::recursive);
  json s = json::parse(Slurp(dir / "session.json"));
  edit(&s, dir);
  WriteText(dir / "session.json", s.dump(1));
  return dir;
}

struct Fault {
  std::string name;
  std::function<fs::path()> session;
  std::string options;
  std::string reason;  // A substring of the one line on stderr.
};

std::vector<Fault> Faults() {
  auto keep_groups = [](const std::string& groups) {
    return [groups](json* s, const fs::path&) {
      json kept = json::array();
      for (const json& x : (*s)["samples"]) {
        if (groups.find(x["group"].get<std::string>()) != std::string::npos) kept.push_back(x);
      }
      (*s)["samples"] = kept;
    };
  };
  auto each_profile = [](const std::function<std::string(size_t)>& text) {
    return [text](json* s, const fs::path& dir) {
      for (size_t i = 0; i < (*s)["samples"].size(); ++i) {
        WriteText(dir / (*s)["samples"][i]["profile"].get<std::string>(), text(i));
      }
    };
  };
  auto straight = [](size_t) {
    std::string t = "y,z\n";
    for (int k = 0; k < 80; ++k) t += Number(-20 + 0.5 * k) + "," + Number(250 + 0.1 * k) + "\n";
    return t;
  };
  auto one_point = [](size_t) {
    std::string t = "y,z\n";
    for (int k = 0; k < 60; ++k) t += "1.5,250\n";
    return t;
  };
  return {
      {"window_rejects_every_sample", [] { return SessionFolder("noise_free"); }, "--window 0,0.05",
       "the r/R window [0.00, 0.05] leaves 0 samples"},
      {"window_rejects_every_sample_paper", [] { return SessionFolder("default"); },
       "--method paper --window 0,0.05", "the r/R window [0.00, 0.05] leaves 0 samples"},
      {"rotation_about_one_axis",
       [=] { return Broken("one_axis_xy", SessionFolder("default"), keep_groups("xy")); }, "",
       "every orientation change is a rotation about one axis"},
      {"rotation_about_one_axis_joint",
       [=] { return Broken("one_axis_xz", SessionFolder("default"), keep_groups("xz")); },
       "--method joint", "rotation about one axis"},
      {"every_arc_is_a_straight_line",
       [=] { return Broken("straight", SessionFolder("default"), each_profile(straight)); }, "",
       "only 0 usable samples"},
      {"every_arc_is_one_point",
       [=] { return Broken("one_point", SessionFolder("default"), each_profile(one_point)); },
       "--estimate-radius", "only 0 usable samples"},
      {"radius_far_too_small",
       [=] {
         return Broken("small_radius", SessionFolder("default"),
                       [](json* s, const fs::path&) { (*s)["sphere"]["radius"] = 5.0; });
       },
       "", "only 0 usable samples"},
      {"closed_form_rank_deficient",
       [=] {
         return Broken("same_profile", SessionFolder("default"), [](json* s, const fs::path& d) {
           const std::string first = Slurp(d / (*s)["samples"][0]["profile"].get<std::string>());
           for (const json& x : (*s)["samples"])
             WriteText(d / x["profile"].get<std::string>(), first);
         });
       },
       "--method closed_form", "the poses do not determine the hand-eye (rank"},
      {"paper_without_translation_groups",
       [=] {
         return Broken("no_groups", SessionFolder("arbitrary"), [](json* s, const fs::path&) {
           json kept = json::array();
           for (json x : (*s)["samples"]) {
             if (x.contains("group") && x["group"] != "x" && x["group"] != "y" &&
                 x["group"] != "z") {
               kept.push_back(x);
             }
           }
           (*s)["samples"] = kept;
         });
       },
       "--method paper", "the paper method needs translation groups"},
      {"three_samples",
       [=] {
         return Broken("three", SessionFolder("default"), [](json* s, const fs::path&) {
           (*s)["samples"] = {(*s)["samples"][0], (*s)["samples"][10], (*s)["samples"][20]};
         });
       },
       "", "only 3 usable samples"},
      {"radius_40_percent_too_small",
       [=] {
         return Broken("radius_06", SessionFolder("default"), [](json* s, const fs::path&) {
           (*s)["sphere"]["radius"] = (*s)["sphere"]["radius"].get<double>() * 0.6;
         });
       },
       "", "the sphere centres of the used samples disagree (median dD"},
      {"solver_not_converged_eiv", [] { return SessionFolder("default"); }, "--max-iterations 2",
       "the errors-in-variables solve did not converge within 2 iterations"},
      {"solver_not_converged_joint", [] { return SessionFolder("default"); },
       "--method joint --max-iterations 1",
       "the joint point fit did not converge within 1 iteration "},
  };
}

class NumericalFault : public ::testing::TestWithParam<size_t> {};

TEST_P(NumericalFault, Exit3WithTheReasonAndNoOutput) {
  const Fault f = Faults()[GetParam()];
  const fs::path session = f.session();
  const fs::path out = Root() / ("out_fault_" + f.name);
  fs::create_directories(out);
  const Outcome r =
      Spherecal("calibrate " + session.string() + " -o " + (out / "result.json").string() +
                " --opencv-yaml " + (out / "hand_eye.yaml").string() + " --samples-csv " +
                (out / "samples.csv").string() + " " + f.options);
  EXPECT_EQ(r.status, 3) << r.err << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("calibration impossible: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(f.reason), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(out)) << "an output was written";
  Coverage coverage;
  ScanText("stderr", r.err, &coverage);
  ScanText("stdout", r.out, &coverage);
}

INSTANTIATE_TEST_SUITE_P(Faults, NumericalFault, ::testing::Range<size_t>(0, Faults().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           return Faults()[info.param].name;
                         });

}  // namespace
