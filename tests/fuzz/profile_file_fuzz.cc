// libFuzzer target: spherecal::ReadProfileFile (core/import.h, "Profiles"), the importer's
// profile reader, then ChooseProfileAxes and ProfileInPlane on what it read. The input is
// written to a per-process scratch file whose extension chooses the reader:
//   SPHERECAL_FUZZ_PROFILE_CSV=0: OpenCV FileStorage; the extension follows the content, as a
//       user's file would: ".xml" if it starts with '<', ".json" with '{', else ".yaml",
//   SPHERECAL_FUZZ_PROFILE_CSV=1: ".csv", the importer's 2-3 column CSV reader.
//
// Expected: InputError for bad input, or a profile whose invariants hold. Anything else
// (another exception type, e.g. a cv::Exception, a crash, a sanitizer report, a hang) is a
// finding.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/import.h"
#include "tests/fuzz/fuzz_common.h"

#ifndef SPHERECAL_FUZZ_PROFILE_CSV
#error "define SPHERECAL_FUZZ_PROFILE_CSV as 0 (FileStorage) or 1 (CSV)"
#endif

namespace {

const char* Extension(const std::string& text) {
  if (SPHERECAL_FUZZ_PROFILE_CSV) return ".csv";
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return ".yaml";
  return text[first] == '<' ? ".xml" : text[first] == '{' ? ".json" : ".yaml";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using spherecal_fuzz::Check;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path =
      spherecal_fuzz::ScratchDir("profile") / (std::string("profile") + Extension(text));
  spherecal_fuzz::WriteFile(path, text);
  spherecal::ProfileReadOptions options;
  options.max_points = 512;  // Reachable by the fuzzer.
  spherecal::ImportedProfile profile;
  try {
    profile = spherecal::ReadProfileFile(path, options);
  } catch (const spherecal::InputError& e) {
    spherecal_fuzz::Note("InputError", e.what());
    return 0;
  }
  spherecal_fuzz::Note("read", profile.format.c_str());
  Check(profile.columns == 2 || profile.columns == 3, "2 or 3 columns");
  Check(profile.rows.size() <= options.max_points, "point limit");
  Check(profile.skipped_points >= 0, "skipped points");
  for (const Eigen::Vector3d& r : profile.rows) {
    Check(r.allFinite() && r.cwiseAbs().maxCoeff() <= 1e7, "finite row within 1e7");
    Check(profile.columns == 3 || r[2] == 0.0, "third value 0 for two columns");
  }
  if (profile.column_axes) {
    for (int k = 0; k < profile.columns; ++k) {
      const int a = (*profile.column_axes)[k];
      Check(a >= 0 && a <= 2, "column axis");
    }
  }
  Check(!profile.normal_axis || (*profile.normal_axis >= 0 && *profile.normal_axis <= 2),
        "normal axis");
  const std::vector<spherecal::ImportedProfile> profiles = {profile};
  std::vector<std::string> warnings;
  for (const std::optional<std::array<int, 2>>& forced :
       {std::optional<std::array<int, 2>>(), std::optional<std::array<int, 2>>({1, 2}),
        std::optional<std::array<int, 2>>({0, 1})}) {
    try {
      const std::array<int, 2> axes = spherecal::ChooseProfileAxes(profiles, forced, &warnings);
      Check(axes[0] != axes[1] && axes[0] >= 0 && axes[0] <= 2 && axes[1] >= 0 && axes[1] <= 2,
            "chosen axes");
      const std::vector<Eigen::Vector2d> points = spherecal::ProfileInPlane(profile, axes);
      Check(points.size() == profile.rows.size(), "one point per row");
    } catch (const spherecal::InputError&) {
    }
  }
  return 0;
}
