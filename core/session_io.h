// Reading and writing session folders (FORMAT.md version 1).
#pragma once

#include <cstdint>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/file_output.h"

#include "core/pose.h"
#include "core/session.h"

namespace spherecal {

// Limits that keep a hostile or broken file from exhausting memory or time. Each violation is an
// InputError naming the file, the limit and the command-line flag that raises it (README
// "Limits"): --max-file-mib, --max-profile-mib, --max-nesting, --max-samples, --max-points.
struct SessionReadOptions {
  std::uintmax_t max_session_json_bytes = 64u << 20;  // Default 64 MiB (--max-file-mib).
  std::uintmax_t max_profile_bytes = 256u << 20;      // Default 256 MiB per profile file.
  int max_json_depth = 64;                            // Default 64 nesting levels.
  std::size_t max_samples = 100000;                   // Default 100000 samples.
  std::size_t max_points_per_profile = 1000000;       // Default 10^6 points.
  // Points of all profiles together (memory: ~100 bytes a point through the calibration).
  std::size_t max_total_points = 10000000;  // Default 10^7 points (--max-total-points).
};

// Reads `folder`/session.json and every profile it names. Throws InputError with one line
// "FILE: FIELD-or-LINE: what was expected" on any problem: also for two samples naming one
// profile file (by any path or link: one measurement counted twice), duplicated JSON keys, text
// that is not UTF-8, a profile without any point, and poses out of range (CheckPoseRange). The
// folder is only read.
Session ReadSession(const std::filesystem::path& folder,
                    const SessionReadOptions& options = SessionReadOptions());

// Reads a JSON file with session.json's limits and checks (size, nesting, UTF-8, duplicate
// keys, numbers out of a double's range): InputError "FILE:LINE: ..." on any of them. Used for
// session.json and result.json.
nlohmann::json ReadJsonFile(const std::filesystem::path& path,
                            const SessionReadOptions& options = SessionReadOptions());

// Refuses text that is not UTF-8: UTF-16/32 (by their byte order marks), binary data (a NUL
// byte) and invalid UTF-8 sequences. Throws InputError "NAME:LINE: ..." naming the line and
// column of the first offending byte. A UTF-8 byte order mark is allowed.
void CheckUtf8Text(const std::string& text, const std::string& display_name);

// Checks that a pose's numbers are in a physical range: translations within 10 km (1e7 mm),
// angles within 10000 degrees (or the same in radians). Returns false and sets *error (one
// line, no file name) otherwise, naming the value ("translation out of range ...", "angle A
// out of range ...").
bool CheckPoseRange(PoseConvention convention, const std::vector<double>& values,
                    double length_to_mm, std::string* error);

// Parses one profile CSV's text (used by ReadSession; public for tests and importers).
// `display_name` is used in error messages. Points are returned in mm (values * length_to_mm).
void ParseProfileCsv(const std::string& text, const std::string& display_name,
                     const std::array<int, 2>& axes, double length_to_mm, std::size_t max_points,
                     Sample* sample);

// Writes `session` as a session folder at `folder`: session.json plus one CSV per sample at its
// profile_path, values in the session's units. Everything is written into a staging folder
// beside `folder` and swapped into place (StagedFolder), so a failure or a kill leaves the old
// folder or the new one, never a mix. An existing `folder` is an InputError unless `overwrite`,
// and even then unless it holds a spherecal session and nothing else (WhyNotASessionFolder).
// `extra_files` (name -> content) are written beside session.json (the simulator's truth.json).
void WriteSession(const Session& session, const std::filesystem::path& folder, bool overwrite,
                  const std::vector<std::pair<std::string, std::string>>& extra_files = {});

// The files of WriteSession written into `folder`, an existing empty folder (a staging one).
// A profile_path that leaves the folder is an InputError.
void WriteSessionFiles(const Session& session, const std::filesystem::path& folder,
                       const std::vector<std::pair<std::string, std::string>>& extra_files = {});

// Reads a whole file; InputError naming it if it cannot be read or exceeds max_bytes (naming
// `limit_flag`, e.g. "--max-profile-mib", as the way to raise the limit when given).
std::string ReadFileLimited(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            const std::string& limit_flag = std::string());

// "64 MiB", "1.5 MiB" or "512 bytes": a byte limit for messages.
std::string FormatByteLimit(std::uintmax_t bytes);

// Shortest text that reads back as exactly `value`.
std::string FormatDouble(double value);

}  // namespace spherecal
