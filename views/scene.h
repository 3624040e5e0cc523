// The 3D scene of a calibration, in the robot base frame: the calibrated sphere, every sample's
// laser plane, arc points, fitted arc and sphere-centre observation, the base axes and the sensor
// frame of one selected sample. Pure builders from core results to VTK props: no window, no
// renderer state beyond what AddTo and FrameCamera set.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <vtkActor.h>
#include <vtkLookupTable.h>
#include <vtkProp.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/calibration.h"
#include "core/session.h"
#include "core/simulator.h"
#include "views/style.h"

class vtkRenderer;

namespace spherecal {

struct SceneOptions {
  SensorModel sensor;  // The laser fan (field of view). Default SensorModel().
  // Index (session order) of the sample whose sensor frame and whole field of view are drawn;
  // -1 for none. Default -1.
  int selected_sample = -1;
  // Draw only the selected sample (with the sphere and the axes): an overview of where the
  // sensor was. Default false.
  bool only_selected = false;
  // Name the selected sample's sensor frame ("sensor ID"). Default true; the report's overview,
  // which shows only that sample, turns it off.
  bool label_sensor_frame = true;
  // Draw the selected sample's arc with a wide white halo (SampleProps::arc_highlight), so
  // that it stands out among the others (the window). Default false.
  bool highlight_selected_arc = false;
  // Each sample's laser-plane patch is the part of the sensor's fan within patch_margin * R of
  // the sphere centre, in range and across (the whole fan for the selected sample).
  // Default 1.15.
  double patch_margin = 1.15;
  // The selected sample's patch likewise within this many R of the sphere centre; 0 draws its
  // whole fan. Default 0 (the report's overview shows where the sensor was); the window, framed
  // on the sphere, clips it.
  double selected_patch_margin = 0.0;
  // The selected sample's fan rays, from its sensor to the farthest range. Default true.
  bool fan_rays = true;
  bool residual_bar = true;  // Show the residual scalar bar. Default true.
  // Sphere-centre observations are drawn at c + k (x_i - c): k = 1 is true scale; 0 chooses a
  // round k (1, 2, 5 x 10^n) that spreads the used observations over about a quarter of R,
  // since they lie within a fraction of a millimetre of each other. Displacements are drawn at
  // most 0.9 R long. Default 0 (automatic).
  double center_exaggeration = 0.0;
  // Top of the residual colour scale, mm; 0 chooses a round value at the 98th percentile of the
  // arc points' residuals. Default 0.
  double residual_max_mm = 0.0;
  int font_px = 16;            // Size of labels and the scalar bar's text. Default 16.
  double point_size_px = 4.0;  // Arc points. Default 4.
  double line_width_px = 2.5;  // Fitted arcs and axes. Default 2.5.
  // Make the VTK props. False makes only the geometry and the numbers (SampleProps::outline
  // ..., Scene::frame_points, residual_max_mm ...), for a window that draws them with a
  // LiveScene: a scene's ~200 props cost ~10 ms to make and free. Default true.
  bool props = true;
  // With props: also the sphere, the base axes and the residual bar (if residual_bar). False
  // for a selection drawn over a LiveScene, which has them. Default true.
  bool context = true;
};

// The props of one sample. Props a sample cannot have (no arc: no points, arc, centre) are null.
struct SampleProps {
  int index = 0;  // In session order.
  std::string id;
  SampleStatus status = SampleStatus::kUsed;
  vtkSmartPointer<vtkActor> patch;          // Translucent fan patch, status colour.
  vtkSmartPointer<vtkActor> patch_outline;  // Its outline.
  vtkSmartPointer<vtkActor> points;         // Arc inliers in base, coloured by residual.
  vtkSmartPointer<vtkActor> arc;            // Fitted arc as a polyline.
  vtkSmartPointer<vtkActor> center;         // Sphere-centre observation glyph, status colour.
  // The selected sample's arc only: a wide white halo behind its line and points, so that the
  // selected arc stands out among the others.
  vtkSmartPointer<vtkActor> arc_highlight;
  int arc_point_count = 0;                                 // Points in `points`.
  Eigen::Vector3d center_drawn = Eigen::Vector3d::Zero();  // Where the glyph is, base, mm.
  bool has_arc = false;  // The arc fit succeeded: points, arc and centre exist.
  // The sensor model's fan holds the sample's arc (FanHoldsProfile): its patch is a part of
  // the fan; else a disc around the sphere centre in its plane, and no fan rays.
  bool fan_fits = true;
  // What the actors draw, base frame, mm (also without actors): the patch outline (near arc,
  // then far arc back), the fitted arc's polyline, the arc inliers and their residuals.
  std::vector<Eigen::Vector3d> outline, arc_polyline, arc_points;
  std::vector<double> residuals_mm;
  Rgb color{};  // Status colour.
};

struct Scene {
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // Of the calibration, base, mm.
  double sphere_radius_mm = 1.0;
  vtkSmartPointer<vtkSphereSource> sphere_source;  // Centre and radius of the calibration.
  vtkSmartPointer<vtkActor> sphere;                // Translucent.
  std::vector<SampleProps> samples;                // In session order.
  vtkSmartPointer<vtkLookupTable> residual_lut;    // 0 .. residual_max_mm.
  vtkSmartPointer<vtkScalarBarActor> residual_bar;
  // Base axes X, Y, Z as an orientation triad at the origin, 1 long (a corner renderer shows
  // them: AddTriadTo, SyncTriadCamera); not added by AddTo.
  std::vector<vtkSmartPointer<vtkProp>> base_axes;
  std::vector<vtkSmartPointer<vtkProp>> sensor_frame;  // Of the selected sample; may be empty.
  double center_exaggeration = 1.0;                    // The k used.
  double center_radius_mm = 1.0;                       // Of the centre glyphs.
  double residual_max_mm = 0.0;                        // The colour scale's top used.
  // Box of the sphere, the patches and the sensor frame: what the camera must show. Base, mm.
  Eigen::AlignedBox3d bounds;
  // Points whose projections the camera must contain (corners of the patches, sphere extremes,
  // axes tips).
  std::vector<Eigen::Vector3d> frame_points;
  // What a view framed on the calibration shows: the sphere's box and points along every
  // fitted arc (no patch, fan or sensor frame).
  std::vector<Eigen::Vector3d> focus_points;
  Eigen::Vector3d mean_plane_normal = Eigen::Vector3d::UnitX();  // Of the laser planes, base.

