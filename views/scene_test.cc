// The 3D scene's builders, checked on their data (no rendering).
#include "views/scene.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>

#include "views/style.h"
#include "views/test_util.h"

namespace spherecal {
namespace {

using testing_util::DefaultSimulation;
using testing_util::TruthResult;

vtkPolyData* PolyOf(vtkActor* actor) {
  return vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput());
}

::testing::AssertionResult SameColor(vtkActor* actor, const Rgb& expected) {
  double c[3];
  actor->GetProperty()->GetColor(c);
  for (int k = 0; k < 3; ++k) {
    if (std::abs(c[k] - expected[k]) > 1e-9) {
      return ::testing::AssertionFailure() << "colour (" << c[0] << ", " << c[1] << ", " << c[2]
                                           << ") differs from the status colour";
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(SceneTest, SphereIsTheCalibratedOne) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim);
  result.solution.sphere_center += Eigen::Vector3d(0.5, -0.25, 1.0);
  result.solution.sphere_radius = 34.8;
  const Scene scene = BuildScene(sim.session, result);
  double c[3];
  scene.sphere_source->GetCenter(c);
  EXPECT_NEAR(c[0], result.solution.sphere_center.x(), 1e-12);
  EXPECT_NEAR(c[1], result.solution.sphere_center.y(), 1e-12);
  EXPECT_NEAR(c[2], result.solution.sphere_center.z(), 1e-12);
  EXPECT_DOUBLE_EQ(scene.sphere_source->GetRadius(), 34.8);
  EXPECT_LT(scene.sphere->GetProperty()->GetOpacity(), 0.5) << "translucent";
}

TEST(SceneTest, OneSetOfPropsPerSampleWithItsArcPoints) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  const Scene scene = BuildScene(sim.session, result);
  ASSERT_EQ(scene.samples.size(), sim.session.samples.size());
  for (size_t i = 0; i < scene.samples.size(); ++i) {
    const SampleProps& p = scene.samples[i];
    const SampleResult& r = result.samples[i];
    ASSERT_TRUE(r.arc.ok) << r.id;
    EXPECT_EQ(p.id, r.id);
    ASSERT_NE(p.patch, nullptr);
    ASSERT_NE(p.patch_outline, nullptr);
    ASSERT_NE(p.points, nullptr);
    ASSERT_NE(p.arc, nullptr);
    ASSERT_NE(p.center, nullptr);
    EXPECT_EQ(p.arc_point_count, static_cast<int>(r.arc.inliers.size()));
    EXPECT_EQ(PolyOf(p.points)->GetNumberOfPoints(), static_cast<vtkIdType>(r.arc.inliers.size()));
    EXPECT_EQ(PolyOf(p.points)->GetNumberOfVerts(), static_cast<vtkIdType>(r.arc.inliers.size()));
    EXPECT_EQ(PolyOf(p.arc)->GetNumberOfLines(), 1);
  }
}

TEST(SceneTest, ArcPointsAreOnTheSphereInTheBaseFrameAndColouredByResidual) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  const Scene scene = BuildScene(sim.session, result);
  const Eigen::Vector3d c = result.solution.sphere_center;
  const SampleProps& p = scene.samples[4];
  vtkPolyData* data = PolyOf(p.points);
  vtkDataArray* residuals = data->GetPointData()->GetScalars();
  ASSERT_NE(residuals, nullptr);
  for (vtkIdType k = 0; k < data->GetNumberOfPoints(); ++k) {
    double x[3];
    data->GetPoint(k, x);
    const double e = std::abs((Eigen::Vector3d(x[0], x[1], x[2]) - c).norm() - 34.75);
    EXPECT_NEAR(residuals->GetTuple1(k), e, 1e-9);
    EXPECT_LT(e, 0.5) << "simulated noise is 0.02 mm, robot error 0.1 mm";
  }
  EXPECT_GT(scene.residual_max_mm, 0.0);
  double range[2];
  scene.residual_lut->GetTableRange(range);
  EXPECT_DOUBLE_EQ(range[0], 0.0);
  EXPECT_DOUBLE_EQ(range[1], scene.residual_max_mm);
  ASSERT_NE(scene.residual_bar, nullptr);
  EXPECT_NE(std::string(scene.residual_bar->GetTitle()).find("(mm)"), std::string::npos);
}

