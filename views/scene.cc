#include "views/scene.h"

#include <algorithm>
#include <cmath>

#include <vtkActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3D.h>
#include <vtkIntArray.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "views/style.h"

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// How the samples are drawn, by BuildScene's actors and by LiveScene.
constexpr double kPatchOpacity = 0.025, kSelectedPatchOpacity = 0.12;
constexpr double kOutlineOpacity = 0.22, kSelectedOutlineOpacity = 0.9;
constexpr double kOutlineWidth = 1.0, kSelectedOutlineWidth = 1.5;
constexpr double kGlyphSpecular = 0.3;
constexpr double kGlyphRadius = 0.03;  // Of the sphere's radius.
constexpr int kGlyphTheta = 16, kGlyphPhi = 12;
// The selected arc's halo: white (the scene's arcs and points are dark), its width in the
// arcs' line widths.
constexpr Rgb kSelectedArcColor = {1.0, 1.0, 1.0};
constexpr double kSelectedArcWidth = 4.5;

// Largest 1, 2 or 5 times a power of ten not above v (v > 0).
double NiceFloor(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= v) return m * p;
  }
  return p;
}

// Smallest 1, 2, 2.5 or 5 times a power of ten not below v (v > 0).
double NiceCeil(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= v * (1 - 1e-9)) return m * p;
  }
  return 10 * p;
}

vtkSmartPointer<vtkPoints> ToPoints(const std::vector<Eigen::Vector3d>& pts) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  for (const auto& p : pts) points->InsertNextPoint(p.x(), p.y(), p.z());
  return points;
}

vtkSmartPointer<vtkActor> ActorFor(vtkPolyData* data, const Rgb& color) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(color[0], color[1], color[2]);
  return actor;
}

// A polyline through `pts`, closed if `closed`.
vtkSmartPointer<vtkActor> LineActor(const std::vector<Eigen::Vector3d>& pts, const Rgb& color,
                                    double width, bool closed = false) {
  vtkNew<vtkPolyData> data;
  data->SetPoints(ToPoints(pts));
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(static_cast<int>(pts.size()) + (closed ? 1 : 0));
  for (size_t i = 0; i < pts.size(); ++i) lines->InsertCellPoint(static_cast<vtkIdType>(i));
  if (closed) lines->InsertCellPoint(0);
  data->SetLines(lines);
  auto actor = ActorFor(data, color);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->LightingOff();
  return actor;
}

// The quads of a fan patch whose outline (near arc, then far arc back, `points` in all) starts
// at point id `first`: quads between the arcs, so the non-convex annular sector is drawn
// right. Returns how many.
int AddFanQuads(vtkIdType first, size_t points, vtkCellArray* quads) {
  const vtkIdType n = static_cast<vtkIdType>(points) / 2;
  for (vtkIdType i = 0; i + 1 < n; ++i) {
    const vtkIdType quad[4] = {first + i, first + i + 1, first + 2 * n - 2 - i,
                               first + 2 * n - 1 - i};
    quads->InsertNextCell(4, quad);
  }
  return static_cast<int>(std::max<vtkIdType>(0, n - 1));
}

// A fan patch from its outline (see AddFanQuads).
vtkSmartPointer<vtkActor> PatchActor(const std::vector<Eigen::Vector3d>& outline, const Rgb& color,
                                     double opacity) {
  vtkNew<vtkPolyData> data;
  data->SetPoints(ToPoints(outline));
  vtkNew<vtkCellArray> quads;
  AddFanQuads(0, outline.size(), quads);
  data->SetPolys(quads);
  auto actor = ActorFor(data, color);
  vtkProperty* p = actor->GetProperty();
  p->SetOpacity(opacity);
  p->LightingOff();
  p->BackfaceCullingOff();
  return actor;
}

vtkSmartPointer<vtkBillboardTextActor3D> Label(const std::string& text, const Eigen::Vector3d& at,
                                               const Rgb& color, int font_px, bool bold) {
  auto label = vtkSmartPointer<vtkBillboardTextActor3D>::New();
  label->SetInput(DisplayText(text).c_str());
  label->SetPosition(at.x(), at.y(), at.z());
  ApplyFont(label->GetTextProperty(), bold ? FontFace::kSansBold : FontFace::kSans, font_px, color);
  label->GetTextProperty()->SetJustificationToCentered();
  label->GetTextProperty()->SetVerticalJustificationToCentered();
  label->SetForceOpaque(true);
  return label;
}

