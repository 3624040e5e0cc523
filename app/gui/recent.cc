#include "app/gui/recent.h"

#include <algorithm>
#include <cstdlib>
#include <system_error>

#include <nlohmann/json.hpp>

#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;

fs::path RecentFilePath() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg != nullptr && xdg[0] == '/') return fs::path(xdg) / "spherecal" / "recent.json";
  const char* home = std::getenv("HOME");
  return fs::path(home ? home : ".") / ".config" / "spherecal" / "recent.json";
}

std::vector<std::string> LoadRecent(const fs::path& file) {
  std::vector<std::string> out;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFileLimited(file, 1u << 20));
    // Folders that are gone (moved, deleted, an unmounted share) are not offered again.
    for (const auto& e : j.at("recent")) {
      std::error_code ec;
      if (e.is_string() && fs::is_directory(e.get<std::string>(), ec)) {
        out.push_back(e.get<std::string>());
      }
    }
  } catch (const std::exception&) {
    out.clear();
  }
  return out;
}

std::vector<std::string> AddRecent(const fs::path& file, const std::string& folder) {
  std::error_code ec;
  const std::string abs = fs::weakly_canonical(fs::absolute(folder, ec), ec).string();
  std::vector<std::string> list = LoadRecent(file);
  list.erase(std::remove(list.begin(), list.end(), abs), list.end());
  list.insert(list.begin(), abs);
  if (list.size() > 10) list.resize(10);
  try {
    fs::create_directories(file.parent_path(), ec);
    WriteFileAtomically(file, nlohmann::json({{"recent", list}}).dump(2) + "\n");
  } catch (const std::exception&) {
  }
  return list;
}

}  // namespace spherecal
