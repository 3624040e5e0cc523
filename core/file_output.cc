#include "core/file_output.h"

#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace spherecal {
namespace fs = std::filesystem;

namespace {

// The part of a target's name a temporary keeps: with "." and ".tmp-XXXXXX" (or the staging
// folder's suffix) the temporary's name stays well within NAME_MAX (255 bytes).
constexpr size_t kTempNameStem = 200;
constexpr size_t kSessionJsonLimit = 64u << 20;

std::string ErrnoText(int e) { return std::strerror(e); }

std::string Stem(const fs::path& target) {
  std::string name = target.filename().string();
  if (name.size() > kTempNameStem) name.resize(kTempNameStem);
  return name;
}

void CheckNameLength(const fs::path& path) {
  if (path.filename().string().size() > NAME_MAX) {
    throw InputError(path.string() + ": the file name is longer than " + std::to_string(NAME_MAX) +
                     " bytes");
  }
}

// /dev and /proc are never written by a rename: a name there is a device or a process's file.
bool UnderDevOrProc(const fs::path& path) {
  std::error_code ec;
  const std::string abs = fs::absolute(path, ec).lexically_normal().string();
  return abs.rfind("/dev/", 0) == 0 || abs.rfind("/proc/", 0) == 0;
}

// Writes all of `content` to `fd`; false with errno set on failure.
bool WriteAll(int fd, const std::string& content) {
  const char* data = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  return true;
}

// The descriptor a path names when it is one of this process's own (/dev/stdout, /dev/stderr,
// /dev/fd/N, /proc/self/fd/N), else -1: written through that descriptor, the output shares
// its offset with what the process prints there (a shell's `> file`).
int OwnDescriptor(const fs::path& path) {
  std::error_code ec;
  const std::string abs = fs::absolute(path, ec).lexically_normal().string();
  if (abs == "/dev/stdout") return 1;
  if (abs == "/dev/stderr") return 2;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string p = prefix;
    if (abs.rfind(p, 0) == 0 && abs.size() > p.size() && abs.size() - p.size() <= 6 &&
        abs.find_first_not_of("0123456789", p.size()) == std::string::npos) {
      return std::stoi(abs.substr(p.size()));
    }
  }
  return -1;
}

// Writes into an existing non-regular target (a character device or a pipe) without creating,
// truncating or renaming anything; a regular file reached through /dev or /proc is truncated.
void WriteDirect(const fs::path& path, const std::string& content) {
  if (const int own = OwnDescriptor(path); own >= 0) {
    std::fflush(nullptr);
    if (!WriteAll(own, content)) {
      const int e = errno;
      throw InputError(path.string() + ": cannot write: " + ErrnoText(e));
    }
    return;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw InputError(path.string() + ": cannot open for writing: " +
                     (e == ENXIO ? std::string("no process reads this pipe") : ErrnoText(e)));
  }
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0;
  if (ok && (S_ISDIR(st.st_mode) || S_ISBLK(st.st_mode))) {
    ::close(fd);
    throw InputError(path.string() + ": is a " + (S_ISDIR(st.st_mode) ? "folder" : "block device") +
                     "; expected a file, a character device or a pipe");
  }
  ok = ok && ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK) == 0;
  if (ok && S_ISREG(st.st_mode)) ok = ::ftruncate(fd, 0) == 0;
  ok = ok && WriteAll(fd, content);
  const int e = errno;
  if (::close(fd) != 0 && ok) ok = false;
  if (!ok) throw InputError(path.string() + ": cannot write: " + ErrnoText(e));
}

// Creates a temporary beside `target` with O_EXCL and the usual permissions of a new file and
// writes `content` into it. Returns its path; throws InputError naming `target`.
fs::path WriteTemporary(const fs::path& target, const std::string& content) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string name = (dir / ("." + Stem(target) + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    const int e = errno;
    throw InputError(target.string() + ": cannot create a temporary file in '" + dir.string() +
                     "': " + ErrnoText(e));
  }
  const mode_t mask = ::umask(0);
  ::umask(mask);
  bool ok = ::fchmod(fd, 0666 & ~mask) == 0 && WriteAll(fd, content);
  const int e = errno;
  if (::close(fd) != 0 && ok) ok = false;
  if (!ok) {
    ::unlink(name.c_str());
    throw InputError(target.string() + ": cannot write (" + ErrnoText(e) + ")");
  }
  return name;
}