// Three axis lines from `origin` along the columns of `axes`, `length` long, with labels.
void AddAxes(const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes, double length,
             const std::array<std::string, 3>& names, const std::string& caption, int font_px,
             double width, std::vector<vtkSmartPointer<vtkProp>>* props,
             std::vector<Eigen::Vector3d>* frame_points) {
  static const Rgb kAxisColors[] = {okabe_ito::kVermillion, okabe_ito::kBluishGreen,
                                    okabe_ito::kBlue};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d tip = origin + axes.col(k).normalized() * length;
    props->push_back(LineActor({origin, tip}, kAxisColors[k], width * 1.4));
    const Eigen::Vector3d at = origin + axes.col(k).normalized() * length * 1.18;
    props->push_back(Label(names[k], at, kAxisColors[k], font_px, true));
    frame_points->push_back(at);
  }
  if (!caption.empty()) {
    const Eigen::Vector3d at =
        origin - (axes.col(0) + axes.col(1) + axes.col(2)).normalized() * length * 0.35;
    props->push_back(Label(caption, at, kTextColor, font_px, false));
  }
  frame_points->push_back(origin);
}

}  // namespace

namespace {

vtkSmartPointer<vtkActor> SphereActor(vtkSphereSource* source, const Eigen::Vector3d& c,
                                      double radius) {
  source->SetCenter(c.x(), c.y(), c.z());
  source->SetRadius(radius);
  source->SetThetaResolution(72);
  source->SetPhiResolution(48);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  auto sphere = vtkSmartPointer<vtkActor>::New();
  sphere->SetMapper(mapper);
  vtkProperty* p = sphere->GetProperty();
  p->SetColor(kSphereColor[0], kSphereColor[1], kSphereColor[2]);
  p->SetOpacity(0.28);
  p->SetSpecular(0.25);
  p->SetSpecularPower(30);
  return sphere;
}

vtkSmartPointer<vtkLookupTable> ResidualLookupTable(double max_mm) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetRange(0.0, max_mm);
  for (int k = 0; k < 256; ++k) {
    const Rgb col = ResidualColor(k / 255.0, 1.0);
    lut->SetTableValue(k, col[0], col[1], col[2], 1.0);
  }
  lut->Build();
  return lut;
}

std::vector<vtkSmartPointer<vtkProp>> BaseAxes(const SceneOptions& o) {
  std::vector<vtkSmartPointer<vtkProp>> axes;
  std::vector<Eigen::Vector3d> ignored;
  AddAxes(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 1.0, {"X", "Y", "Z"}, "", o.font_px,
          o.line_width_px, &axes, &ignored);
  return axes;
}

// Labels at round values (the top is 1, 2, 2.5 or 5 times a power of ten). Setting the same
// values again leaves the bar unmodified (its text is not laid out again).
void SetResidualBarLabels(vtkScalarBarActor* bar, double max_mm) {
  const double p = std::pow(10.0, std::floor(std::log10(max_mm) + 1e-9));
  const double m = max_mm / p;
  const int labels = m > 1.5 && m < 2.2 ? 5 : 6;
  const double step = max_mm / (labels - 1);
  int decimals = 0;
  while (decimals < 6 && std::abs(std::round(step * std::pow(10.0, decimals)) -
                                  step * std::pow(10.0, decimals)) > 1e-6) {
    ++decimals;
  }
  bar->SetNumberOfLabels(labels);
  bar->SetLabelFormat(Format("%%.%df", decimals).c_str());
}

vtkSmartPointer<vtkScalarBarActor> ResidualBar(vtkLookupTable* lut, double max_mm,
                                               const SceneOptions& o) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(DisplayText("arc point residual |‖x − c‖ − R| (mm)").c_str());
  bar->SetOrientationToHorizontal();
  SetResidualBarLabels(bar, max_mm);
  bar->SetTextPositionToSucceedScalarBar();
  bar->UnconstrainedFontSizeOn();
  ApplyFont(bar->GetTitleTextProperty(), FontFace::kSans, o.font_px);
  ApplyFont(bar->GetLabelTextProperty(), FontFace::kSans, o.font_px);
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->SetPosition(0.58, 0.03);
  bar->SetPosition2(0.36, 0.13);
  bar->SetBarRatio(0.25);
  return bar;
}

}  // namespace

void Scene::AddTo(vtkRenderer* renderer) const {
  for (const SampleProps& s : samples) {
    for (vtkActor* a : {s.points.Get(), s.arc_highlight.Get(), s.arc.Get(), s.center.Get(),
                        s.patch_outline.Get(), s.patch.Get()}) {
      if (a != nullptr) renderer->AddActor(a);
    }
  }
  for (const auto& p : sensor_frame) renderer->AddViewProp(p);
  renderer->AddActor(sphere);
  if (residual_bar) renderer->AddViewProp(residual_bar);
}

std::pair<double, double> ArcAngleRange(const std::vector<Eigen::Vector2d>& profile,
                                        const ArcFit& fit) {
  std::vector<double> a;
  for (int idx : fit.inliers) {
    const Eigen::Vector2d d = profile[idx] - fit.center;
    a.push_back(std::atan2(d.y(), d.x()));
  }
  if (a.size() < 2) return {0.0, 2 * kPi};
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2 * kPi - a.back();
  double start = a.front();
  for (size_t i = 1; i < a.size(); ++i) {
    if (a[i] - a[i - 1] > gap) {
      gap = a[i] - a[i - 1];
      start = a[i];
    }
  }
  return {start, start + 2 * kPi - gap};
}

