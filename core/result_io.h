// Writing calibration results: result.json (FORMAT.md), an OpenCV FileStorage YAML named as
// cv::calibrateHandEye users expect, and a per-sample CSV. Every file is written to a temporary
// and renamed, so no partial output is ever left.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/calibration.h"
#include "core/session.h"

namespace spherecal {

// result.json as a JSON value; lengths in the session's units, angles as named. Never contains
// NaN or Inf (unavailable values are null).
nlohmann::json ResultToJson(const Session& session, const CalibrationResult& result);

// The rotation/translation of flange_from_sensor as cv::calibrateHandEye names them
// (R_cam2gripper, t_cam2gripper), plus the sphere, method and units, as FileStorage YAML text.
std::string ResultToOpenCvYaml(const Session& session, const CalibrationResult& result);

// One line per sample: id, group, status, reason, arc statistics, centres, dD, influence and the
// diagnosis (core/diagnosis.h; always quoted, UTF-8, empty when the sample is fine).
std::string ResultToSamplesCsv(const Session& session, const CalibrationResult& result);

}  // namespace spherecal
