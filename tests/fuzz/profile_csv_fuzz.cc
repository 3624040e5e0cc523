// libFuzzer target: spherecal::ParseProfileCsv (core/session_io.h), the session's profile CSV
// reader. Input: the text of one profile file, read with profile_axes y,z, unit mm and a limit
// of 512 points (reachable by the fuzzer).
//
// Expected: InputError for bad input, or points that are finite, within +-1e7 and at most the
// limit. Anything else (another exception, a crash, a sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/session_io.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using spherecal_fuzz::Check;
  constexpr std::size_t kMaxPoints = 512;
  const std::string text(reinterpret_cast<const char*>(data), size);
  spherecal::Sample sample;
  try {
    spherecal::ParseProfileCsv(text, "profiles/fuzz.csv", {1, 2}, 1.0, kMaxPoints, &sample);
  } catch (const spherecal::InputError& e) {
    spherecal_fuzz::Note("InputError", e.what());
    return 0;
  }
  spherecal_fuzz::Note("read");
  Check(sample.profile.size() <= kMaxPoints, "point limit");
  Check(sample.skipped_points >= 0, "skipped points");
  for (const Eigen::Vector2d& p : sample.profile) {
    Check(p.allFinite() && p.cwiseAbs().maxCoeff() <= 1e7, "finite point within 1e7");
  }
  return 0;
}
