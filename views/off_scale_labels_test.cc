// Labels of values above a chart's axis merged where neighbours would overlap (issue 19 #6).
// Widths are 7 px a byte, as a fixed font.
#include "views/off_scale_labels.h"

#include <gtest/gtest.h>

#include <set>

namespace spherecal {
namespace {

float Width(const std::string& s) { return 7.0f * static_cast<float>(s.size()); }

// After a big jump many values are above the axis at neighbouring samples 10 px apart: the
// labels are merged into ones that do not overlap, every point is in one, and a merged one
// names how many and the largest.
TEST(OffScaleLabelsTest, CrowdedLabelsMergeAndNeverOverlap) {
  std::vector<SampleChart::OffScale> points;
  std::vector<float> x;
  const double values[] = {66.1, 51.5, 36.8, 22.2, 7.45, 0.9, 0.2, 15.2, 3.1, 0.5};
  for (int k = 0; k < 10; ++k) {
    SampleChart::OffScale p;
    p.sample = k;
    p.value = values[k];
    p.status = SampleStatus::kUsed;
    points.push_back(p);
    // Seven neighbours, then three apart at the right edge.
    x.push_back(k < 7 ? 100.0f + 10.0f * static_cast<float>(k) : 300.0f + 60.0f * (k - 7));
  }
  const std::vector<OffScaleGroup> g = GroupOffScaleLabels(points, x, 90, 420, 6, &Width);
  std::set<int> seen;
  for (size_t i = 0; i < g.size(); ++i) {
    EXPECT_GE(g[i].x, 90);
    EXPECT_LE(g[i].x + g[i].width, 420 + 1e-3) << g[i].text;
    EXPECT_FLOAT_EQ(g[i].width, Width(g[i].text));
    if (i > 0) {
      EXPECT_GE(g[i].x, g[i - 1].x + g[i - 1].width + 6) << g[i].text << " overlaps";
    }
    for (int p : g[i].points) EXPECT_TRUE(seen.insert(p).second) << p << " in two labels";
  }
  EXPECT_EQ(seen.size(), 10u) << "every point labelled";
  ASSERT_GE(g.size(), 2u);
  EXPECT_EQ(g[0].text, "↑7 up to 66.1") << "the seven neighbours: how many, the largest";
  EXPECT_EQ(g[0].points.size(), 7u);
  // Alone, a point keeps its own value.
  const std::vector<OffScaleGroup> one =
      GroupOffScaleLabels({points[0]}, {100.0f}, 90, 420, 6, &Width);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].text, "↑66.1");
  EXPECT_FLOAT_EQ(one[0].x, 105.0f) << "right of its marker";
  // At the right edge it ends left of the edge.
  const std::vector<OffScaleGroup> edge =
      GroupOffScaleLabels({points[0]}, {415.0f}, 90, 420, 6, &Width);
  EXPECT_FLOAT_EQ(edge[0].x + edge[0].width, 420.0f);
}

}  // namespace
}  // namespace spherecal