TEST(SceneTest, GlyphsAndPatchesHaveTheStatusColours) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92}, {"y04"});
  // A failed arc: no points, arc or centre; only its plane.
  result.samples[2].status = SampleStatus::kFitFailed;
  result.samples[2].arc.ok = false;
  const Scene scene = BuildScene(sim.session, result);
  int seen[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < scene.samples.size(); ++i) {
    const SampleProps& p = scene.samples[i];
    EXPECT_EQ(p.status, result.samples[i].status);
    ++seen[static_cast<int>(p.status)];
    EXPECT_TRUE(SameColor(p.patch, StatusColor(p.status))) << p.id;
    if (p.status == SampleStatus::kFitFailed) {
      EXPECT_EQ(p.points, nullptr);
      EXPECT_EQ(p.arc, nullptr);
      EXPECT_EQ(p.center, nullptr);
    } else {
      ASSERT_NE(p.center, nullptr);
      EXPECT_TRUE(SameColor(p.center, StatusColor(p.status))) << p.id;
      EXPECT_TRUE(SameColor(p.arc, StatusColor(p.status))) << p.id;
    }
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 0) << "status " << k << " not exercised";
  // Four distinct colours.
  const SampleStatus all[] = {SampleStatus::kUsed, SampleStatus::kOutsideWindow,
                              SampleStatus::kOperator, SampleStatus::kFitFailed};
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) EXPECT_NE(StatusColor(all[a]), StatusColor(all[b]));
  }
}

TEST(SceneTest, CentreGlyphsSitAtTheExaggeratedObservation) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  SceneOptions options;
  options.center_exaggeration = 1.0;
  const Scene exact = BuildScene(sim.session, result, options);
  const Eigen::Vector3d c = result.solution.sphere_center;
  for (size_t i = 0; i < exact.samples.size(); ++i) {
    EXPECT_LT((exact.samples[i].center_drawn - result.samples[i].center_base).norm(), 1e-9);
    double b[6];
    PolyOf(exact.samples[i].center)->GetBounds(b);
    EXPECT_NEAR(0.5 * (b[0] + b[1]), result.samples[i].center_base.x(), 1e-3);
  }
  const Scene scaled = BuildScene(sim.session, result);  // Automatic.
  EXPECT_GE(scaled.center_exaggeration, 1.0);
  double max_drawn = 0.0;
  for (size_t i = 0; i < scaled.samples.size(); ++i) {
    const Eigen::Vector3d expected =
        c + scaled.center_exaggeration * (result.samples[i].center_base - c);
    EXPECT_LT((scaled.samples[i].center_drawn - expected).norm(), 1e-9);
    max_drawn = std::max(max_drawn, (scaled.samples[i].center_drawn - c).norm());
  }
  EXPECT_GT(max_drawn, 0.1 * 34.75) << "spread out enough to see";
  EXPECT_LE(max_drawn, 0.45 * 34.75) << "inside the sphere";
}

