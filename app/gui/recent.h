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

// The folder the window last exported a session's results to (issue 19 #8: it reset on every
// open), kept beside the recent list for the sessions in it ("export_folders": {session:
// folder}); empty when none is kept or it no longer exists.
std::string RecentExportFolder(const std::filesystem::path& file, const std::string& session);
void RememberExportFolder(const std::filesystem::path& file, const std::string& session,
                          const std::string& folder);

}  // namespace spherecal
