#include "app/calibrate_command.h"

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/paths.h"
#include "core/calibration.h"
#include "core/file_output.h"
#include "core/result_io.h"

namespace spherecal {

void AddCalibrateOptions(CLI::App* calibrate, CalibrateCommandOptions* o) {
  calibrate->add_option("SESSION", o->session, "Session folder")->required();
  calibrate->add_option("-o,--output", o->output, "result.json to write")->capture_default_str();
  AddCalibrationOptions(calibrate, &o->flags);
  calibrate->add_option("--opencv-yaml", o->opencv_yaml, "Also write an OpenCV FileStorage YAML");
  calibrate->add_option("--samples-csv", o->samples_csv, "Also write a per-sample CSV");
}

int RunCalibrateCommand(const CalibrateCommandOptions& o, std::ostream& out, std::ostream& err) {
  CheckCalibrationFlags(o.flags);  // Before anything is read.
  CheckDistinctPaths(
      {{"--output", o.output}, {"--opencv-yaml", o.opencv_yaml}, {"--samples-csv", o.samples_csv}});
  const Session session = ReadSession(o.session, o.read);
  const CalibrationOptions options = ApplyCalibrationFlags(o.flags, session, CalibrationOptions());
  CheckOutputPath(o.output, o.session, "--output");
  if (!o.opencv_yaml.empty()) CheckOutputPath(o.opencv_yaml, o.session, "--opencv-yaml");
  if (!o.samples_csv.empty()) CheckOutputPath(o.samples_csv, o.session, "--samples-csv");
  const CalibrationResult result = Calibrate(session, options);
  OutputSet outputs;
  outputs.Add(o.output, ResultToJson(session, result).dump(2) + "\n");
  if (!o.opencv_yaml.empty()) outputs.Add(o.opencv_yaml, ResultToOpenCvYaml(session, result));
  if (!o.samples_csv.empty()) outputs.Add(o.samples_csv, ResultToSamplesCsv(session, result));
  outputs.Commit();
  out << result.BriefReport(session.convention, session.units);
  out << "wrote " << o.output << (o.opencv_yaml.empty() ? "" : ", " + o.opencv_yaml)
      << (o.samples_csv.empty() ? "" : ", " + o.samples_csv) << "\n";
  if (result.verdict.level == VerdictLevel::kFail) {
    err << "spherecal: the verdict is FAIL: do not use this hand-eye; " << o.output
        << " says why\n";
    return kExitVerdictFail;
  }
  return kExitOk;
}

}  // namespace spherecal