TEST(SceneTest, PatchesLieInTheirLaserPlaneAndCoverTheArc) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  const Scene scene = BuildScene(sim.session, result);
  for (size_t i = 0; i < scene.samples.size(); ++i) {
    const Eigen::Isometry3d pose = BaseFromSensor(sim.session, result, static_cast<int>(i));
    const Eigen::Vector3d n = pose.linear().col(sim.session.NormalAxis());
    vtkPolyData* patch = PolyOf(scene.samples[i].patch);
    EXPECT_GT(patch->GetNumberOfPolys(), 0);
    for (vtkIdType k = 0; k < patch->GetNumberOfPoints(); ++k) {
      double x[3];
      patch->GetPoint(k, x);
      EXPECT_NEAR((Eigen::Vector3d(x[0], x[1], x[2]) - pose.translation()).dot(n), 0.0, 1e-6);
    }
    // The arc's points are inside the patch's box.
    double pb[6], ab[6];
    patch->GetBounds(pb);
    PolyOf(scene.samples[i].points)->GetBounds(ab);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(pb[2 * k], ab[2 * k] + 1e-6);
      EXPECT_GE(pb[2 * k + 1], ab[2 * k + 1] - 1e-6);
    }
  }
}

// Issue 19 #5: a real sensor whose profile coordinates the views' sensor model (120-420 mm from
// its origin) does not hold: every patch is a disc around the sphere in its plane, not a
// fragment of the model's fan far away; the selected sample has no fan rays; the camera's focus
// is the sphere and the arcs. With the model's own sensor, the patches are parts of its fan.
TEST(SceneTest, PatchesStayNearTheSphereWhereTheSensorModelDoesNotHoldTheProfiles) {
  SimulatedSession sim = DefaultSimulation();
  for (const SampleProps& s : BuildScene(sim.session, TruthResult(sim)).samples) {
    EXPECT_TRUE(s.fan_fits) << s.id;
  }
  // The same session with the profiles' ranges measured from 250 mm further along the beam.
  const Eigen::Vector3d shift = sim.session.SensorPoint(Eigen::Vector2d(0.0, 250.0));
  for (Sample& sample : sim.session.samples) {
    for (Eigen::Vector2d& p : sample.profile) p.y() -= 250.0;
  }
  sim.truth.flange_from_sensor = sim.truth.flange_from_sensor * Eigen::Translation3d(shift);
  const CalibrationResult result = TruthResult(sim);
  const Scene scene = BuildScene(sim.session, result);
  const double R = scene.sphere_radius_mm;
  int with_arc = 0;
  for (const SampleProps& s : scene.samples) {
    EXPECT_FALSE(s.fan_fits) << s.id;
    ASSERT_FALSE(s.outline.empty());
    for (const Eigen::Vector3d& p : s.outline) {
      EXPECT_LT((p - scene.sphere_center).norm(), 1.6 * R) << s.id;
    }
    if (!s.has_arc) continue;
    ++with_arc;
    // The arc is on its patch: within the disc around the sphere centre's foot in the plane.
    const Eigen::Isometry3d pose = BaseFromSensor(sim.session, result, s.index);
    const Eigen::Vector3d n = pose.linear().col(sim.session.NormalAxis());
    const Eigen::Vector3d c = scene.sphere_center;
    const Eigen::Vector3d foot = c - (c - pose.translation()).dot(n) * n;
    for (const Eigen::Vector3d& p : s.arc_points) {
      EXPECT_LT((p - foot).norm(), 1.15 * R + 1e-6) << s.id;
    }
  }
  EXPECT_GT(with_arc, 20);
  for (const Eigen::Vector3d& p : scene.focus_points) {
    EXPECT_LT((p - scene.sphere_center).norm(), std::sqrt(3.0) * R + 1e-6);
  }
  SceneOptions o;
  o.selected_sample = 7;
  o.only_selected = true;
  const Scene selected = BuildScene(sim.session, result, o);
  const Scene own = BuildScene(DefaultSimulation().session, TruthResult(DefaultSimulation()), o);
  EXPECT_EQ(selected.sensor_frame.size() + 2, own.sensor_frame.size()) << "no fan rays";
  for (const Eigen::Vector3d& p : selected.samples[0].outline) {
    EXPECT_LT((p - selected.sphere_center).norm(), 1.6 * R);
  }
}

