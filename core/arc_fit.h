// Profile -> arc: finds the sphere's circular arc among the points of one laser profile and fits
// a circle to it (METHOD.md section 2, paper eq. 4).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace spherecal {

struct ArcFitOptions {
  // Points closer to the circle than this are inliers, in the consensus step and in the final
  // fit, mm. Default 0.3.
  double inlier_threshold_mm = 0.3;
  // Most random minimal samples (3 points each) of one consensus; fewer are drawn once an
  // all-inlier sample is 99.9% likely to have been seen (at least 12). Default 200.
  int ransac_iterations = 200;
  // Seed of the consensus step's random generator: the fit is deterministic. Default 1.
  unsigned int seed = 1;
  // Fewest inliers for a usable arc. Default 12.
  int min_arc_points = 12;
  // Smallest angle the inliers must span around the centre, degrees. Default 20.
  double min_arc_span_deg = 20.0;
  // Largest accepted r relative to the sphere radius (a circle larger than the sphere cannot be
  // a plane section of it); r up to max_r_over_R * R is kept. Default 1.02.
  double max_r_over_R = 1.02;
  // Smallest accepted r relative to the sphere radius: tinier circles through a few stray points
  // are rejected, as hypotheses and as results. Default 0.05.
  double min_r_over_R = 0.05;
  // The visible arc is one piece: inliers cut off from the arc's main part by an angular gap wider
  // than this (or than 3 times the mean point spacing, if larger) are dropped as strays unless
  // they are at least a tenth as many as the main part (an arc split by a dropout), degrees.
  // 360 disables. Default 15.
  double max_arc_gap_deg = 15.0;

  // True if every field is in range; otherwise false with *error naming the field.
  bool IsValid(std::string* error) const;
};

struct ArcFit {
  bool ok = false;  // False: no usable arc; `reason` says why.
  // Empty if ok. Otherwise one line: "arc fit failed: 11 points (< 12)" (finite input points),
  // "arc fit failed: 9 points on the arc (< 12)", "arc fit failed: arc spans 8.5 deg (< 20 deg)",
  // "arc fit failed: r 36.10 mm > R 34.75 mm", "arc fit failed: r 1.20 mm < 1.74 mm (too small)",
  // "arc fit failed: no circle with ... (collinear?)",
  // "arc fit failed: sphere radius ...", or "arc fit options: <field> must be ..." (bad options).
  std::string reason;
  int points = 0;      // Finite points in the profile (non-finite ones are skipped).
  int arc_points = 0;  // Inliers of the final fit.
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // Circle centre in the plane, mm.
  double radius = 0.0;                               // r, mm.
  double rms = 0.0;                                  // RMS of the inliers' geometric residuals, mm.
  double span_deg = 0.0;     // Angle the inliers span around the centre, degrees.
  std::vector<int> inliers;  // Indices into the input of the final inliers, ascending.
  // Covariance of (centre x, centre y, r) when ok, mm^2: sigma^2 (J^T J)^-1 with J the
  // Jacobian of the inliers' geometric residuals at the final circle (the fit's own normal
  // equations) and sigma^2 = rms^2 n / (n - 3), rms floored at 1e-6 mm (a noise-free fit must
  // not get an infinite weight); 100 I when J^T J is singular or the fit failed.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e2;
};

// Fits the sphere's arc in `points` (mm, in the laser plane). sphere_radius_mm is the certified
// radius R, used to reject circles larger than the sphere. Points with a NaN or infinite
// coordinate (a sensor's "no return") are skipped; `inliers` still indexes the input. Never throws
// on bad data: an unusable profile returns ok == false with a reason, and every output is finite
// (on failure, center/radius/rms/span/inliers describe the best circle found, if any).
// Deterministic: the same input and options give the same output. Thread-safe. About 10 µs for a
// 752-point profile on a 2 GHz core; a profile without an acceptable arc costs up to ~0.5 ms.
ArcFit FitArc(const std::vector<Eigen::Vector2d>& points, double sphere_radius_mm,
              const ArcFitOptions& options = ArcFitOptions());

// Geometric residual of one point against a circle: |‖p − c‖ − r|, mm.
double CircleResidual(const Eigen::Vector2d& p, const Eigen::Vector2d& center, double radius);

}  // namespace spherecal
