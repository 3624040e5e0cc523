// Output path rules and flag parsing shared by the commands.
#pragma once

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "core/error.h"

namespace spherecal {

// Refuses an output path inside the session folder (the input folder is never modified), one
// whose folder does not exist, and one that is itself a folder, before any work is done.
// Throws InputError naming `flag`.
inline void CheckOutputPath(const std::filesystem::path& output,
                            const std::filesystem::path& session_folder, const std::string& flag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder = fs::weakly_canonical(session_folder, ec);
  const fs::path out = fs::weakly_canonical(fs::absolute(output, ec), ec);
  auto m = std::mismatch(folder.begin(), folder.end(), out.begin(), out.end());
  // By path, and by device and inode of every folder above the output (a bind mount or a
  // second name of the session folder is the session folder too).
  bool inside = m.first == folder.end();
  struct stat session_st {};
  if (!inside && ::stat(folder.c_str(), &session_st) == 0) {
    for (fs::path p = out.parent_path(); !p.empty(); p = p.parent_path()) {
      struct stat st {};
      if (::stat(p.c_str(), &st) == 0 && st.st_dev == session_st.st_dev &&
          st.st_ino == session_st.st_ino) {
        inside = true;
        break;
      }
      if (p == p.root_path()) break;
    }
  }
  if (inside) {
    throw InputError(flag + ": '" + output.string() +
                     "' is inside the session folder; spherecal never writes into its input");
  }
  const fs::path parent = fs::absolute(output, ec).parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw InputError(flag + ": folder '" + parent.string() + "' does not exist");
  }
  if (fs::is_directory(output, ec)) {
    throw InputError(flag + ": '" + output.string() + "' is a folder; expected a file name");
  }
}

// Refuses two flags that name one file: two outputs (the second would replace the first, or a
// failed rename leave half of them), or an output that is an input (spherecal never writes
// over its inputs). `paths` are (flag, path) pairs, empty paths ignored; `inputs` likewise.
// Throws InputError naming both flags.
inline void CheckDistinctPaths(
    const std::vector<std::pair<std::string, std::string>>& outputs,
    const std::vector<std::pair<std::string, std::string>>& inputs = {}) {
  namespace fs = std::filesystem;
  auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;
    return fs::weakly_canonical(fs::absolute(a, ec), ec) ==
           fs::weakly_canonical(fs::absolute(b, ec), ec);
  };
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].second.empty()) continue;
    for (size_t k = 0; k < i; ++k) {
      if (!outputs[k].second.empty() && same(outputs[k].second, outputs[i].second)) {
        throw InputError(outputs[i].first + ": '" + outputs[i].second + "' is also the " +
                         outputs[k].first + " file; give each output its own name");
      }
    }
    for (const auto& [flag, path] : inputs) {
      if (!path.empty() && same(path, outputs[i].second)) {
        throw InputError(outputs[i].first + ": '" + outputs[i].second + "' is the " + flag +
                         " input; spherecal never writes over its inputs");
      }
    }
  }
}

// Parses a --profile-axes value such as "y,z" into sensor axis indices (0 = x, 1 = y, 2 = z).
// Throws InputError naming the flag.
inline std::array<int, 2> ParseProfileAxesFlag(const std::string& text) {
  std::string t = text;
  t.erase(std::remove(t.begin(), t.end(), ' '), t.end());
  if (t.size() != 3 || t[1] != ',' || t[0] < 'x' || t[0] > 'z' || t[2] < 'x' || t[2] > 'z' ||
      t[0] == t[2]) {
    throw InputError("--profile-axes: '" + text + "' is not two different axes such as y,z");
  }
  return {t[0] - 'x', t[2] - 'x'};
}

}  // namespace spherecal
