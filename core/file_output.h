// Writing outputs without ever destroying data. Every file spherecal writes goes through here:
//
// - A regular file is written to a temporary beside it, created with mkstemp (O_CREAT|O_EXCL,
//   so a link planted at the temporary's name is never followed) under a name that stays
//   within NAME_MAX, and renamed into place only when every output of the command is written.
// - An existing target that is not a regular file (/dev/null, /dev/stdout, a FIFO with a
//   reader) is written directly, never renamed over; a write error (/dev/full) is an error.
// - A folder (a session written by `import` or `simulate`) is built in a staging folder beside
//   the target, never inside it, and swapped in with one atomic exchange, so at every instant
//   either the old or the new folder is complete under the target's name. An existing target
//   is only ever replaced when it holds a spherecal session and nothing else.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace spherecal {

// A set of output files committed together. Commit() writes every content (temporaries for
// regular files, then direct writes to devices), renames the temporaries only when all are
// written, and removes every temporary on failure.
class OutputSet {
 public:
  void Add(const std::filesystem::path& path, std::string content);
  // Throws InputError naming the file that failed (and, if a rename failed after others
  // succeeded, which outputs were already replaced).
  void Commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
};

// One file through an OutputSet.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

// Why `folder` may not be replaced by a new session: "" when it holds a spherecal session and
// nothing else (session.json, the profiles it names, review.json and its kept-aside copies,
// truth.json, and folders holding only those) or is empty; otherwise the reason, naming the
// first file that is not the session's.
std::string WhyNotASessionFolder(const std::filesystem::path& folder);

// A folder written beside its target and moved into place in one step.
class StagedFolder {
 public:
  // Checks that `folder` may be written: absent, or (with `replace`) a folder that
  // WhyNotASessionFolder() accepts; never the current folder or one holding it, and never `/`.
  // Then creates an empty staging folder beside it. Throws InputError naming `flag`.
  StagedFolder(const std::filesystem::path& folder, bool replace, const std::string& flag);
  // The checks of the constructor alone (nothing is created); returns the resolved target.
  static std::filesystem::path Check(const std::filesystem::path& folder, bool replace,
                                     const std::string& flag);
  // Removes the staging folder (and what was written into it) unless committed.
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  // Where to write the new folder's contents.
  const std::filesystem::path& staging() const { return staging_; }
  // The target, as given on the command line (for messages).
  const std::filesystem::path& target() const { return given_; }

  // Checks the target again and moves the staging folder into place: an atomic exchange with
  // the old folder (renameat2 RENAME_EXCHANGE), then the old one is deleted; or a rename that
  // refuses to replace anything when there was no old folder. Throws InputError.
  void Commit();

 private:
  std::filesystem::path given_, target_, staging_;
  std::string flag_;
  bool replace_ = false;
  bool committed_ = false;
};

}  // namespace spherecal
