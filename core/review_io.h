// review.json: the operator's decisions (core/calibration.h's Decisions) saved beside the
// session by the window, read back by it and by `calibrate --review` ("format":
// "spherecal-review/1"; files written before sides and targets existed stay readable).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration.h"
#include "core/session.h"

namespace spherecal {

// review.json's value for `d`.
nlohmann::json DecisionsToJson(const Decisions& d);
// Parses review.json's value; InputError naming the field on anything unexpected. Rejected ids
// and sides of samples that are not in `session` are dropped and named in *dropped.
Decisions DecisionsFromJson(const nlohmann::json& j, const Session& session,
                            std::vector<std::string>* dropped);

// SESSION/review.json.
std::filesystem::path ReviewPath(const std::filesystem::path& session_folder);

struct ReviewLoad {
  Decisions decisions;
  bool found = false;                // review.json existed and was read.
  std::string message;               // For the operator: what was restored, or what was wrong.
  std::filesystem::path kept_aside;  // Where a corrupt review.json was moved, if it was.
};
// Reads SESSION/review.json for the window. A missing file gives defaults. A file that cannot
// be parsed is reported and, if `keep_aside`, renamed to review.json.corrupt-N (first free
// N >= 1), never overwritten; defaults are used.
ReviewLoad LoadReview(const Session& session, bool keep_aside);

// `base` with the decisions of the review.json at `path` (calibrate --review: the command line
// reproduces what the operator saw). Strict, unlike LoadReview: InputError naming `path` and
// the field, also for ids the session does not have (a review.json of another session).
CalibrationOptions ReviewOptions(const std::string& path, const Session& session,
                                 const CalibrationOptions& base);

}  // namespace spherecal
