// libFuzzer target: spherecal::ParsePoseText (core/import.h, "Poses") for one robot-program
// format, chosen by the display name's extension SPHERECAL_FUZZ_POSE_NAME (one executable per
// format, see CMakeLists.txt): "prog.ls" FANUC, "prog.dat" KUKA, "prog.mod" ABB RAPID,
// "prog.script" Universal Robots, "poses.csv" a CSV table (or UR p[...] literals). CSV inputs
// are parsed a second time with a convention and units given (chosen from the input's length),
// as `spherecal import --convention --units` does.
//
// Expected: InputError for bad input, or a pose file whose invariants hold. Anything else
// (another exception, a crash, a sanitizer report, a broken invariant) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/import.h"
#include "tests/fuzz/fuzz_common.h"

#ifndef SPHERECAL_FUZZ_POSE_NAME
#error "define SPHERECAL_FUZZ_POSE_NAME, e.g. \"prog.ls\""
#endif

namespace {
using spherecal_fuzz::Check;

void Parse(const std::string& text, const spherecal::PoseImportOptions& options) {
  spherecal::PoseFile file;
  try {
    file = spherecal::ParsePoseText(text, SPHERECAL_FUZZ_POSE_NAME, options);
  } catch (const spherecal::InputError& e) {
    spherecal_fuzz::Note("InputError", e.what());
    return;
  }
  spherecal_fuzz::Note("read", file.format.c_str());
  Check(!file.declared.empty(), "at least one pose");
  Check(file.units == "mm" || file.units == "m", "units");
  if (file.motion_order) {
    for (size_t i : *file.motion_order) Check(i < file.declared.size(), "motion order index");
  }
  const std::vector<spherecal::ImportedPose> ordered = file.Ordered();
  Check(!ordered.empty(), "at least one ordered pose");
  for (const spherecal::ImportedPose& p : file.declared) {
    Check(p.values.size() == static_cast<size_t>(spherecal::PoseValueCount(p.convention)),
          "value count of the convention");
    Check(p.line >= 0, "line");
    Check(spherecal_fuzz::IsFinite(p.transform), "finite transform");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Parse(text, spherecal::PoseImportOptions());
  const std::string name = SPHERECAL_FUZZ_POSE_NAME;
  if (name.size() > 4 && name.compare(name.size() - 4, 4, ".csv") == 0) {
    const auto& conventions = spherecal::AllPoseConventions();
    spherecal::PoseImportOptions options;
    options.convention = conventions[size % conventions.size()];
    static const char* const kUnits[] = {"", "mm", "m"};
    options.units = kUnits[(size / conventions.size()) % 3];
    Parse(text, options);
  }
  return 0;
}