// Issue 19 #4: the window's selection scene draws the selected arc as a wide line.
TEST(SceneTest, TheSelectedArcIsHighlightedWhenAsked) {
  const SimulatedSession& sim = DefaultSimulation();
  SceneOptions o;
  o.selected_sample = 7;
  o.only_selected = true;
  EXPECT_EQ(BuildScene(sim.session, TruthResult(sim), o).samples[0].arc_highlight, nullptr)
      << "not in the report";
  o.highlight_selected_arc = true;
  const Scene scene = BuildScene(sim.session, TruthResult(sim), o);
  vtkActor* halo = scene.samples[0].arc_highlight;
  ASSERT_NE(halo, nullptr);
  EXPECT_GT(halo->GetProperty()->GetLineWidth(),
            2.0 * scene.samples[0].arc->GetProperty()->GetLineWidth());
  EXPECT_EQ(PolyOf(halo)->GetNumberOfPoints(),
            static_cast<vtkIdType>(scene.samples[0].arc_polyline.size()));
}

TEST(SceneTest, FanOutlineFollowsTheSensorModel) {
  const Session& s = DefaultSimulation().session;
  const SensorModel sensor;
  const auto outline = FanOutline(s, sensor.min_range_mm, sensor.max_range_mm,
                                  -sensor.half_angle_deg, sensor.half_angle_deg, 8);
  ASSERT_EQ(outline.size(), 18u);
  for (size_t k = 0; k < outline.size(); ++k) {
    EXPECT_DOUBLE_EQ(outline[k][s.NormalAxis()], 0.0);
    EXPECT_NEAR(outline[k].norm(), k < 9 ? 120.0 : 420.0, 1e-9);
  }
  // Canonical direction (0, sin t, cos t): the first point is at -14 deg.
  const double t = -14.0 * M_PI / 180.0;
  EXPECT_NEAR(outline[0][s.profile_axes[0]], 120.0 * std::sin(t), 1e-9);
  EXPECT_NEAR(outline[0][s.profile_axes[1]], 120.0 * std::cos(t), 1e-9);
}

// A selection drawn over a LiveScene: its own props only, not the sphere, axes or colour bar.
TEST(SceneTest, SelectionWithoutContextHasOnlyItsOwnProps) {
  const SimulatedSession& sim = DefaultSimulation();
  SceneOptions options;
  options.selected_sample = 7;
  options.only_selected = true;
  options.context = false;
  const Scene scene = BuildScene(sim.session, TruthResult(sim), options);
  ASSERT_EQ(scene.samples.size(), 1u);
  EXPECT_NE(scene.samples[0].patch, nullptr);
  EXPECT_FALSE(scene.sensor_frame.empty());
  EXPECT_EQ(scene.sphere, nullptr);
  EXPECT_EQ(scene.residual_bar, nullptr);
  EXPECT_TRUE(scene.base_axes.empty());
}

TEST(SceneTest, SelectedSampleHasItsSensorFrameAndWholeFan) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  SceneOptions options;
  options.selected_sample = 7;
  options.only_selected = true;
  const Scene scene = BuildScene(sim.session, result, options);
  ASSERT_EQ(scene.samples.size(), 1u);
  EXPECT_EQ(scene.samples[0].index, 7);
  EXPECT_FALSE(scene.sensor_frame.empty());
  const Eigen::Isometry3d pose = BaseFromSensor(sim.session, result, 7);
  // The whole fan: from 120 to 420 mm along the rays.
  vtkPolyData* patch = PolyOf(scene.samples[0].patch);
  double lo = 1e9, hi = 0;
  for (vtkIdType k = 0; k < patch->GetNumberOfPoints(); ++k) {
    double x[3];
    patch->GetPoint(k, x);
    const double d = (Eigen::Vector3d(x[0], x[1], x[2]) - pose.translation()).norm();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_NEAR(lo, 120.0, 1e-6);
  EXPECT_NEAR(hi, 420.0, 1e-6);
  // The frame is named "sensor ID" unless the caller (the report's overview) turns it off.
  options.label_sensor_frame = false;
  const Scene unlabelled = BuildScene(sim.session, result, options);
  EXPECT_EQ(unlabelled.sensor_frame.size() + 1, scene.sensor_frame.size());
  EXPECT_TRUE(scene.bounds.contains(pose.translation()));
  EXPECT_EQ(scene.base_axes.size(), 6u) << "three lines and three labels";
}

