// Every malformed input of tests/corpus/ (written by scripts/make-corpus.py), and the large or
// special ones made here at run time (a 2 GB file, 10^7 points, 10^5 samples, FIFOs, link
// loops): exit status 2, one line on stderr naming the file and the field or line, no file or
// folder written anywhere, and the input byte-for-byte unchanged. The valid inputs the cases
// break (tests/corpus/_valid/) must be accepted. Under the asan preset the same test runs the
// sanitized executable.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

namespace {
namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(SPHERECAL_SOURCE_DIR) / "tests" / "corpus";
const fs::path kValid = kCorpus / "_valid";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A large file's size and its first and last 64 KiB (the 2 GB cases are sparse: reading them
// whole would take seconds and gigabytes).
std::string Fingerprint(const fs::path& p) {
  const std::uintmax_t size = fs::file_size(p);
  if (size <= (64u << 20)) return Slurp(p);
  std::ifstream in(p, std::ios::binary);
  std::string head(1 << 16, '\0'), tail(1 << 16, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  in.seekg(static_cast<std::streamoff>(size - tail.size()));
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  return "size " + std::to_string(size) + ":" + head + tail;
}

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Every entry under `dir` (links not followed) with its kind and content.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(fs::symlink_status(dir))) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = e.path().lexically_relative(dir).string();
    const fs::file_status status = e.symlink_status();
    if (fs::is_symlink(status)) {
      files[rel] = "link:" + fs::read_symlink(e.path()).string();
    } else if (fs::is_regular_file(status)) {
      files[rel] = Fingerprint(e.path());
    } else if (fs::is_fifo(status)) {
      files[rel] = "fifo";
    } else {
      files[rel] = "dir";
    }
  }
  return files;
}

void ReplaceAll(std::string* s, const std::string& from, const std::string& to) {
  for (size_t pos = 0; (pos = s->find(from, pos)) != std::string::npos; pos += to.size()) {
    s->replace(pos, from.size(), to);
  }
}

std::vector<std::string> CaseNames(const fs::path& root) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name[0] != '_') names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// A case's scratch folder: {case}; its session/ and input/ are the inputs, out/ is empty.
fs::path MakeScratch(const std::string& name) {
  const fs::path scratch =
      fs::temp_directory_path() / ("spherecal_corpus_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  return scratch;
}

// Copies a folder as it is: links as links (a link loop too), never followed.
void CopyTree(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::path target = to / e.path().filename();
    const fs::file_status status = e.symlink_status();
    if (fs::is_symlink(status)) {
      fs::create_symlink(fs::read_symlink(e.path()), target);
    } else if (fs::is_directory(status)) {
      CopyTree(e.path(), target);
    } else {
      fs::copy_file(e.path(), target);
    }
  }
}

void CopyInputs(const fs::path& source, const fs::path& scratch) {
  for (const char* folder : {"session", "input"}) {
    if (fs::exists(source / folder)) CopyTree(source / folder, scratch / folder);
  }
}

struct Outcome {
  int status = -1;
  std::string err;
};

// Runs spherecal with `args` ({session}, {input}, {out}, {case} replaced), stdin empty, stdout
// discarded, stderr kept outside the scratch folder; killed after 300 s (a FIFO must not hang).
Outcome RunSpherecal(std::string args, const fs::path& scratch) {
  ReplaceAll(&args, "{session}", (scratch / "session").string());
  ReplaceAll(&args, "{input}", (scratch / "input").string());
  ReplaceAll(&args, "{out}", (scratch / "out").string());
  ReplaceAll(&args, "{case}", scratch.string());
  const std::string err = scratch.string() + ".stderr";
  const std::string command = "timeout 300 " + std::string(SPHERECAL_EXE) + " " + args +
                              " >/dev/null 2>" + err + " </dev/null";
  const int raw = std::system(command.c_str());
  Outcome r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.err = Slurp(err);
  fs::remove(err);
  return r;
}

