// The list of recently opened sessions: $XDG_CONFIG_HOME/spherecal/recent.json, or
// ~/.config/spherecal/recent.json. Problems reading it give an empty list; problems writing
// it are ignored (it is a convenience).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace spherecal {

std::filesystem::path RecentFilePath();
std::vector<std::string> LoadRecent(const std::filesystem::path& file);
// Puts `folder` (made absolute) first, keeps at most 10; writes the file atomically.
std::vector<std::string> AddRecent(const std::filesystem::path& file, const std::string& folder);

}  // namespace spherecal