// The cells of `data` whose "sample" is `sample`: their points in order, and the colour of each.
struct CellsOf {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> colors;
  int cells = 0;
};
CellsOf Cells(vtkActor* actor, int sample) {
  CellsOf out;
  vtkPolyData* data = PolyOf(actor);
  vtkDataArray* index = data->GetCellData()->GetArray("sample");
  vtkDataArray* color = data->GetCellData()->GetScalars();
  if (index == nullptr) return out;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < data->GetNumberOfCells(); ++c) {
    if (static_cast<int>(index->GetTuple1(c)) != sample) continue;
    ++out.cells;
    data->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      out.points.push_back(Eigen::Vector3d(data->GetPoint(ids->GetId(k))));
    }
    if (color != nullptr) {
      const double* rgb = color->GetTuple3(c);
      out.colors.push_back(
          {static_cast<int>(rgb[0]), static_cast<int>(rgb[1]), static_cast<int>(rgb[2])});
    }
  }
  return out;
}

std::array<int, 3> Bytes(const Rgb& c) {
  return {static_cast<int>(std::lround(c[0] * 255)), static_cast<int>(std::lround(c[1] * 255)),
          static_cast<int>(std::lround(c[2] * 255))};
}

// The points of the cells of a per-sample actor, in order (as Cells() collects them).
std::vector<Eigen::Vector3d> CellPoints(vtkActor* actor) {
  std::vector<Eigen::Vector3d> out;
  vtkPolyData* data = PolyOf(actor);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < data->GetNumberOfCells(); ++c) {
    data->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      out.push_back(Eigen::Vector3d(data->GetPoint(ids->GetId(k))));
    }
  }
  return out;
}

