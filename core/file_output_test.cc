// No output may destroy data: folders replaced only when they hold a session and nothing else,
// staged beside the target, swapped in atomically (even under kill -9); devices written, not
// replaced; temporaries never follow a planted link.
#include "core/file_output.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/session_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Names in a folder (not recursive).
std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class FileOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("spherecal_file_output_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    cwd_ = fs::current_path();
  }
  void TearDown() override {
    fs::current_path(cwd_);
    fs::remove_all(root_);
  }
  // A small simulated session written at `dir`.
  static Session Small(int seed = 1) {
    SimulatorOptions o;
    o.seed = seed;
    Session s = Simulate(o).session;
    s.samples.resize(4);
    return s;
  }
  fs::path root_, cwd_;
};

TEST_F(FileOutputTest, ASessionFolderIsOneThatHoldsOnlyItsSession) {
  const fs::path dir = root_ / "s";
  WriteSession(Small(), dir, false, {{"truth.json", "{}"}});
  EXPECT_EQ(WhyNotASessionFolder(dir), "");
  Spit(dir / "review.json", "{}");
  Spit(dir / "review.json.corrupt-3", "x");
  EXPECT_EQ(WhyNotASessionFolder(dir), "");
  Spit(dir / "profiles" / "notes.txt", "mine");
  EXPECT_NE(WhyNotASessionFolder(dir).find("profiles/notes.txt"), std::string::npos)
      << WhyNotASessionFolder(dir);
  fs::remove(dir / "profiles" / "notes.txt");
  Spit(root_ / "thesis" / "thesis.tex", "\\documentclass{article}");
  EXPECT_NE(WhyNotASessionFolder(root_ / "thesis").find("no session.json"), std::string::npos);
  fs::create_directories(root_ / "empty");
  EXPECT_EQ(WhyNotASessionFolder(root_ / "empty"), "");
  Spit(root_ / "bad" / "session.json", "not json");
  EXPECT_NE(WhyNotASessionFolder(root_ / "bad"), "");
}

TEST_F(FileOutputTest, ForceNeverReplacesAFolderWithOtherFiles) {
  Spit(root_ / "thesis" / "thesis.tex", "chapter 1");
  EXPECT_THROW(WriteSession(Small(), root_ / "thesis", true), InputError);
  EXPECT_EQ(Slurp(root_ / "thesis" / "thesis.tex"), "chapter 1");

  const fs::path dir = root_ / "s";
  WriteSession(Small(), dir, false);
  Spit(dir / "my-notes.txt", "keep me");
  try {
    WriteSession(Small(2), dir, true);
    ADD_FAILURE() << "replaced a session folder holding another file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("my-notes.txt"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Slurp(dir / "my-notes.txt"), "keep me");
  EXPECT_TRUE(fs::exists(dir / "session.json"));
  EXPECT_EQ(Names(root_), (std::vector<std::string>{"s", "thesis"}));  // No staging left.
}

TEST_F(FileOutputTest, TheCurrentFolderAndItsParentsAreNeverReplaced) {
  const fs::path dir = root_ / "s";
  WriteSession(Small(), dir, false);
  Spit(dir / "mine.txt", "keep");
  fs::current_path(dir);
  for (const char* name : {".", "./", "../s/.", "..", "../.."}) {
    EXPECT_THROW(WriteSession(Small(2), name, true), InputError) << name;
  }
  fs::remove(dir / "mine.txt");  // Even a pure session is not replaced from inside it.
  EXPECT_THROW(WriteSession(Small(2), ".", true), InputError);
  fs::current_path(root_);
  EXPECT_TRUE(fs::exists(dir / "session.json"));
  EXPECT_EQ(Names(root_), (std::vector<std::string>{"s"}));
}

TEST_F(FileOutputTest, DotSlashNamesTheFolderAndStagesBesideIt) {
  const fs::path dir = root_ / "s";
  WriteSession(Small(1), dir, false);
  const std::string before = Slurp(dir / "session.json");
  WriteSession(Small(2), dir.string() + "/.", true);  // Was: staged inside, deleted with it.
  EXPECT_TRUE(fs::exists(dir / "session.json"));
  EXPECT_NE(Slurp(dir / "session.json"), before);
  EXPECT_NO_THROW(ReadSession(dir));
  EXPECT_EQ(Names(root_), (std::vector<std::string>{"s"}));
}

TEST_F(FileOutputTest, ReplacedFolderKeepsNormalPermissions) {
  const fs::path dir = root_ / "s";
  WriteSession(Small(), dir, false);
  struct stat st {};
  ASSERT_EQ(::stat(dir.c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0777 & ~mask);
}

// kill -9 at any instant of a replacement leaves the old session or the new one, complete,
// under the target's name.
TEST_F(FileOutputTest, KillDuringReplaceLeavesOneCompleteSession) {
  const fs::path dir = root_ / "s";
  SimulatorOptions o;
  const Session big = Simulate(o).session;  // 30 samples, ~60 files.
  WriteSession(big, dir, false);
  int killed_mid_way = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        for (;;) WriteSession(big, dir, true);
      } catch (...) {
        ::_exit(1);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(1000 + 1700 * round));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(fs::exists(dir / "session.json")) << "round " << round;
    const Session read = ReadSession(dir);
    EXPECT_EQ(read.samples.size(), big.samples.size()) << "round " << round;
    for (const auto& e : fs::directory_iterator(root_)) {
      killed_mid_way += e.path().filename() != "s";
    }
  }
  // Leftover staging folders are hidden and beside the target, never inside it.
  for (const auto& e : fs::directory_iterator(root_)) {
    const std::string name = e.path().filename().string();
    if (name != "s") {
      EXPECT_EQ(name.rfind(".s.spherecal-", 0), 0u) << name;
    }
  }
  EXPECT_EQ(WhyNotASessionFolder(dir), "");
  (void)killed_mid_way;
}

