// Reading a result.json (FORMAT.md, spherecal-result/1) back against its session, for views of
// a calibration made earlier (`spherecal report --result`).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/arc_fit.h"
#include "core/calibration.h"
#include "core/session.h"
#include "core/session_io.h"

namespace spherecal {

// Rebuilds a CalibrationResult from result.json's hand-eye (hand_eye.matrix, its std), sphere
// (centre, radius, std), method, window, warnings and each sample's group, status, reason and
// side. Arc fits are recomputed from the session's profiles (FitArcs with `arc`); sphere-centre
// observations, eq. 11-13 and the group statistics are recomputed from those fits and the file's
// hand-eye, exactly as CalibrateFromArcs evaluates them. A sample the file marks used whose arc
// no longer fits becomes "arc fit failed" with a warning; a session sample missing from the file
// is rejected as "not in result.json" with a warning. Throws InputError naming `display_name`
// and the field on a malformed file, a wrong format, or when the sample ids do not match the
// session's both ways (unless `accept_partial`: then when none matches).
CalibrationResult ResultFromJson(const nlohmann::json& root, const Session& session,
                                 const std::string& display_name = "result.json",
                                 const ArcFitOptions& arc = ArcFitOptions(),
                                 bool accept_partial = false);

// Reads and parses `path` with session.json's limits (ReadJsonFile), then ResultFromJson.
CalibrationResult ReadResult(const std::filesystem::path& path, const Session& session,
                             const ArcFitOptions& arc = ArcFitOptions(),
                             const SessionReadOptions& limits = SessionReadOptions(),
                             bool accept_partial = false);

}  // namespace spherecal