bool IsKeptAsideReview(const std::string& name) {
  static const std::regex pattern(R"(review\.json\.corrupt-[0-9]+)");
  return std::regex_match(name, pattern);
}

}  // namespace

void OutputSet::Add(const fs::path& path, std::string content) {
  files_.emplace_back(path, std::move(content));
}

void OutputSet::Commit() {
  struct Planned {
    fs::path target;
    const std::string* content;
    bool direct;
    fs::path temp;
  };
  std::vector<Planned> plan;
  for (const auto& [path, content] : files_) {
    CheckNameLength(path);
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);  // Follows links (/dev/stdout).
    const bool exists = fs::exists(st);
    if (exists && fs::is_directory(st)) {
      throw InputError(path.string() + ": is a folder; expected a file name");
    }
    if (exists && fs::is_block_file(st)) {
      throw InputError(path.string() +
                       ": is a block device; expected a file, a character device or a pipe");
    }
    const bool direct = UnderDevOrProc(path) || (exists && !fs::is_regular_file(st));
    if (direct && !exists) {
      throw InputError(path.string() +
                       ": does not exist; spherecal creates no new files in /dev or /proc");
    }
    if (!direct) {
      const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
      if (!fs::is_directory(dir, ec)) {
        throw InputError(path.string() + ": folder '" + dir.string() + "' does not exist");
      }
    }
    plan.push_back({path, &content, direct, {}});
  }
  auto cleanup = [&]() {
    for (const Planned& p : plan) {
      if (!p.temp.empty()) ::unlink(p.temp.c_str());
    }
  };
  try {
    for (Planned& p : plan) {
      if (!p.direct) p.temp = WriteTemporary(p.target, *p.content);
    }
    for (const Planned& p : plan) {
      if (p.direct) WriteDirect(p.target, *p.content);
    }
  } catch (...) {
    cleanup();
    throw;
  }
  std::vector<std::string> replaced;
  for (Planned& p : plan) {
    if (p.direct) continue;
    if (std::rename(p.temp.c_str(), p.target.c_str()) != 0) {
      const int e = errno;
      cleanup();
      std::string done;
      for (const std::string& r : replaced) done += (done.empty() ? "" : ", ") + r;
      throw InputError(p.target.string() + ": cannot rename into place: " + ErrnoText(e) +
                       (done.empty() ? "; nothing was replaced" : "; already written: " + done));
    }
    p.temp.clear();
    replaced.push_back(p.target.string());
  }
  files_.clear();
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  OutputSet set;
  set.Add(path, content);
  set.Commit();
}

std::string WhyNotASessionFolder(const fs::path& folder) {
  std::error_code ec;
  const fs::path session_json = folder / "session.json";
  if (!fs::exists(fs::symlink_status(session_json, ec))) {
    if (fs::is_empty(folder, ec) && !ec) return "";
    return "it is not a session folder (no session.json)";
  }
  if (!fs::is_regular_file(fs::symlink_status(session_json, ec)) ||
      fs::file_size(session_json, ec) > kSessionJsonLimit) {
    return "its session.json is not a session file";
  }
  std::ifstream in(session_json, std::ios::binary);
  const nlohmann::json root = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!root.is_object() || !root.contains("samples") || !root["samples"].is_array()) {
    return "its session.json cannot be read as a session";
  }
  std::set<std::string> allowed = {"session.json", "review.json", "truth.json"};
  for (const auto& sample : root["samples"]) {
    if (sample.is_object() && sample.contains("profile") && sample["profile"].is_string()) {
      allowed.insert(fs::path(sample["profile"].get<std::string>()).lexically_normal().string());
    }
  }
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path relative = it->path().lexically_relative(folder);
    if (it->is_directory(ec) && !it->is_symlink(ec)) continue;
    const std::string name = relative.string();
    if (allowed.count(name) != 0 || IsKeptAsideReview(name)) continue;
    return "it holds '" + name + "', which is not part of its session";
  }
  if (ec) return "it cannot be listed: " + ec.message();
  return "";
}