void Scene::AddTriadTo(vtkRenderer* renderer) const {
  for (const auto& p : base_axes) renderer->AddViewProp(p);
}

namespace {

vtkSmartPointer<vtkActor> MergedActor() {
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

vtkPolyData* PolyDataOf(const vtkActor* actor) {
  return vtkPolyData::SafeDownCast(const_cast<vtkActor*>(actor)->GetMapper()->GetInput());
}

// A colour component, 0..1, as a byte.
unsigned char ColorByte(double v) {
  return static_cast<unsigned char>(std::clamp(std::lround(v * 255.0), 0l, 255l));
}

// Cells of one kind of the merged samples, each tagged with its sample and its colour.
class Cells {
 public:
  Cells() {
    points_->SetDataTypeToDouble();
    samples_->SetName("sample");
    colors_->SetName("color");
    colors_->SetNumberOfComponents(3);
  }
  // Points of a cell; returns the first one's id.
  vtkIdType Add(const std::vector<Eigen::Vector3d>& pts) {
    const vtkIdType first = points_->GetNumberOfPoints();
    for (const auto& p : pts) points_->InsertNextPoint(p.x(), p.y(), p.z());
    return first;
  }
  void Tag(int sample, const Rgb& color, int cells) {
    const unsigned char rgb[3] = {ColorByte(color[0]), ColorByte(color[1]), ColorByte(color[2])};
    for (int k = 0; k < cells; ++k) {
      samples_->InsertNextValue(sample);
      colors_->InsertNextTypedTuple(rgb);
    }
  }
  // Into `actor`'s polydata, with `cells` as its verts, lines or polys.
  void Finish(vtkActor* actor, vtkCellArray* verts, vtkCellArray* lines, vtkCellArray* polys) {
    vtkPolyData* data = PolyDataOf(actor);
    data->Initialize();
    data->SetPoints(points_);
    if (verts != nullptr) data->SetVerts(verts);
    if (lines != nullptr) data->SetLines(lines);
    if (polys != nullptr) data->SetPolys(polys);
    data->GetCellData()->AddArray(samples_);
    data->GetCellData()->SetScalars(colors_);
    data->Modified();
    actor->SetVisibility(data->GetNumberOfCells() > 0);
  }

 private:
  vtkNew<vtkPoints> points_;
  vtkNew<vtkIntArray> samples_;
  vtkNew<vtkUnsignedCharArray> colors_;
};

void UseCellColors(vtkActor* actor) {
  auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
}

}  // namespace

LiveScene::LiveScene(const SceneOptions& options)
    : options_(options),
      patches_(MergedActor()),
      outlines_(MergedActor()),
      points_(MergedActor()),
      arcs_(MergedActor()),
      centers_(MergedActor()),
      residual_lut_(ResidualLookupTable(1.0)) {
  for (vtkActor* a : {patches_.Get(), outlines_.Get(), arcs_.Get(), centers_.Get()}) {
    UseCellColors(a);
  }
  for (vtkActor* a : {patches_.Get(), outlines_.Get(), arcs_.Get()}) {
    a->GetProperty()->LightingOff();
  }
  patches_->GetProperty()->SetOpacity(kPatchOpacity);
  patches_->GetProperty()->BackfaceCullingOff();
  outlines_->GetProperty()->SetOpacity(kOutlineOpacity);
  outlines_->GetProperty()->SetLineWidth(static_cast<float>(kOutlineWidth));
  points_->GetProperty()->SetRenderPointsAsSpheres(true);
  centers_->GetProperty()->SetSpecular(kGlyphSpecular);
  auto* points = vtkPolyDataMapper::SafeDownCast(points_->GetMapper());
  points->SetScalarModeToUsePointData();
  points->UseLookupTableScalarRangeOn();
  points->ScalarVisibilityOn();
  points->SetLookupTable(residual_lut_);
  points_->GetProperty()->SetPointSize(static_cast<float>(options_.point_size_px));
  arcs_->GetProperty()->SetLineWidth(static_cast<float>(options_.line_width_px));
  sphere_source_ = vtkSmartPointer<vtkSphereSource>::New();
  sphere_ = SphereActor(sphere_source_, Eigen::Vector3d::Zero(), 1.0);
  residual_bar_ = ResidualBar(residual_lut_, 1.0, options_);
  base_axes_ = BaseAxes(options_);
}

void LiveScene::UpdatePatches(const Scene& scene, int skip_patch) {
  Cells patch, outline;
  vtkNew<vtkCellArray> quads, outline_lines;
  for (const SampleProps& s : scene.samples) {
    if (s.index == skip_patch || s.outline.empty()) continue;
    // As PatchActor and LineActor: quads between the near and the far arc; a closed line.
    patch.Tag(s.index, s.color, AddFanQuads(patch.Add(s.outline), s.outline.size(), quads));
    const vtkIdType o0 = outline.Add(s.outline);
    outline_lines->InsertNextCell(static_cast<int>(s.outline.size()) + 1);
    for (size_t k = 0; k < s.outline.size(); ++k) outline_lines->InsertCellPoint(o0 + k);
    outline_lines->InsertCellPoint(o0);
    outline.Tag(s.index, s.color, 1);
  }
  patch.Finish(patches_, nullptr, nullptr, quads);
  outline.Finish(outlines_, nullptr, outline_lines, nullptr);
}

void LiveScene::Update(const Scene& scene, int skip_patch) {
  UpdatePatches(scene, skip_patch);
  Cells point, arc;
  vtkNew<vtkCellArray> verts, arc_lines;
  vtkNew<vtkDoubleArray> residuals;
  residuals->SetName("residual_mm");
  vtkNew<vtkPoints> centers;
  centers->SetDataTypeToDouble();
  vtkNew<vtkUnsignedCharArray> center_colors;
  center_colors->SetName("color");
  center_colors->SetNumberOfComponents(3);
  for (const SampleProps& s : scene.samples) {
    if (!s.has_arc) continue;
    const vtkIdType p0 = point.Add(s.arc_points);
    for (size_t k = 0; k < s.arc_points.size(); ++k) {
      const vtkIdType id = p0 + static_cast<vtkIdType>(k);
      verts->InsertNextCell(1, &id);
      residuals->InsertNextValue(s.residuals_mm[k]);
    }
    point.Tag(s.index, s.color, static_cast<int>(s.arc_points.size()));
    const vtkIdType a0 = arc.Add(s.arc_polyline);
    arc_lines->InsertNextCell(static_cast<int>(s.arc_polyline.size()));
    for (size_t k = 0; k < s.arc_polyline.size(); ++k) arc_lines->InsertCellPoint(a0 + k);
    arc.Tag(s.index, s.color, 1);
    centers->InsertNextPoint(s.center_drawn.data());
    const unsigned char rgb[3] = {ColorByte(s.color[0]), ColorByte(s.color[1]),
                                  ColorByte(s.color[2])};
    center_colors->InsertNextTypedTuple(rgb);
  }
  point.Finish(points_, verts, nullptr, nullptr);
  PolyDataOf(points_)->GetPointData()->SetScalars(residuals);
  arc.Finish(arcs_, nullptr, arc_lines, nullptr);
  // The sphere and the colour scale: setting unchanged values modifies nothing.
  sphere_source_->SetCenter(scene.sphere_center.data());
  sphere_source_->SetRadius(scene.sphere_radius_mm);
  residual_lut_->SetRange(0.0, scene.residual_max_mm);
  SetResidualBarLabels(residual_bar_, scene.residual_max_mm);

  // The centre glyphs: a sphere at each centre (as BuildScene's), in its sample's colour.
  vtkNew<vtkPolyData> at;
  at->SetPoints(centers);
  at->GetPointData()->SetScalars(center_colors);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(scene.center_radius_mm);
  sphere->SetThetaResolution(kGlyphTheta);
  sphere->SetPhiResolution(kGlyphPhi);
  vtkNew<vtkGlyph3D> glyphs;
  glyphs->SetInputData(at);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->ScalingOff();
  glyphs->OrientOff();
  glyphs->SetColorModeToColorByScalar();
  glyphs->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  glyphs->Update();
  vtkPolyData* data = PolyDataOf(centers_);
  data->ShallowCopy(glyphs->GetOutput());
  auto* mapper = vtkPolyDataMapper::SafeDownCast(centers_->GetMapper());
  mapper->SetScalarModeToUsePointData();
  centers_->SetVisibility(centers->GetNumberOfPoints() > 0);
}

void LiveScene::AddTo(vtkRenderer* renderer) const {
  for (vtkActor* a : {points_.Get(), arcs_.Get(), centers_.Get(), outlines_.Get(), patches_.Get(),
                      sphere_.Get()}) {
    renderer->AddActor(a);
  }
  if (options_.residual_bar) renderer->AddViewProp(residual_bar_);
}

void LiveScene::AddTriadTo(vtkRenderer* renderer) const {
  for (const auto& p : base_axes_) renderer->AddViewProp(p);
}

std::vector<vtkActor*> LiveScene::Pickable() const { return {points_.Get(), arcs_.Get()}; }

int LiveScene::SampleOf(const vtkProp* prop, vtkIdType cell) const {
  for (vtkActor* a : {patches_.Get(), outlines_.Get(), points_.Get(), arcs_.Get()}) {
    if (a != prop) continue;
    auto* index = vtkIntArray::SafeDownCast(PolyDataOf(a)->GetCellData()->GetArray("sample"));
    if (index == nullptr || cell < 0 || cell >= index->GetNumberOfValues()) return -1;
    return index->GetValue(cell);
  }
  return -1;
}

Eigen::Isometry3d BaseFromSensor(const Session& session, const CalibrationResult& result,
                                 int sample) {
  return session.samples[sample].base_from_flange * result.solution.flange_from_sensor;
}

std::vector<Eigen::Vector3d> FanOutline(const Session& session, double near_mm, double far_mm,
                                        double from_deg, double to_deg, int steps) {
  std::vector<Eigen::Vector3d> out;
  for (int pass = 0; pass < 2; ++pass) {
    const double range = pass == 0 ? near_mm : far_mm;
    for (int i = 0; i <= steps; ++i) {
      const int j = pass == 0 ? i : steps - i;
      const double t = (from_deg + (to_deg - from_deg) * j / steps) * kPi / 180.0;
      out.push_back(session.SensorPoint(Eigen::Vector2d(std::sin(t), std::cos(t)) * range));
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> DiscOutline(const Session& session, double cu, double cv,
                                         double radius_mm, int steps) {
  // As FanOutline's: a lower half circle from left to right, then the upper one back, so
  // that the quads between the two (AddFanQuads) fill the disc.
  std::vector<Eigen::Vector3d> out;
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i <= steps; ++i) {
      const int j = pass == 0 ? i : steps - i;
      const double a = kPi * j / steps;
      const double u = cu - radius_mm * std::cos(a);
      const double v = cv + (pass == 0 ? -1.0 : 1.0) * radius_mm * std::sin(a);
      out.push_back(session.SensorPoint(Eigen::Vector2d(u, v)));
    }
  }
  return out;
}

bool FanHoldsProfile(const std::vector<Eigen::Vector2d>& profile, const ArcFit& arc, double cu,
                     double cv, double margin_mm, const SensorModel& sensor) {
  auto inside = [&](const Eigen::Vector2d& p, double slack_mm) {
    const double range = p.norm();
    const double angle = std::abs(std::atan2(p.x(), p.y())) * 180.0 / kPi;
    return p.y() > 0 && range >= sensor.min_range_mm - slack_mm &&
           range <= sensor.max_range_mm + slack_mm &&
           angle <= sensor.half_angle_deg + std::atan2(slack_mm, range) * 180.0 / kPi;
  };
  if (!arc.ok || arc.inliers.empty()) {
    // No arc: the sphere's neighbourhood must reach into the fan.
    return inside(Eigen::Vector2d(cu, cv), margin_mm);
  }
  // Up to 2% of the arc's points (or 1 mm) outside the fan: a model that holds the profile.
  size_t outside = 0;
  for (int idx : arc.inliers) outside += !inside(profile[idx], 1.0);
  return outside <= arc.inliers.size() / 50;
}

Scene BuildScene(const Session& session, const CalibrationResult& result, const SceneOptions& o) {
  Scene scene;
  const Eigen::Vector3d c = result.solution.sphere_center;
  const double radius =
      result.solution.sphere_radius > 0 ? result.solution.sphere_radius : session.sphere_radius_mm;
  const int normal_axis = session.NormalAxis();
  const int n = static_cast<int>(session.samples.size());

  scene.sphere_center = c;
  scene.sphere_radius_mm = radius;
  if (o.props && o.context) {
    scene.sphere_source = vtkSmartPointer<vtkSphereSource>::New();
    scene.sphere = SphereActor(scene.sphere_source, c, radius);
  }
  for (int k = 0; k < 8; ++k) {
    scene.frame_points.push_back(
        c + radius * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1));
  }
  scene.focus_points = scene.frame_points;

  // Residuals of every arc point against the calibrated sphere, for the colour scale.
  std::vector<std::vector<Eigen::Vector3d>> arc_points(n);
  std::vector<std::vector<double>> residuals(n);
  std::vector<double> all_residuals;
  for (int i = 0; i < n; ++i) {
    const SampleResult& r = result.samples[i];
    if (!r.arc.ok) continue;
    const Eigen::Isometry3d pose = BaseFromSensor(session, result, i);
    for (int idx : r.arc.inliers) {
      const Eigen::Vector3d x = pose * session.SensorPoint(session.samples[i].profile[idx]);
      arc_points[i].push_back(x);
      residuals[i].push_back(std::abs((x - c).norm() - radius));
      all_residuals.push_back(residuals[i].back());
    }
  }
  scene.residual_max_mm = o.residual_max_mm;
  if (!(scene.residual_max_mm > 0)) {
    double p98 = 0.05;
    if (!all_residuals.empty()) {
      const size_t k = static_cast<size_t>(0.98 * (all_residuals.size() - 1));
      std::nth_element(all_residuals.begin(), all_residuals.begin() + k, all_residuals.end());
      p98 = std::max(all_residuals[k], 1e-4);
    }
    scene.residual_max_mm = NiceCeil(p98);
  }
  if (o.props) scene.residual_lut = ResidualLookupTable(scene.residual_max_mm);

  // Exaggeration of the centre observations' deviations.
  double max_dev = 0.0;
  for (const SampleResult& r : result.samples) {
    if (r.arc.ok && r.status == SampleStatus::kUsed) {
      max_dev = std::max(max_dev, (r.center_base - c).norm());
    }
  }
  scene.center_exaggeration = o.center_exaggeration;
  if (!(scene.center_exaggeration > 0)) {
    scene.center_exaggeration =
        max_dev > 1e-9 ? std::max(1.0, NiceFloor(0.4 * radius / max_dev)) : 1.0;
  }

  scene.center_radius_mm = kGlyphRadius * radius;

  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const SampleResult& r = result.samples[i];
    SampleProps props;
    props.index = i;
    props.id = r.id;
    props.status = r.status;
    const Rgb color = StatusColor(r.status);
    const Eigen::Isometry3d pose = BaseFromSensor(session, result, i);
    Eigen::Vector3d normal = pose.linear().col(normal_axis);
    if (normal_sum.norm() > 0 && normal.dot(normal_sum) < 0) normal = -normal;
    normal_sum += normal;

    const bool selected = i == o.selected_sample;
    if (o.only_selected && !selected) continue;
    // Patch: the part of the fan within patch_margin * R of the sphere centre, or, where the
    // sensor model's fan does not hold the sample's profile (a real sensor whose ranges or
    // origin differ from the model's), the disc of that radius around the sphere centre in
    // the plane: never a fragment of the model's fan far from the sphere.
    const double half = o.sensor.half_angle_deg;
    double near = o.sensor.min_range_mm, far = o.sensor.max_range_mm, from = -half, to = half;
    const Eigen::Vector3d cs = pose.inverse() * c;
    const double cu = cs[session.profile_axes[0]], cv = cs[session.profile_axes[1]];
    const bool clipped = !selected || o.selected_patch_margin > 0;
    const double m = (selected && clipped ? o.selected_patch_margin : o.patch_margin) * radius;
    props.fan_fits = FanHoldsProfile(session.samples[i].profile, r.arc, cu, cv, m, o.sensor);
    if (clipped && props.fan_fits) {
      const double rho = std::hypot(cu, cv);
      near = std::clamp(rho - m, o.sensor.min_range_mm, o.sensor.max_range_mm);
      far = std::clamp(rho + m, o.sensor.min_range_mm, o.sensor.max_range_mm);
      if (far - near < 1.0) far = std::min(o.sensor.max_range_mm, near + 1.0);
      const double mid = std::atan2(cu, cv) * 180.0 / kPi;
      const double width = std::atan2(m, std::max(rho, 1.0)) * 180.0 / kPi;
      from = std::clamp(mid - width, -half, half);
      to = std::clamp(mid + width, -half, half);
      if (to - from < 0.5) to = std::min(half, from + 0.5);
    }
    props.color = color;
    props.outline = props.fan_fits ? FanOutline(session, near, far, from, to, 24)
                                   : DiscOutline(session, cu, cv, m, 24);
    for (auto& p : props.outline) p = pose * p;
    for (size_t k = 0; k < props.outline.size(); k += 6) {
      scene.frame_points.push_back(props.outline[k]);
    }
    scene.frame_points.push_back(props.outline.back());
    if (r.arc.ok) {
      props.has_arc = true;
      props.arc_points = std::move(arc_points[i]);
      props.residuals_mm = std::move(residuals[i]);
      props.arc_point_count = static_cast<int>(props.arc_points.size());
      // Fitted arc over the inliers' span.
      const auto [a0, a1] = ArcAngleRange(session.samples[i].profile, r.arc);
      constexpr int kSteps = 64;
      for (int k = 0; k <= kSteps; ++k) {
        const double a = a0 + (a1 - a0) * k / kSteps;
        const Eigen::Vector2d uv =
            r.arc.center + r.arc.radius * Eigen::Vector2d(std::cos(a), std::sin(a));
        props.arc_polyline.push_back(pose * session.SensorPoint(uv));
      }
      // Centre observation, its deviation exaggerated.
      Eigen::Vector3d d = (r.center_base - c) * scene.center_exaggeration;
      if (d.norm() > 0.9 * radius) d *= 0.9 * radius / d.norm();
      props.center_drawn = c + d;
      for (size_t k = 0; k < props.arc_polyline.size(); k += 16) {
        scene.focus_points.push_back(props.arc_polyline[k]);
      }
      scene.focus_points.push_back(props.arc_polyline.back());
    }
    if (o.props) {
      props.patch =
          PatchActor(props.outline, color, selected ? kSelectedPatchOpacity : kPatchOpacity);
      props.patch_outline =
          LineActor(props.outline, color, selected ? kSelectedOutlineWidth : kOutlineWidth, true);
      props.patch_outline->GetProperty()->SetOpacity(selected ? kSelectedOutlineOpacity
                                                              : kOutlineOpacity);
    }
    if (o.props && props.has_arc) {
      // Arc inliers coloured by residual.
      vtkNew<vtkPolyData> data;
      data->SetPoints(ToPoints(props.arc_points));
      vtkNew<vtkCellArray> verts;
      for (vtkIdType k = 0; k < static_cast<vtkIdType>(props.arc_points.size()); ++k) {
        verts->InsertNextCell(1, &k);
      }
      data->SetVerts(verts);
      vtkNew<vtkDoubleArray> values;
      values->SetName("residual_mm");
      for (double v : props.residuals_mm) values->InsertNextValue(v);
      data->GetPointData()->SetScalars(values);
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputData(data);
      mapper->SetLookupTable(scene.residual_lut);
      mapper->UseLookupTableScalarRangeOn();
      mapper->ScalarVisibilityOn();
      props.points = vtkSmartPointer<vtkActor>::New();
      props.points->SetMapper(mapper);
      props.points->GetProperty()->SetPointSize(static_cast<float>(o.point_size_px));
      props.points->GetProperty()->SetRenderPointsAsSpheres(true);
      props.arc = LineActor(props.arc_polyline, color, o.line_width_px);
      if (selected && o.highlight_selected_arc) {
        // The selected arc stands out: a white line several times an arc's width, just behind
        // the arc's own line and points (which stay on top), a white band on either side of
        // them. (In front of them, or as a tube, the window's final image in strips differed
        // from the whole one.)
        props.arc_highlight =
            LineActor(props.arc_polyline, kSelectedArcColor, kSelectedArcWidth * o.line_width_px);
        vtkPolyDataMapper::SafeDownCast(props.arc_highlight->GetMapper())
            ->SetRelativeCoincidentTopologyLineOffsetParameters(0.0, 4.0);
      }
      vtkNew<vtkSphereSource> glyph;
      glyph->SetCenter(props.center_drawn.x(), props.center_drawn.y(), props.center_drawn.z());
      glyph->SetRadius(scene.center_radius_mm);
      glyph->SetThetaResolution(kGlyphTheta);
      glyph->SetPhiResolution(kGlyphPhi);
      glyph->Update();
      props.center = ActorFor(glyph->GetOutput(), color);
      props.center->GetProperty()->SetSpecular(kGlyphSpecular);
    }
    scene.samples.push_back(props);
  }
  if (normal_sum.norm() > 0) scene.mean_plane_normal = normal_sum.normalized();

