// `spherecal report SESSION [--result result.json] -o report.png [--size WxH] [--outliers N]
// [calibration flags]`:
// calibrates (same defaults and code path as `calibrate`) or reads a result, builds the views'
// report page and renders it off-screen through EGL into a PNG.
#pragma once

#include <array>
#include <ostream>
#include <string>

#include "app/calibration_flags.h"
#include "core/session_io.h"

namespace CLI {
class App;
}

namespace spherecal {

struct ReportCommandOptions {
  std::string session;             // Session folder (required).
  std::string result;              // result.json to show instead of calibrating. Default none.
  std::string output;              // PNG to write (required).
  std::string size = "1920x1080";  // Page size WxH in pixels. Default 1920x1080.
  int outliers = 0;                // Also write a gallery of the N worst samples. Default 0.
  CalibrationFlags calibration;    // How to calibrate, as `calibrate`'s flags. Defaults: none.
  SessionReadOptions read;         // Read limits (the --max-* flags). Defaults of the struct.
  // Show a --result whose sample ids match the session's only in part. Default false.
  bool force = false;
};

// The local date and time as the report prints it ("2026-12-13 17:18").
std::string LocalDate();

// Registers the report subcommand's options on `report`.
void AddReportOptions(CLI::App* report, ReportCommandOptions* options);

// Parses --size "WxH" (640x360 to 8192 a side, at most 4096x4096 pixels in all); InputError
// otherwise.
std::array<int, 2> ParseReportSize(const std::string& text);

// The gallery written beside `output`: report.png -> report-outliers.png.
std::string GalleryPath(const std::string& output);

// Runs the report; throws InputError / CalibrationError like the other commands.
int RunReportCommand(const ReportCommandOptions& options, std::ostream& out);

}  // namespace spherecal
