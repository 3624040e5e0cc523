// Test helper: a calibration result for a simulated session built from its ground truth
// (hand-eye, sphere, sides) and fresh arc fits, without running the solvers, so that the views'
// tests do not depend on the calibration's accuracy.
#pragma once

#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/arc_fit.h"
#include "core/calibration.h"
#include "core/evaluation.h"
#include "core/hand_eye.h"
#include "core/simulator.h"

namespace spherecal {
namespace testing_util {

// Statuses: kFitFailed where the arc does not fit, kOperator for ids in `operator_rejected`,
// kOutsideWindow outside `window` (if given), else kUsed. Centres, eq. 11-13 as the core does.
inline CalibrationResult TruthResult(const SimulatedSession& sim,
                                     std::optional<std::array<double, 2>> window = std::nullopt,
                                     const std::set<std::string>& operator_rejected = {}) {
  const Session& s = sim.session;
  CalibrationResult r;
  r.method = "truth";
  r.window = window;
  r.solution.flange_from_sensor = sim.truth.flange_from_sensor;
  r.solution.sphere_center = sim.truth.sphere_center;
  r.solution.sphere_radius = s.sphere_radius_mm;
  const std::vector<ArcFit> fits = FitArcs(s, ArcFitOptions());
  std::vector<Eigen::Vector3d> centers(s.samples.size(), Eigen::Vector3d::Zero());
  std::vector<std::string> groups;
  std::vector<bool> used;
  for (size_t i = 0; i < s.samples.size(); ++i) {
    SampleResult sr;
    sr.id = s.samples[i].id;
    sr.group = s.samples[i].group;
    sr.arc = fits[i];
    groups.push_back(sr.group);
    if (!sr.arc.ok) {
      sr.status = SampleStatus::kFitFailed;
      sr.reason = sr.arc.reason;
    } else {
      sr.r_over_R = sr.arc.radius / s.sphere_radius_mm;
      CenterObservation o;
      o.base_from_flange = s.samples[i].base_from_flange;
      o.circle_center = s.SensorPoint(sr.arc.center);
      o.circle_radius = sr.arc.radius;
      o.normal_axis = s.NormalAxis();
      o.side = sim.truth.sides[i];
      sr.side = o.side;
      sr.center_sensor = o.SensorCenter(s.sphere_radius_mm);
      sr.center_base = o.base_from_flange * (r.solution.flange_from_sensor * sr.center_sensor);
      centers[i] = sr.center_base;
      if (operator_rejected.count(sr.id)) {
        sr.status = SampleStatus::kOperator;
        sr.reason = "operator";
      } else if (window && (sr.r_over_R < (*window)[0] || sr.r_over_R > (*window)[1])) {
        sr.status = SampleStatus::kOutsideWindow;
        sr.reason = "r/R outside the window";
      }
    }
    used.push_back(sr.status == SampleStatus::kUsed);
    r.used += used.back();
    r.samples.push_back(sr);
  }
  r.groups = ComputeGroupStats(centers, groups, used);
  const std::vector<double> dd = ComputeDeltaD(centers, groups, r.groups);
  for (size_t i = 0; i < r.samples.size(); ++i) {
    r.samples[i].delta_d = r.samples[i].arc.ok ? dd[i] : 0.0;
  }
  r.between_groups = ComputeBetweenGroups(r.groups);
  return r;
}

// The default simulated session (SimulatorOptions{}), made once.
inline const SimulatedSession& DefaultSimulation() {
  static const SimulatedSession sim = Simulate(SimulatorOptions());
  return sim;
}

}  // namespace testing_util
}  // namespace spherecal