TEST_F(FileOutputTest, DevicesAreWrittenNotReplaced) {
  WriteFileAtomically("/dev/null", "result");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_THROW(WriteFileAtomically("/dev/full", "result"), InputError);
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_THROW(WriteFileAtomically("/dev/spherecal-new-file", "x"), InputError);
  EXPECT_FALSE(fs::exists("/dev/spherecal-new-file"));
  for (const auto& e : fs::directory_iterator("/dev")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST_F(FileOutputTest, AFifoWithoutAReaderIsAnErrorNotAHang) {
  const fs::path fifo = root_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(WriteFileAtomically(fifo, "x"), InputError);
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST_F(FileOutputTest, PlantedLinksAtOldTemporaryNamesAreNotFollowed) {
  const fs::path victim = root_ / "victim.csv";
  Spit(victim, "precious");
  // The names the old writers used, planted for this process and a few around it.
  for (int d = -2; d <= 2; ++d) {
    fs::create_symlink(victim, root_ / (".result.json.tmp-" + std::to_string(::getpid() + d)));
  }
  WriteFileAtomically(root_ / "result.json", "{}\n");
  EXPECT_EQ(Slurp(victim), "precious");
  EXPECT_EQ(Slurp(root_ / "result.json"), "{}\n");
}

TEST_F(FileOutputTest, LongNamesWithinNameMaxAreWritten) {
  const std::string name(250, 'r');
  WriteFileAtomically(root_ / name, "x");
  EXPECT_EQ(Slurp(root_ / name), "x");
  EXPECT_THROW(WriteFileAtomically(root_ / std::string(256, 'r'), "x"), InputError);
  const fs::path long_session = root_ / std::string(240, 's');
  WriteSession(Small(), long_session, false);
  WriteSession(Small(2), long_session, true);
  EXPECT_NO_THROW(ReadSession(long_session));
}

TEST_F(FileOutputTest, ASetIsWrittenWholeOrNotAtAll) {
  Spit(root_ / "a.json", "old a");
  fs::create_directories(root_ / "b.yaml");  // The second output cannot be written.
  OutputSet set;
  set.Add(root_ / "a.json", "new a");
  set.Add(root_ / "b.yaml", "new b");
  EXPECT_THROW(set.Commit(), InputError);
  EXPECT_EQ(Slurp(root_ / "a.json"), "old a");
  EXPECT_EQ(Names(root_), (std::vector<std::string>{"a.json", "b.yaml"}));
  OutputSet missing;
  missing.Add(root_ / "a.json", "new a");
  missing.Add(root_ / "nowhere" / "b.yaml", "new b");
  EXPECT_THROW(missing.Commit(), InputError);
  EXPECT_EQ(Slurp(root_ / "a.json"), "old a");
}

}  // namespace
}  // namespace spherecal