  // Adds every prop but the base axes to `renderer`.
  void AddTo(vtkRenderer* renderer) const;
  // Adds the base axes triad to `renderer` (a small corner viewport).
  void AddTriadTo(vtkRenderer* renderer) const;
};

// A scene's props for a window that renders often, kept and updated in place: the samples
// drawn with one actor per kind (fan patches, patch outlines, arc points, fitted arcs, centre
// glyphs; each sample's cells in its status colour), the sphere, the residual bar and the base
// axes triad. With llvmpipe each actor costs about 0.2 ms a render whatever its size, so a
// scene's ~150 per-sample actors cost ~25 ms a frame and these a few; and since Update()
// replaces geometry, colours and labels in place (the actors, mappers and text stay in their
// renderer, text is re-rendered only when it changed), a new result adds or removes no prop.
// Cells carry their sample's index (session order, cell array "sample") for picking. Looks as
// BuildScene's props of unselected samples.
class LiveScene {
 public:
  // Sizes (fonts, points, lines) from `options`.
  explicit LiveScene(const SceneOptions& options = SceneOptions());
  // Draws `scene` (its geometry: SceneOptions::props may be false). The patch and outline of
  // session index `skip_patch` are left out (-1: none), for a selection that draws its own.
  void Update(const Scene& scene, int skip_patch = -1);
  // Only the patches and outlines, from the scene of the last Update (a new selection).
  void UpdatePatches(const Scene& scene, int skip_patch);
  // Adds the samples' actors, the sphere and the residual bar to `renderer`.
  void AddTo(vtkRenderer* renderer) const;
  // Adds the base axes triad to `renderer` (a small corner viewport; see SyncTriadCamera).
  void AddTriadTo(vtkRenderer* renderer) const;
  // The merged points and arcs: what a click picks (centre glyphs are picked by projection).
  std::vector<vtkActor*> Pickable() const;
  // The sample of cell `cell` of `prop` (one of the merged actors); -1 for none.
  int SampleOf(const vtkProp* prop, vtkIdType cell) const;
  vtkActor* patches() const { return patches_; }
  vtkActor* outlines() const { return outlines_; }
  vtkActor* points() const { return points_; }
  vtkActor* arcs() const { return arcs_; }
  vtkActor* centers() const { return centers_; }
  vtkActor* sphere() const { return sphere_; }
  vtkScalarBarActor* residual_bar() const { return residual_bar_; }
  vtkLookupTable* residual_lut() const { return residual_lut_; }

