// The base-frame cloud's props: its points where the cloud has them, coloured by their signed
// distance on the diverging map, the colour scale chosen and kept, the bar's labels.
#include "views/cloud_scene.h"

#include <string>

#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderer.h>

#include "views/style.h"

namespace spherecal {
namespace {

// A cloud of n points along x whose k-th point is `d(k)` mm from its sphere.
BaseCloud LineCloud(int n, double (*d)(int)) {
  BaseCloud c;
  for (int k = 0; k < n; ++k) {
    c.points.emplace_back(k, 0, 0);
    c.sample.push_back(k / 10);
    c.signed_distance_mm.push_back(d(k));
  }
  c.fit.ok = true;
  return c;
}

TEST(CloudSceneTest, TheScaleIsARoundValueAtThe98thPercentile) {
  // |d| = 0.001 k for k = 0..100: the 98th percentile is 0.098 mm -> 0.1.
  EXPECT_DOUBLE_EQ(CloudScaleFor(LineCloud(101, [](int k) { return (k % 2 ? -1 : 1) * 1e-3 * k; })),
                   0.1);
  // 0.021 mm -> 0.025; 0.3 mm -> 0.5; 1.2 -> 2.
  EXPECT_DOUBLE_EQ(CloudScaleFor(LineCloud(10, [](int) { return -0.021; })), 0.025);
  EXPECT_DOUBLE_EQ(CloudScaleFor(LineCloud(10, [](int) { return 0.3; })), 0.5);
  EXPECT_DOUBLE_EQ(CloudScaleFor(LineCloud(10, [](int) { return 1.2; })), 2.0);
  // One far point in a hundred does not set the scale.
  EXPECT_DOUBLE_EQ(CloudScaleFor(LineCloud(100, [](int k) { return k == 7 ? 9.0 : 0.04; })), 0.05);
  EXPECT_DOUBLE_EQ(CloudScaleFor(BaseCloud()), 0.05);
}

TEST(CloudSceneTest, PointsCarryTheirSignedDistanceOnTheDivergingMap) {
  CloudScene scene;
  const BaseCloud cloud = LineCloud(40, [](int k) { return 0.01 * (k - 20); });
  scene.Update(cloud, 0.2);
  EXPECT_EQ(scene.point_count(), 40);
  EXPECT_DOUBLE_EQ(scene.scale_mm(), 0.2);
  auto* data = vtkPolyData::SafeDownCast(scene.points()->GetMapper()->GetInputDataObject(0, 0));
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(data->GetNumberOfVerts(), 40);
  vtkDataArray* d = data->GetPointData()->GetScalars();
  ASSERT_NE(d, nullptr);
  for (int k = 0; k < 40; ++k) {
    EXPECT_DOUBLE_EQ(d->GetTuple1(k), cloud.signed_distance_mm[k]);
    double p[3];
    data->GetPoint(k, p);
    EXPECT_DOUBLE_EQ(p[0], k);
  }
  // The map: -0.2 mm blue, 0 grey, +0.2 mm vermillion, beyond clamped.
  double rgb[3];
  const std::pair<double, Rgb> expected[] = {{-0.2, okabe_ito::kBlue},
                                             {-0.5, okabe_ito::kBlue},
                                             {0.2, okabe_ito::kVermillion},
                                             {0.0, SignedDistanceColor(0.0, 1.0)},
                                             {0.1, SignedDistanceColor(0.5, 1.0)}};
  for (const auto& [value, color] : expected) {
    scene.lookup_table()->GetColor(value, rgb);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], color[c], 0.01) << value;
  }
  // The bar: the same table, five labels from -0.2 to +0.2 (step 0.1: one decimal).
  EXPECT_EQ(scene.bar()->GetLookupTable(), scene.lookup_table());
  EXPECT_EQ(scene.bar()->GetNumberOfLabels(), 5);
  EXPECT_STREQ(scene.bar()->GetLabelFormat(), "%+.1f");
  EXPECT_NE(std::string(scene.bar()->GetTitle()).find("(mm)"), std::string::npos);
  // Another scale: the table and the labels follow; 0 keeps the last one.
  scene.Update(cloud, 0.05);
  EXPECT_STREQ(scene.bar()->GetLabelFormat(), "%+.3f");
  scene.lookup_table()->GetColor(0.05, rgb);
  EXPECT_NEAR(rgb[0], okabe_ito::kVermillion[0], 0.01);
  scene.Update(cloud, 0.0);
  EXPECT_DOUBLE_EQ(scene.scale_mm(), 0.05);
  // A failed fit: the points, all at 0 (grey).
  BaseCloud failed = cloud;
  failed.signed_distance_mm.clear();
  scene.Update(failed, 0.05);
  EXPECT_EQ(scene.point_count(), 40);
  data = vtkPolyData::SafeDownCast(scene.points()->GetMapper()->GetInputDataObject(0, 0));
  EXPECT_DOUBLE_EQ(data->GetPointData()->GetScalars()->GetRange()[1], 0.0);
  scene.Clear();
  EXPECT_EQ(scene.point_count(), 0);
  // Added where asked: the points to one renderer, the bar to another.
  vtkNew<vtkRenderer> view, bar;
  scene.AddTo(view, bar);
  EXPECT_TRUE(view->HasViewProp(scene.points()));
  EXPECT_FALSE(view->HasViewProp(scene.bar()));
  EXPECT_TRUE(bar->HasViewProp(scene.bar()));
}

}  // namespace
}  // namespace spherecal