// The four assertions of issue #7 for one case, in its prepared scratch folder.
void ExpectRefused(const fs::path& scratch, const std::string& args, const std::string& expect) {
  const auto before = Snapshot(scratch);
  const Outcome r = RunSpherecal(args, scratch);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << "stderr: " << r.err << "expected: " << expect;
  EXPECT_TRUE(fs::is_empty(scratch / "out")) << "an output was written";
  EXPECT_EQ(Snapshot(scratch), before) << "a file was written or the input changed";
}

TEST(CorpusTest, HasAtLeastSixtyCases) { EXPECT_GE(CaseNames(kCorpus).size(), 60u); }

class CorpusCase : public ::testing::TestWithParam<std::string> {};

TEST_P(CorpusCase, Exit2OneLineNoOutputInputUnchanged) {
  const fs::path source = kCorpus / GetParam();
  const fs::path scratch = MakeScratch(GetParam());
  CopyInputs(source, scratch);
  ExpectRefused(scratch, Trimmed(Slurp(source / "args")), Trimmed(Slurp(source / "expect")));
  fs::remove_all(scratch);
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, CorpusCase, ::testing::ValuesIn(CaseNames(kCorpus)), TestName);

// The inputs the cases break are valid: each is accepted and the input left unchanged.
class ValidCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ValidCase, IsAccepted) {
  const fs::path source = kValid / GetParam();
  const fs::path scratch = MakeScratch("valid_" + GetParam());
  CopyInputs(source, scratch);
  const auto inputs = [&] {
    auto all = Snapshot(scratch);
    for (auto it = all.begin(); it != all.end();) {
      it = it->first.rfind("out", 0) == 0 ? all.erase(it) : std::next(it);
    }
    return all;
  };
  const auto before = inputs();
  const Outcome r = RunSpherecal(Trimmed(Slurp(source / "args")), scratch);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(inputs(), before);
  if (fs::exists(source / "input")) {
    EXPECT_TRUE(fs::exists(scratch / "out" / "session" / "session.json"));
  }
  fs::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(Valid, ValidCase, ::testing::ValuesIn(CaseNames(kValid)), TestName);

// Cases too large to store, or made of things git cannot hold (FIFOs), built at run time from
// the valid inputs: the session, and the KUKA data list with CSV or YAML profiles.
struct Generated {
  std::string name;
  std::string base;  // The _valid/ folder to start from.
  std::function<void(const fs::path& scratch)> make;
  std::string args;  // Empty: the base's.
  std::string expect;
  // Permissions that only bind a user other than root (an unreadable file, a folder that cannot
  // be written): skipped as root; the CorpusAsUser test runs this binary as user nobody.
  bool as_user = false;
};

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

// A sparse file of 2 GiB: no disk space used, but its size is what a reader sees first.
void MakeSparse(const fs::path& p) {
  fs::remove(p);
  WriteText(p, "y,z\n");
  fs::resize_file(p, std::uintmax_t{2} << 30);
}

void MakeFifo(const fs::path& p) {
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
}

// A profile CSV of n lines "1.5,2.5" after a header.
void MakeLongProfile(const fs::path& p, size_t n, const std::string& header) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << header << "\n";
  const std::string line = "1.5,2.5\n";
  std::string block;
  for (int k = 0; k < 10000; ++k) block += line;
  for (size_t k = 0; k < n / 10000; ++k) out << block;
}

// session.json with `n` samples, all measuring profiles/x01.csv.
std::string ManySamples(size_t n) {
  std::string s =
      "{\"format\": \"spherecal-session/1\", \"units\": \"mm\", \"sphere\": {\"radius\": 34.75},"
      " \"pose_convention\": \"kuka_xyzabc\", \"samples\": [\n";
  for (size_t i = 0; i < n; ++i) {
    s += std::string(i ? ",\n" : "") + "{\"id\": \"s" + std::to_string(i) +
         "\", \"pose\": [1180, -10, 700, 12, -3, 178], \"profile\": \"profiles/x01.csv\"}";
  }
  return s + "]}\n";
}

// The bundled sample session (one that calibrates) as the case's session/.
void UseSampleSession(const fs::path& scratch) {
  fs::remove_all(scratch / "session");
  CopyTree(fs::path(SPHERECAL_SOURCE_DIR) / "resources" / "sample-session", scratch / "session");
}

