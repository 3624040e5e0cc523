// Every malformed input of tests/corpus/ (written by scripts/make-corpus.py): exit status 2,
// one line on stderr naming the file and the field or line, no output file, and the input
// byte-for-byte unchanged. Under the asan preset the same test runs the sanitized executable.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

namespace {
namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(SPHERECAL_SOURCE_DIR) / "tests" / "corpus";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (e.is_symlink()) {
      files[rel] = "link:" + fs::read_symlink(e.path()).string();
    } else if (e.is_regular_file()) {
      files[rel] = Slurp(e.path());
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

std::vector<std::string> CaseNames() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CorpusTest, HasAtLeastSixtyCases) { EXPECT_GE(CaseNames().size(), 60u); }

class CorpusCase : public ::testing::TestWithParam<std::string> {};

TEST_P(CorpusCase, Exit2OneLineNoOutputInputUnchanged) {
  const fs::path source = kCorpus / GetParam();
  const fs::path scratch = fs::temp_directory_path() /
                           ("spherecal_corpus_" + std::to_string(::getpid()) + "_" + GetParam());
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  if (fs::exists(source / "session")) {
    fs::copy(source / "session", scratch / "session",
             fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  }
  const auto before = Snapshot(scratch / "session");
  std::string args = Trimmed(Slurp(source / "args"));
  ReplaceAll(&args, "{session}", (scratch / "session").string());
  ReplaceAll(&args, "{out}", (scratch / "out").string());
  ReplaceAll(&args, "{case}", scratch.string());
  const fs::path err = scratch / "stderr.txt";
  const std::string command =
      std::string(SPHERECAL_EXE) + " " + args + " >/dev/null 2>" + err.string() + " </dev/null";
  const int raw = std::system(command.c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  const std::string message = Slurp(err);
  const std::string expect = Trimmed(Slurp(source / "expect"));

  EXPECT_EQ(status, 2) << args << "\n" << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_NE(message.find(expect), std::string::npos)
      << "stderr: " << message << "expected: " << expect;
  EXPECT_TRUE(fs::is_empty(scratch / "out")) << "an output was written";
  EXPECT_EQ(Snapshot(scratch / "session"), before) << "the input changed";
  fs::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(Corpus, CorpusCase, ::testing::ValuesIn(CaseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
