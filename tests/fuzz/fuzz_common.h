// Helpers shared by the libFuzzer targets of tests/fuzz/ (see README.md there).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

namespace spherecal_fuzz {

// A scratch folder of this process, created once: /dev/shm/spherecal-fuzz-NAME-PID (tmpfs: a
// disk file system's metadata updates would cost most of the time), else in $TMPDIR. It is
// removed at exit (libFuzzer exits through exit() after -max_total_time or -runs).
inline const std::filesystem::path& ScratchDir(const std::string& name) {
  static const std::filesystem::path dir = [&] {
    std::error_code ec;
    const std::filesystem::path base = ::access("/dev/shm", W_OK) == 0
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    const std::filesystem::path d =
        base / ("spherecal-fuzz-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    static const std::filesystem::path to_remove = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(to_remove, ec);
    });
    return d;
  }();
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

// A broken invariant of a successful parse: a finding (libFuzzer saves the input).
[[noreturn]] inline void Violation(const char* what) {
  std::fprintf(stderr, "spherecal fuzz invariant violated: %s\n", what);
  std::fflush(stderr);
  std::abort();
}

inline void Check(bool ok, const char* what) {
  if (!ok) Violation(what);
}

// With SPHERECAL_FUZZ_VERBOSE set (e.g. when replaying one input), prints how the parse ended.
inline void Note(const char* outcome, const char* message = "") {
  static const bool verbose = std::getenv("SPHERECAL_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s%s%s\n", outcome, *message ? ": " : "", message);
}

inline bool IsFinite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

}  // namespace spherecal_fuzz