TEST(SceneTest, LiveSceneDrawsEachSampleAsItsOwnActorsDo) {
  const SimulatedSession& sim = DefaultSimulation();
  // Three statuses: a window sets the low and high r/R samples aside, one is rejected by hand.
  const std::string rejected = sim.session.samples[5].id;
  const CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92}, {rejected});
  const Scene scene = BuildScene(sim.session, result);
  SceneOptions light;
  light.props = false;
  const Scene geometry = BuildScene(sim.session, result, light);
  ASSERT_EQ(geometry.samples.size(), scene.samples.size());
  LiveScene merged(light);
  constexpr int kSkipped = 3;
  merged.Update(geometry, kSkipped);
  std::set<SampleStatus> statuses;
  for (size_t i = 0; i < scene.samples.size(); ++i) {
    const SampleProps& own = scene.samples[i];
    const SampleProps& g = geometry.samples[i];
    SCOPED_TRACE(own.id);
    EXPECT_EQ(g.patch, nullptr) << "no props without SceneOptions::props";
    EXPECT_EQ(g.has_arc, own.points != nullptr);
    statuses.insert(own.status);
    const std::array<int, 3> color = Bytes(StatusColor(own.status));
    // Patch and outline: the actors' points, in the status colour; none for the skipped sample.
    const CellsOf patch = Cells(merged.patches(), own.index);
    const CellsOf outline = Cells(merged.outlines(), own.index);
    if (own.index == kSkipped) {
      EXPECT_EQ(patch.cells, 0);
      EXPECT_EQ(outline.cells, 0);
    } else {
      EXPECT_EQ(patch.points, CellPoints(own.patch));
      EXPECT_EQ(outline.points, CellPoints(own.patch_outline));
      ASSERT_FALSE(patch.colors.empty());
      EXPECT_EQ(patch.colors.front(), color);
      EXPECT_EQ(outline.colors.front(), color);
    }
    if (!g.has_arc) {
      EXPECT_EQ(Cells(merged.points(), own.index).cells, 0);
      continue;
    }
    // Points with their residuals, the arc in the status colour.
    const CellsOf points = Cells(merged.points(), own.index);
    EXPECT_EQ(points.points, CellPoints(own.points));
    EXPECT_EQ(points.cells, own.arc_point_count);
    const CellsOf arc = Cells(merged.arcs(), own.index);
    EXPECT_EQ(arc.points, CellPoints(own.arc));
    EXPECT_EQ(arc.colors.front(), color);
    // Picking a cell names its sample.
    vtkDataArray* index = PolyOf(merged.arcs())->GetCellData()->GetArray("sample");
    for (vtkIdType c = 0; c < index->GetNumberOfTuples(); ++c) {
      if (static_cast<int>(index->GetTuple1(c)) == own.index) {
        EXPECT_EQ(merged.SampleOf(merged.arcs(), c), own.index);
      }
    }
  }
  EXPECT_EQ(statuses.size(), 3u) << "used, outside the window and rejected";
  // The sphere and the colour scale are the scene's.
  double c[3];
  vtkSphereSource::SafeDownCast(merged.sphere()->GetMapper()->GetInputAlgorithm())->GetCenter(c);
  EXPECT_EQ(Eigen::Vector3d(c[0], c[1], c[2]), result.solution.sphere_center);
  EXPECT_EQ(geometry.sphere_center, result.solution.sphere_center);
  EXPECT_EQ(merged.residual_lut()->GetRange()[1], scene.residual_max_mm);
  EXPECT_EQ(merged.residual_bar()->GetNumberOfLabels(), scene.residual_bar->GetNumberOfLabels());
  EXPECT_STREQ(merged.residual_bar()->GetLabelFormat(), scene.residual_bar->GetLabelFormat());
  EXPECT_EQ(geometry.sphere, nullptr);
  EXPECT_EQ(geometry.residual_bar, nullptr);
  EXPECT_EQ(merged.SampleOf(scene.sphere, 0), -1);
  EXPECT_EQ(merged.SampleOf(merged.arcs(), 100000), -1);
  // The residuals are the per-sample actors' scalars, in order.
  vtkDataArray* merged_residuals = PolyOf(merged.points())->GetPointData()->GetScalars();
  vtkIdType k = 0;
  for (const SampleProps& own : scene.samples) {
    if (own.points == nullptr) continue;
    vtkDataArray* r = PolyOf(own.points)->GetPointData()->GetScalars();
    for (vtkIdType j = 0; j < r->GetNumberOfTuples(); ++j, ++k) {
      ASSERT_EQ(merged_residuals->GetTuple1(k), r->GetTuple1(j));
    }
  }
  EXPECT_EQ(k, merged_residuals->GetNumberOfTuples());
  // Centre glyphs: a sphere of the scene's glyph radius around each drawn centre.
  vtkPolyData* glyphs = PolyOf(merged.centers());
  int with_arc = 0;
  for (const SampleProps& g : geometry.samples) with_arc += g.has_arc;
  ASSERT_GT(with_arc, 0);
  const vtkIdType per_glyph = glyphs->GetNumberOfPoints() / with_arc;
  ASSERT_EQ(per_glyph * with_arc, glyphs->GetNumberOfPoints());
  int block = 0;
  for (const SampleProps& g : geometry.samples) {
    if (!g.has_arc) continue;
    for (vtkIdType j = 0; j < per_glyph; ++j) {
      const Eigen::Vector3d p(glyphs->GetPoint(block * per_glyph + j));
      // The template sphere's points are single precision.
      ASSERT_NEAR((p - g.center_drawn).norm(), geometry.center_radius_mm, 1e-6) << g.id;
    }
    const double* rgb = glyphs->GetPointData()->GetScalars()->GetTuple3(block * per_glyph);
    EXPECT_EQ((std::array<int, 3>{static_cast<int>(rgb[0]), static_cast<int>(rgb[1]),
                                  static_cast<int>(rgb[2])}),
              Bytes(StatusColor(g.status)))
        << g.id;
    ++block;
  }
}

