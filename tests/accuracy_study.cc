// Prints the README's accuracy table: per noise regime and method, the RMS error of the
// hand-eye against the simulator's truth and the coverage of the reported 1 sigma.
// Usage: spherecal_accuracy_study [SESSIONS=100] [METHOD...]
#include <cstdio>
#include <cstdlib>

#include "tests/study.h"

int main(int argc, char** argv) {
  using namespace spherecal;
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  std::vector<std::string> methods;
  for (int i = 2; i < argc; ++i) methods.push_back(argv[i]);
  if (methods.empty()) methods = {"paper", "joint", "eiv"};
  std::printf(
      "| regime | method | sessions | translation error RMS (mm) | rotation error RMS (deg) | "
      "in +-1 sigma: translation / rotation |\n|---|---|---|---|---|---|\n");
  for (const NoiseRegime& g : StudyRegimes()) {
    for (const std::string& m : methods) {
      const StudyResult r = RunStudy(g, m, n);
      std::printf("| %s | %s | %d (%d failed) | %.3f | %.4f | %.0f%% / %.0f%% |\n", g.name.c_str(),
                  m.c_str(), r.sessions, r.failed, r.rms_translation_mm, r.rms_rotation_deg,
                  100 * r.coverage_translation, 100 * r.coverage_rotation);
      std::fflush(stdout);
    }
  }
  return 0;
}