fs::path StagedFolder::Check(const fs::path& folder, bool replace, const std::string& flag) {
  const std::string where = flag + ": '" + folder.string() + "'";
  if (folder.empty()) throw InputError(flag + ": expected a folder name");
  std::error_code ec;
  fs::path target;
  // "." and "DIR/." name DIR itself: the staging folder goes beside DIR, never inside it.
  target = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  if (ec || target.empty()) throw InputError(where + ": cannot resolve the path");
  if (!target.has_filename()) target = target.parent_path();
  if (target == target.root_path() || !target.has_filename()) {
    throw InputError(where + " is the root folder; name a folder for the session");
  }
  CheckNameLength(target);
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  if (!ec &&
      std::mismatch(target.begin(), target.end(), cwd.begin(), cwd.end()).first == target.end()) {
    throw InputError(where +
                     " is the current folder or holds it; name a folder that does not contain "
                     "the one you are in");
  }
  const fs::file_status st = fs::symlink_status(target, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw InputError(where + " exists and is not a folder");
    if (!replace) throw InputError(where + " already exists; pass --force to replace it");
    const std::string why = WhyNotASessionFolder(target);
    if (!why.empty()) {
      throw InputError(where + ": not replacing it even with --force: " + why);
    }
  }
  return target;
}

StagedFolder::StagedFolder(const fs::path& folder, bool replace, const std::string& flag)
    : given_(folder), target_(Check(folder, replace, flag)), flag_(flag), replace_(replace) {
  const std::string where = flag + ": '" + folder.string() + "'";
  std::error_code ec;
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (!fs::is_directory(parent, ec)) {
    throw InputError(where + ": cannot create its folder '" + parent.string() + "'");
  }
  std::string name = (parent / ("." + Stem(target_) + ".spherecal-new-XXXXXX")).string();
  if (::mkdtemp(name.data()) == nullptr) {
    const int e = errno;
    throw InputError(where + ": cannot create a staging folder in '" + parent.string() +
                     "': " + ErrnoText(e));
  }
  staging_ = name;
  const mode_t mask = ::umask(0);  // mkdtemp makes it 0700: give it a new folder's permissions.
  ::umask(mask);
  ::chmod(staging_.c_str(), 0777 & ~mask);
}

StagedFolder::~StagedFolder() {
  if (committed_ || staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::Commit() {
  const std::string where = flag_ + ": '" + given_.string() + "'";
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw InputError(where + " exists and is not a folder");
    if (!replace_) throw InputError(where + " appeared meanwhile; pass --force to replace it");
    const std::string why = WhyNotASessionFolder(target_);
    if (!why.empty()) throw InputError(where + ": not replacing it even with --force: " + why);
    // One atomic step: the new folder takes the name, the old one takes the staging name.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(staging_, ec);  // The old session.
      return;
    }
    if (errno != EINVAL && errno != ENOSYS) {
      const int e = errno;
      throw InputError(where + ": cannot move the new session into place: " + ErrnoText(e));
    }
    // A file system without the exchange: old -> trash name, new -> name, delete the trash.
    // Between the two renames both folders are complete, under their temporary names.
    std::string trash =
        (target_.parent_path() / ("." + Stem(target_) + ".spherecal-old-XXXXXX")).string();
    if (::mkdtemp(trash.data()) == nullptr || std::rename(target_.c_str(), trash.c_str()) != 0) {
      const int e = errno;
      ::rmdir(trash.c_str());
      throw InputError(where + ": cannot move the old session aside: " + ErrnoText(e));
    }
    if (std::rename(staging_.c_str(), target_.c_str()) != 0) {
      const int e = errno;
      std::rename(trash.c_str(), target_.c_str());  // Put the old one back.
      throw InputError(where + ": cannot move the new session into place: " + ErrnoText(e));
    }
    committed_ = true;
    fs::remove_all(trash, ec);
    return;
  }
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) == 0) {
    committed_ = true;
    return;
  }
  const int e = errno;
  if (e == EEXIST) throw InputError(where + " appeared meanwhile; not replacing it");
  if ((e == EINVAL || e == ENOSYS) && !fs::exists(fs::symlink_status(target_, ec)) &&
      std::rename(staging_.c_str(), target_.c_str()) == 0) {
    committed_ = true;
    return;
  }
  throw InputError(where + ": cannot move the new session into place: " + ErrnoText(e));
}

}  // namespace spherecal