  // The sensor frame of the selected sample.
  const double axis_length = 0.9 * radius;
  if (o.selected_sample >= 0 && o.selected_sample < n) {
    const Eigen::Isometry3d pose = BaseFromSensor(session, result, o.selected_sample);
    std::vector<vtkSmartPointer<vtkProp>> unused;
    AddAxes(pose.translation(), pose.linear(), axis_length, {"x", "y", "z"},
            o.label_sensor_frame ? "sensor " + result.samples[o.selected_sample].id : "", o.font_px,
            o.line_width_px, o.props ? &scene.sensor_frame : &unused, &scene.frame_points);
    // The rays bounding the fan, from the sensor origin to the farthest range (not when the
    // sensor model does not hold the profile: they would show a fan the sensor does not have).
    const Rgb color = StatusColor(result.samples[o.selected_sample].status);
    bool fan_fits = true;
    for (const SampleProps& s : scene.samples) {
      if (s.index == o.selected_sample) fan_fits = s.fan_fits;
    }
    for (double t : {-o.sensor.half_angle_deg, o.sensor.half_angle_deg}) {
      if (!o.props || !fan_fits || !o.fan_rays) break;
      const std::vector<Eigen::Vector3d> ray =
          FanOutline(session, 0.0, o.sensor.max_range_mm, t, t, 1);
      auto line = LineActor({pose * ray[0], pose * ray[2]}, color, 1.0);
      line->GetProperty()->SetOpacity(0.6);
      scene.sensor_frame.push_back(line);
    }
  }

