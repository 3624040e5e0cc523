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

namespace {

std::string Absolute(const std::string& folder) {
  std::error_code ec;
  return fs::weakly_canonical(fs::absolute(folder, ec), ec).string();
}

// The export folders kept, of the sessions in `list` only.
nlohmann::json LoadExportFolders(const fs::path& file, const std::vector<std::string>& list) {
  nlohmann::json kept = nlohmann::json::object();
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFileLimited(file, 1u << 20));
    const auto it = j.find("export_folders");
    if (it != j.end() && it->is_object()) {
      for (const auto& [session, folder] : it->items()) {
        if (folder.is_string() && std::find(list.begin(), list.end(), session) != list.end()) {
          kept[session] = folder;
        }
      }
    }
  } catch (const std::exception&) {
  }
  return kept;
}

void Write(const fs::path& file, const std::vector<std::string>& list,
           const nlohmann::json& export_folders) {
  std::error_code ec;
  try {
    fs::create_directories(file.parent_path(), ec);
    nlohmann::json j = {{"recent", list}};
    if (!export_folders.empty()) j["export_folders"] = export_folders;
    WriteFileAtomically(file, j.dump(2) + "\n");
  } catch (const std::exception&) {
  }
}

}  // namespace

std::vector<std::string> AddRecent(const fs::path& file, const std::string& folder) {
  const std::string abs = Absolute(folder);
  std::vector<std::string> list = LoadRecent(file);
  list.erase(std::remove(list.begin(), list.end(), abs), list.end());
  list.insert(list.begin(), abs);
  if (list.size() > 10) list.resize(10);
  Write(file, list, LoadExportFolders(file, list));
  return list;
}

std::string RecentExportFolder(const fs::path& file, const std::string& session) {
  const std::string abs = Absolute(session);
  const nlohmann::json kept = LoadExportFolders(file, {abs});
  const auto it = kept.find(abs);
  std::error_code ec;
  if (it == kept.end() || !fs::is_directory(it->get<std::string>(), ec)) return "";
  return it->get<std::string>();
}

void RememberExportFolder(const fs::path& file, const std::string& session,
                          const std::string& folder) {
  const std::string abs = Absolute(session);
  std::vector<std::string> list = LoadRecent(file);
  if (std::find(list.begin(), list.end(), abs) == list.end()) return;  // Not a recent session.
  nlohmann::json kept = LoadExportFolders(file, list);
  kept[abs] = Absolute(folder);
  Write(file, list, kept);
}

}  // namespace spherecal