 private:
  SceneOptions options_;
  vtkSmartPointer<vtkActor> patches_, outlines_, points_, arcs_, centers_;
  vtkSmartPointer<vtkSphereSource> sphere_source_;
  vtkSmartPointer<vtkActor> sphere_;
  vtkSmartPointer<vtkLookupTable> residual_lut_;
  vtkSmartPointer<vtkScalarBarActor> residual_bar_;
  std::vector<vtkSmartPointer<vtkProp>> base_axes_;
};

// Base-frame pose of a sample's sensor: base_from_flange * flange_from_sensor.
Eigen::Isometry3d BaseFromSensor(const Session& session, const CalibrationResult& result,
                                 int sample);

// Outline of a part of a sample's fan: ranges [near, far] (mm), fan angles [from, to] (deg,
// 0 = straight ahead, within +-half angle), `steps` + 1 points on each arc: first the near arc
// from `from` to `to`, then the far arc back. Sensor frame, mm.
std::vector<Eigen::Vector3d> FanOutline(const Session& session, double near_mm, double far_mm,
                                        double from_deg, double to_deg, int steps);

// Outline of a disc of `radius_mm` around (cu, cv) in the laser plane (profile coordinates),
// in FanOutline's form (a lower half circle, then the upper one back; `steps` + 1 points each).
// Sensor frame, mm.
std::vector<Eigen::Vector3d> DiscOutline(const Session& session, double cu, double cv,
                                         double radius_mm, int steps);

// Whether `sensor`'s fan holds a sample's profile: all but 2% of the arc's inliers within its
// ranges and angle (1 mm of slack); without an arc, whether the point (cu, cv) (the sphere
// centre in the plane) is within `margin_mm` of the fan. A real sensor whose ranges or origin
// differ from the model's does not.
bool FanHoldsProfile(const std::vector<Eigen::Vector2d>& profile, const ArcFit& arc, double cu,
                     double cv, double margin_mm, const SensorModel& sensor);

// Angles (rad, around fit.center, counter-clockwise from profile axis 0) from the start to the
// end of the arc the fit's inliers cover: the complement of the largest gap between them.
// {0, 2 pi} with fewer than two inliers.
std::pair<double, double> ArcAngleRange(const std::vector<Eigen::Vector2d>& profile,
                                        const ArcFit& fit);

// Builds the scene. `result` must belong to `session` (same samples, in order).
Scene BuildScene(const Session& session, const CalibrationResult& result,
                 const SceneOptions& options = SceneOptions());

// Points the camera of `renderer` at the scene from a 3/4 view from above (base z up, looking
// obliquely across the laser planes) and moves it so every frame point is inside the view of
// the given aspect ratio (width / height) with a small margin, leaving the top and bottom
// fractions of the view free (for captions and legends).
void FrameCamera(const Scene& scene, double aspect, vtkRenderer* renderer, double free_top = 0.0,
                 double free_bottom = 0.0);
// The same, with the scene's 3/4 view direction, framing `points` instead of the frame points.
void FrameCameraOn(const Scene& scene, const std::vector<Eigen::Vector3d>& points, double aspect,
                   vtkRenderer* renderer, double free_top = 0.0, double free_bottom = 0.0);
// Moves the camera of `renderer` along its own viewing direction (keeping it and its view-up)
// and sideways so that every point of `points` is inside the view, as FrameCamera does.
void FrameAlongView(const std::vector<Eigen::Vector3d>& points, double aspect,
                    vtkRenderer* renderer, double free_top = 0.0, double free_bottom = 0.0);

// Gives `triad`'s camera the viewing direction of `view`'s, looking at the origin (where
// Scene::base_axes are), in parallel projection showing the unit axes whole.
void SyncTriadCamera(vtkRenderer* view, vtkRenderer* triad);

}  // namespace spherecal