  for (const auto& p : scene.frame_points) scene.bounds.extend(p);
  if (!o.props || !o.context) return scene;
  scene.base_axes = BaseAxes(o);
  if (o.residual_bar)
    scene.residual_bar = ResidualBar(scene.residual_lut, scene.residual_max_mm, o);
  return scene;
}

namespace {

// Places `renderer`'s camera looking along -to_camera with view-up `up` (orthogonal to it) so
// that every point is inside the view of the given aspect with a small margin, the top and
// bottom fractions left free.
void FitCamera(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& to_camera,
               const Eigen::Vector3d& up, double aspect, vtkRenderer* renderer, double free_top,
               double free_bottom) {
  const Eigen::Vector3d forward = -to_camera;
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d cam_up = right.cross(forward);

  constexpr double kViewAngleDeg = 30.0;
  const double tan_full = std::tan(kViewAngleDeg * kPi / 360.0);
  const double tan_v = tan_full * 0.94 * std::max(0.2, 1.0 - free_top - free_bottom);
  const double tan_h = tan_full * 0.94 * aspect;
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  Eigen::Vector3d focal = Eigen::Vector3d::Zero();
  if (!points.empty()) focal = box.center();
  double distance = 1.0;
  auto fit_distance = [&]() {
    double d = 1e-3;
    for (const auto& p : points) {
      const Eigen::Vector3d q = p - focal;
      const double w = q.dot(to_camera);
      d = std::max({d, std::abs(q.dot(right)) / tan_h + w, std::abs(q.dot(cam_up)) / tan_v + w});
    }
    return d;
  };
  for (int pass = 0; pass < 3 && !points.empty(); ++pass) {
    distance = fit_distance();
    // Centre the projected extent.
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const auto& p : points) {
      const Eigen::Vector3d q = p - focal;
      const double depth = distance - q.dot(to_camera);
      xmin = std::min(xmin, q.dot(right) / depth);
      xmax = std::max(xmax, q.dot(right) / depth);
      ymin = std::min(ymin, q.dot(cam_up) / depth);
      ymax = std::max(ymax, q.dot(cam_up) / depth);
    }
    focal += right * (0.5 * (xmin + xmax) * distance) + cam_up * (0.5 * (ymin + ymax) * distance);
  }
  distance = fit_distance();
  // Move the content's middle to the middle of the free band.
  focal -= cam_up * ((free_bottom - free_top) * tan_full * distance);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetViewAngle(kViewAngleDeg);
  camera->SetFocalPoint(focal.data());
  const Eigen::Vector3d position = focal + to_camera * distance;
  camera->SetPosition(position.data());
  camera->SetViewUp(cam_up.data());
  renderer->ResetCameraClippingRange();
}

}  // namespace

