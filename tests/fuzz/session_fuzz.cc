// libFuzzer target: spherecal::ReadSession (core/session_io.h) on a session folder built from the
// input.
//
// Input: the text of session.json, optionally followed by profile texts, each introduced by the
// byte 0x1E (ASCII record separator, never valid in JSON or in a profile CSV):
//   session.json [0x1E profile 1 [0x1E profile 2 ...]]
// The target writes session.json into a per-process scratch folder and, for every sample whose
// "profile" is a plain relative path (letters, digits, '_', '-', '.', '/', no '..', at most 3
// components, not yet present), the next profile text there (cycling; without any, a small
// valid arc under the session's profile_axes header). Paths the harness does not create (other
// characters, '..', absolute) reach ReadSession's path checks. The folder also holds a
// folder profiles/, a link profiles/link.csv -> /etc/hostname (leaves the folder) and a link
// loop.csv -> loop.csv.
//
// Expected: InputError for bad input, or a session whose invariants hold. Anything else
// (another exception, a crash, a sanitizer report, a broken invariant) is a finding.
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/session_io.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using spherecal_fuzz::Check;

constexpr char kSeparator = '\x1e';

// Nesting depth outside strings, as ReadSession counts it before parsing (the harness must not
// overflow its own stack on "[[[[...").
int Depth(const std::string& text) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

bool IsPlainRelativePath(const std::string& p) {
  if (p.empty() || p.size() > 100 || p[0] == '/') return false;
  for (unsigned char c : p) {
    if (!std::isalnum(c) && c != '_' && c != '-' && c != '.' && c != '/') return false;
  }
  int components = 0;
  for (const auto& part : fs::path(p)) {
    if (part == ".." || part.empty()) return false;
    ++components;
  }
  return components <= 3 && p.find("//") == std::string::npos;
}

std::string DefaultProfile(const json& root) {
  std::string header = "y,z";
  if (root.is_object()) {
    auto it = root.find("profile_axes");
    if (it != root.end() && it->is_array() && it->size() == 2 && (*it)[0].is_string() &&
        (*it)[1].is_string()) {
      header = (*it)[0].get<std::string>() + "," + (*it)[1].get<std::string>();
    }
  }
  // An arc of a 34.75 mm sphere cut 26 mm from its centre, 1.5 mm apart, one "no return".
  std::string text = "# default profile of the fuzz harness\n" + header + "\n";
  for (int i = 0; i < 15; ++i) {
    const double x = -10.5 + 1.5 * i;
    text +=
        std::to_string(x) + "," + std::to_string(260.0 - std::sqrt(23.05 * 23.05 - x * x)) + "\n";
  }
  return text + "nan,\n";
}

// Builds the session folder for one input.
void MakeFolder(const fs::path& folder, const std::string& input) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t sep = input.find(kSeparator, start);
    parts.push_back(input.substr(start, sep == std::string::npos ? sep : sep - start));
    if (sep == std::string::npos) break;
    start = sep + 1;
  }
  std::error_code ec;
  fs::remove_all(folder, ec);
  fs::create_directories(folder / "profiles");
  fs::create_symlink("/etc/hostname", folder / "profiles" / "link.csv", ec);
  fs::create_symlink("loop.csv", folder / "loop.csv", ec);
  spherecal_fuzz::WriteFile(folder / "session.json", parts[0]);

  json root;
  if (Depth(parts[0]) <= 64) root = json::parse(parts[0], nullptr, /*allow_exceptions=*/false);
  if (!root.is_object()) return;
  auto samples = root.find("samples");
  if (samples == root.end() || !samples->is_array()) return;
  const std::string fallback = DefaultProfile(root);
  size_t written = 0;
  for (const json& sample : *samples) {
    if (!sample.is_object()) continue;
    auto profile = sample.find("profile");
    if (profile == sample.end() || !profile->is_string()) continue;
    const std::string name = profile->get<std::string>();
    if (!IsPlainRelativePath(name)) continue;
    const fs::path path = folder / name;
    if (fs::exists(fs::symlink_status(path, ec))) continue;  // Written, a folder, or a link.
    fs::create_directories(path.parent_path(), ec);
    if (ec) continue;
    const std::string& text = parts.size() > 1 ? parts[1 + written % (parts.size() - 1)] : fallback;
    spherecal_fuzz::WriteFile(path, text);
    ++written;
  }
}

void CheckSession(const spherecal::Session& s, const spherecal::SessionReadOptions& options) {
  Check(s.format == "spherecal-session/1", "format");
  Check(s.units == "mm" || s.units == "m", "units");
  Check(std::isfinite(s.sphere_radius_mm) && s.sphere_radius_mm > 0 && s.sphere_radius_mm <= 1e4,
        "sphere radius in (0, 1e4] mm");
  Check(s.profile_axes[0] != s.profile_axes[1] && s.profile_axes[0] >= 0 &&
            s.profile_axes[0] <= 2 && s.profile_axes[1] >= 0 && s.profile_axes[1] <= 2,
        "profile_axes");
  Check(!s.samples.empty() && s.samples.size() <= options.max_samples, "sample count");
  std::set<std::string> ids;
  const size_t count = static_cast<size_t>(spherecal::PoseValueCount(s.convention));
  for (const spherecal::Sample& sample : s.samples) {
    Check(!sample.id.empty() && ids.insert(sample.id).second, "unique non-empty ids");
    Check(sample.pose_values.size() == count, "pose value count");
    Check(spherecal_fuzz::IsFinite(sample.base_from_flange), "finite pose");
    Check(!sample.side || *sample.side == 1 || *sample.side == -1, "side");
    Check(sample.profile.size() <= options.max_points_per_profile, "point limit");
    Check(sample.skipped_points >= 0, "skipped points");
    for (const Eigen::Vector2d& p : sample.profile) {
      Check(p.allFinite() && p.cwiseAbs().maxCoeff() <= 1e7 * s.LengthToMm(), "profile point");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path folder = spherecal_fuzz::ScratchDir("session") / "session";
  MakeFolder(folder, std::string(reinterpret_cast<const char*>(data), size));
  spherecal::SessionReadOptions options;
  options.max_samples = 256;              // Small limits the fuzzer can reach.
  options.max_points_per_profile = 2000;  // (The sample session's profiles have 752 points.)
  options.max_profile_bytes = 1u << 20;
  try {
    CheckSession(spherecal::ReadSession(folder, options), options);
    spherecal_fuzz::Note("read");
  } catch (const spherecal::InputError& e) {
    spherecal_fuzz::Note("InputError", e.what());
  }
  return 0;
}
