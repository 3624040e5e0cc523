// The overlays' geometry: legends in rows with nothing dropped, off-scale labels merged where
// neighbours would overlap (issue 19 #6, #10). Widths are 7 px a byte, as a fixed font.
#include "app/gui/overlay_layout.h"

#include <gtest/gtest.h>

#include <set>

namespace spherecal {
namespace {

float Width(const std::string& s) { return 7.0f * static_cast<float>(s.size()); }

TEST(OverlayLayoutTest, TheLegendWrapsIntoRowsAndKeepsEveryEntry) {
  const std::vector<LegendEntry> entries = {{"--", {0, 0, 0}, "flag 0.120 mm (2x pooled s)"},
                                            {"o", {0, 0, 0}, "used"},
                                            {"x", {0, 0, 0}, "outside r/R window"},
                                            {"d", {0, 0, 0}, "operator-rejected"}};
  // Widths: 2*7+4+27*7 = 207, 7+4+28 = 39, 7+4+126 = 137, 7+4+119 = 130; gaps 14.
  const std::vector<PlacedLegendEntry> p = LayOutLegend(entries, 10, 100, 410, 17, &Width);
  ASSERT_EQ(p.size(), 4u) << "nothing dropped";
  EXPECT_EQ(p[0].y, 100);
  EXPECT_EQ(p[1].x, 10 + 207 + 14);
  EXPECT_EQ(p[1].y, 100);
  EXPECT_EQ(p[2].y, 117) << "231 + 39 + 14 + 137 > 410: a second row";
  EXPECT_EQ(p[2].x, 10);
  EXPECT_EQ(p[3].y, 117);
  EXPECT_EQ(p[3].label_x, p[3].x + 7 + 4);
  for (const PlacedLegendEntry& e : p) EXPECT_LE(e.right, 410) << e.entry->label;
  EXPECT_EQ(LegendRows(entries, 400, &Width), 2);
  EXPECT_EQ(LegendRows(entries, 1000, &Width), 1);
  EXPECT_EQ(LegendRows({}, 400, &Width), 0);
}

// After a big jump many values are above the axis at neighbouring samples 10 px apart: the
// labels are merged into ones that do not overlap, every point is in one, and a merged one
// names how many and the largest.
TEST(OverlayLayoutTest, CrowdedOffScaleLabelsMergeAndNeverOverlap) {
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