void FrameCameraOn(const Scene& scene, const std::vector<Eigen::Vector3d>& points, double aspect,
                   vtkRenderer* renderer, double free_top, double free_bottom) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d h = scene.mean_plane_normal - scene.mean_plane_normal.dot(up) * up;
  if (h.norm() < 1e-6) h = Eigen::Vector3d::UnitX();
  h.normalize();
  const Eigen::Vector3d t = up.cross(h);
  const double azimuth = 50.0 * kPi / 180.0, elevation = 28.0 * kPi / 180.0;
  const Eigen::Vector3d to_camera =
      (std::cos(elevation) * (std::cos(azimuth) * h + std::sin(azimuth) * t) +
       std::sin(elevation) * up)
          .normalized();
  FitCamera(points, to_camera, up, aspect, renderer, free_top, free_bottom);
}

void FrameCamera(const Scene& scene, double aspect, vtkRenderer* renderer, double free_top,
                 double free_bottom) {
  FrameCameraOn(scene, scene.frame_points, aspect, renderer, free_top, free_bottom);
}

void FrameAlongView(const std::vector<Eigen::Vector3d>& points, double aspect,
                    vtkRenderer* renderer, double free_top, double free_bottom) {
  vtkCamera* camera = renderer->GetActiveCamera();
  double dop[3], up[3];
  camera->GetDirectionOfProjection(dop);
  camera->GetViewUp(up);
  const Eigen::Vector3d to_camera = -Eigen::Vector3d(dop[0], dop[1], dop[2]).normalized();
  Eigen::Vector3d u(up[0], up[1], up[2]);
  u -= u.dot(to_camera) * to_camera;
  if (u.norm() < 1e-9) u = to_camera.unitOrthogonal();
  FitCamera(points, to_camera, u.normalized(), aspect, renderer, free_top, free_bottom);
}

}  // namespace spherecal

namespace spherecal {

void SyncTriadCamera(vtkRenderer* view, vtkRenderer* triad) {
  vtkCamera* from = view->GetActiveCamera();
  vtkCamera* to = triad->GetActiveCamera();
  double dop[3];
  from->GetDirectionOfProjection(dop);
  to->SetFocalPoint(0, 0, 0);
  to->SetPosition(-dop[0] * 10, -dop[1] * 10, -dop[2] * 10);
  to->SetViewUp(from->GetViewUp());
  to->ParallelProjectionOn();
  to->SetParallelScale(1.45);
  to->SetClippingRange(1, 20);
}

}  // namespace spherecal
