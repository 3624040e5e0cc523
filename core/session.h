// The core data model: a measuring session as FORMAT.md version 1 describes it, held in
// millimetres whatever the file's unit.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/pose.h"

namespace spherecal {

// One robot pose and the laser profile measured at it.
struct Sample {
  std::string id;                      // Unique, non-empty.
  std::string group;                   // Translation group; empty when the file gave none.
  std::vector<double> pose_values;     // The pose exactly as written, in the session's units.
  Eigen::Isometry3d base_from_flange;  // The same pose, translation in mm.
  std::string profile_path;            // Relative to the session folder, as written.
  std::optional<int> side;             // +1 / -1: sign s of METHOD.md section 2, if recorded.
  // Robot configuration as the controller wrote it (FANUC CONFIG, KUKA S/T, ABB confdata):
  // metadata only, written as session.json's optional "config". Empty if none.
  std::string config;
  // Profile points in the laser plane, mm: column 0 is sensor axis profile_axes[0], column 1 is
  // profile_axes[1]. "No return" points are not stored.
  std::vector<Eigen::Vector2d> profile;
  int skipped_points = 0;  // "No return" entries (empty or nan) that were skipped.
};

// A whole session.
struct Session {
  std::string format = "spherecal-session/1";
  std::string name;               // Free text.
  std::string units = "mm";       // "mm" or "m", as written.
  double sphere_radius_mm = 0.0;  // Certified radius.
  PoseConvention convention = PoseConvention::kMatrix;
  std::array<int, 2> profile_axes = {1, 2};  // Sensor axes (0=x,1=y,2=z) of the two columns.
  std::vector<Sample> samples;
  std::filesystem::path folder;  // Where it was read from (empty for an in-memory session).

  // Millimetres per session unit: 1 for "mm", 1000 for "m".
  double LengthToMm() const { return units == "m" ? 1000.0 : 1.0; }
  // The sensor axis (0, 1, 2) normal to the laser plane: the one not in profile_axes.
  int NormalAxis() const { return 3 - profile_axes[0] - profile_axes[1]; }
  // A profile point (u, v) as a 3D point in the sensor frame, mm (normal coordinate 0).
  Eigen::Vector3d SensorPoint(const Eigen::Vector2d& uv) const {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    q[profile_axes[0]] = uv[0];
    q[profile_axes[1]] = uv[1];
    return q;
  }
};

// Name of a sensor axis: 0 -> "x", 1 -> "y", 2 -> "z".
std::string AxisName(int axis);

}  // namespace spherecal