std::vector<Generated> GeneratedCases() {
  const std::string import_args =
      "import --poses {input}/poses.dat --profiles {input}/profiles --radius 34.75 --out "
      "{out}/session";
  const auto mode = [](const fs::path& p, fs::perms perms) {
    fs::permissions(p, perms, fs::perm_options::replace);
  };
  const std::string calibrate_args = "calibrate {session} -o {out}/r.json";
  return {
      {"user_session_json_unreadable", "session",
       [=](const fs::path& s) { mode(s / "session/session.json", fs::perms::none); },
       calibrate_args, "session.json: cannot be read (permission denied)", true},
      {"user_session_profile_unreadable", "session",
       [=](const fs::path& s) { mode(s / "session/profiles/x02.csv", fs::perms::none); },
       calibrate_args, "x02.csv: cannot be read (permission denied)", true},
      {"user_calibrate_output_folder_read_only", "session",
       [=](const fs::path& s) {
         UseSampleSession(s);
         mode(s / "out", fs::perms::owner_read | fs::perms::owner_exec);
       },
       calibrate_args, "out/r.json: cannot create a temporary file in", true},
      {"user_report_output_folder_read_only", "session",
       [=](const fs::path& s) {
         UseSampleSession(s);
         mode(s / "out", fs::perms::owner_read | fs::perms::owner_exec);
       },
       "report {session} -o {out}/report.png", "out/report.png: cannot create a temporary file in",
       true},
      {"user_import_poses_unreadable", "kuka-csv",
       [=](const fs::path& s) { mode(s / "input/poses.dat", fs::perms::none); }, import_args,
       "poses.dat: cannot be read (permission denied)", true},
      {"user_import_profile_unreadable", "kuka-csv",
       [=](const fs::path& s) { mode(s / "input/profiles/p3.csv", fs::perms::none); }, import_args,
       "p3.csv: cannot be read (permission denied)", true},
      {"user_import_output_folder_read_only", "kuka-csv",
       [=](const fs::path& s) { mode(s / "out", fs::perms::owner_read | fs::perms::owner_exec); },
       import_args, "out/session': cannot create a staging folder in", true},
      {"session_json_2gb", "session",
       [](const fs::path& s) { MakeSparse(s / "session/session.json"); }, "",
       "session.json: 2147483648 bytes exceeds the limit of 64 MiB (raise it with --max-file-mib)"},
      {"session_profile_2gb", "session",
       [](const fs::path& s) { MakeSparse(s / "session/profiles/x02.csv"); }, "",
       "x02.csv: 2147483648 bytes exceeds the limit of 256 MiB (raise it with --max-profile-mib)"},
      {"session_profile_1e7_points", "session",
       [](const fs::path& s) { MakeLongProfile(s / "session/profiles/y01.csv", 10000000, "y,z"); },
       "", "y01.csv:1000002: more than 1000000 points, the limit (raise it with --max-points)"},
      {"session_1e5_plus_1_samples", "session",
       [](const fs::path& s) { WriteText(s / "session/session.json", ManySamples(100001)); }, "",
       "session.json: samples: 100001 samples exceed the limit of 100000 (raise it with "
       "--max-samples)"},
      {"session_json_fifo", "session",
       [](const fs::path& s) { MakeFifo(s / "session/session.json"); }, "",
       "session.json: not found or not a regular file"},
      {"session_profile_fifo", "session",
       [](const fs::path& s) { MakeFifo(s / "session/profiles/x03.csv"); },
       "calibrate {session} -o {out}/r.json",
       "session.json: samples[2].profile: 'profiles/x03.csv' is not a regular file"},
      {"session_folder_link_loop", "session",
       [](const fs::path& s) {
         fs::remove_all(s / "session");
         fs::create_directory_symlink("session", s / "session");
       },
       "", "session.json: not found or not a regular file"},
      {"import_poses_2gb", "kuka-csv", [](const fs::path& s) { MakeSparse(s / "input/poses.dat"); },
       import_args,
       "poses.dat: 2147483648 bytes exceeds the limit of 64 MiB (raise it with --max-file-mib)"},
      {"import_poses_fifo", "kuka-csv", [](const fs::path& s) { MakeFifo(s / "input/poses.dat"); },
       import_args, "poses.dat: not found or not a regular file"},
      {"import_profile_2gb", "kuka-csv",
       [](const fs::path& s) { MakeSparse(s / "input/profiles/p4.csv"); }, import_args,
       "p4.csv: 2147483648 bytes exceeds the limit of 256 MiB (raise it with --max-profile-mib)"},
      {"import_yaml_profile_2gb", "kuka-yaml",
       [](const fs::path& s) { MakeSparse(s / "input/profiles/p4.yaml"); }, import_args,
       "p4.yaml: 2147483648 bytes exceeds the limit of 256 MiB (raise it with --max-profile-mib)"},
      {"import_profile_1e7_points", "kuka-csv",
       [](const fs::path& s) { MakeLongProfile(s / "input/profiles/p2.csv", 10000000, "y,z"); },
       import_args,
       "p2.csv:1000002: more than 1000000 points, the limit (raise it with --max-points)"},
      {"import_yaml_profile_1e7_points", "kuka-yaml",
       [](const fs::path& s) {
         std::ofstream out(s / "input/profiles/p2.yaml", std::ios::binary | std::ios::trunc);
         out << "%YAML:1.0\n---\nprofile: !!opencv-matrix\n   rows: 10000000\n   cols: 3\n"
                "   dt: d\n   data: [ ";
         std::string block;
         for (int k = 0; k < 10000; ++k) block += "0., 1.5, 250.,\n";
         for (int k = 0; k < 1000; ++k) out << block;
         out << "0. ]\n";
       },
       import_args,
       "p2.yaml: 30000013 values, more than 1000000 points of 3 coordinates, the limit (raise it "
       "with --max-points)"},
      {"import_profile_fifo", "kuka-csv",
       [](const fs::path& s) { MakeFifo(s / "input/profiles/p3.csv"); },
       "import --poses {input}/poses.dat --profiles {input}/profiles/p1.csv "
       "{input}/profiles/p2.csv "
       "{input}/profiles/p3.csv --radius 34.75 --out {out}/session",
       "p3.csv: not found"},
      {"import_profile_name_with_newline", "kuka-csv",
       [](const fs::path& s) {
         fs::remove(s / "input/profiles/p3.csv");
         WriteText(s / "input/profiles/p3\nx.csv", "y,z\n1,abc\n");
       },
       import_args, "p3\\nx.csv:2: column 2: expected a number"},
      {"import_1e5_plus_1_poses", "kuka-csv",
       [](const fs::path& s) {
         std::string t = "id,x,y,z,A,B,C\n";
         for (int i = 0; i < 100001; ++i) {
           t += "P" + std::to_string(i) + "," + std::to_string(1000 + i % 100) +
                ",0,700,12,-3,178\n";
         }
         WriteText(s / "input/poses.csv", t);
       },
       "import --poses {input}/poses.csv --profiles {input}/profiles --radius 34.75 --out "
       "{out}/session",
       "poses.csv: 100001 poses exceed the limit of 100000 samples (raise it with --max-samples)"},
  };
}

class GeneratedCase : public ::testing::TestWithParam<size_t> {};

TEST_P(GeneratedCase, Exit2OneLineNoOutputInputUnchanged) {
  const Generated c = GeneratedCases()[GetParam()];
  if (c.as_user && ::geteuid() == 0) {
    GTEST_SKIP() << "root ignores permissions; the CorpusAsUser test runs this as user nobody";
  }
  const fs::path scratch = MakeScratch(c.name);
  CopyInputs(kValid / c.base, scratch);
  c.make(scratch);
  ExpectRefused(scratch, c.args.empty() ? Trimmed(Slurp(kValid / c.base / "args")) : c.args,
                c.expect);
  if (c.as_user) {  // Readable and writable again, to be removed.
    for (const auto& e : fs::recursive_directory_iterator(scratch)) {
      if (!e.is_symlink()) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add);
    }
  }
  fs::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(Generated, GeneratedCase,
                         ::testing::Range<size_t>(0, GeneratedCases().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           return GeneratedCases()[info.param].name;
                         });

}  // namespace