TEST(SceneTest, LiveSceneUpdatesInPlace) {
  const SimulatedSession& sim = DefaultSimulation();
  SceneOptions light;
  light.props = false;
  const Scene all_used = BuildScene(sim.session, TruthResult(sim), light);
  const std::string rejected = sim.session.samples[2].id;
  const Scene one_rejected =
      BuildScene(sim.session, TruthResult(sim, std::nullopt, {rejected}), light);
  LiveScene merged(light);
  merged.Update(all_used);
  const std::vector<vtkActor*> before = {merged.patches(), merged.outlines(), merged.points(),
                                         merged.arcs(), merged.centers()};
  vtkDataObject* data_before = merged.arcs()->GetMapper()->GetInput();
  EXPECT_EQ(Cells(merged.arcs(), 2).colors.front(), Bytes(StatusColor(SampleStatus::kUsed)));
  const vtkMTimeType bar_time = merged.residual_bar()->GetMTime();
  merged.Update(one_rejected);
  const std::vector<vtkActor*> after = {merged.patches(), merged.outlines(), merged.points(),
                                        merged.arcs(), merged.centers()};
  EXPECT_EQ(before, after) << "the same actors";
  EXPECT_EQ(merged.arcs()->GetMapper()->GetInput(), data_before) << "the same polydata";
  EXPECT_EQ(Cells(merged.arcs(), 2).colors.front(), Bytes(StatusColor(SampleStatus::kOperator)));
  EXPECT_EQ(Cells(merged.arcs(), 1).colors.front(), Bytes(StatusColor(SampleStatus::kUsed)));
  // A new selection: only the patches change (the sample's own patch is left out).
  const vtkMTimeType points_time = merged.points()->GetMapper()->GetInput()->GetMTime();
  merged.UpdatePatches(one_rejected, 4);
  EXPECT_EQ(Cells(merged.patches(), 4).cells, 0);
  EXPECT_EQ(Cells(merged.outlines(), 4).cells, 0);
  EXPECT_GT(Cells(merged.patches(), 3).cells, 0);
  EXPECT_EQ(merged.points()->GetMapper()->GetInput()->GetMTime(), points_time);
  // The same colour scale: the bar's labels are not laid out again.
  ASSERT_EQ(one_rejected.residual_max_mm, all_used.residual_max_mm);
  EXPECT_EQ(merged.residual_bar()->GetMTime(), bar_time);
}

TEST(SceneTest, CameraSeesEveryFramePointFromAbove) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  const Scene scene = BuildScene(sim.session, result);
  vtkNew<vtkRenderer> renderer;
  scene.AddTo(renderer);
  const double aspect = 16.0 / 9.0;
  FrameCamera(scene, aspect, renderer, 0.1, 0.1);
  vtkCamera* camera = renderer->GetActiveCamera();
  double dop[3];
  camera->GetDirectionOfProjection(dop);
  EXPECT_LT(dop[2], -0.2) << "looking down";
  vtkMatrix4x4* m = camera->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  double ymin = 1, ymax = -1;
  for (const auto& p : scene.frame_points) {
    double in[4] = {p.x(), p.y(), p.z(), 1.0}, out[4];
    m->MultiplyPoint(in, out);
    const double x = out[0] / out[3], y = out[1] / out[3];
    EXPECT_LE(std::abs(x), 1.0);
    EXPECT_LE(y, 1.0 - 0.2 + 1e-9) << "free band at the top";
    EXPECT_GE(y, -1.0 + 0.2 - 1e-9) << "free band at the bottom";
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  EXPECT_GT(ymax - ymin, 1.0) << "the scene fills the view";
}

}  // namespace
}  // namespace spherecal
