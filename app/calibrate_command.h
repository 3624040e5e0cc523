// `spherecal calibrate SESSION [-o result.json] [calibration flags] [--opencv-yaml F]
// [--samples-csv F]`: calibrates flange_from_sensor, prints the verdict first and the brief
// report, writes result.json (and the extras) atomically; exit 4 when the verdict is "fail"
// (the result is written, so the report can show why).
#pragma once

#include <ostream>
#include <string>

#include "app/calibration_flags.h"
#include "core/session_io.h"

namespace CLI {
class App;
}

namespace spherecal {

struct CalibrateCommandOptions {
  std::string session;                 // Session folder (required).
  std::string output = "result.json";  // result.json to write. Default result.json.
  std::string opencv_yaml;             // Also an OpenCV FileStorage YAML. Default none.
  std::string samples_csv;             // Also a per-sample CSV. Default none.
  CalibrationFlags flags;              // How to calibrate (calibration_flags.h).
  SessionReadOptions read;             // Read limits (the --max-* flags). Defaults of the struct.
};

// Registers the calibrate subcommand's options on `calibrate` (not the read limits).
void AddCalibrateOptions(CLI::App* calibrate, CalibrateCommandOptions* options);

// Runs it; throws InputError / CalibrationError like the other commands.
int RunCalibrateCommand(const CalibrateCommandOptions& options, std::ostream& out,
                        std::ostream& err);

}  // namespace spherecal
