// The overlays' geometry: legends in rows with nothing dropped (issue 19 #10). Widths are 7 px a
// byte, as a fixed font.
#include "app/gui/overlay_layout.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace spherecal
