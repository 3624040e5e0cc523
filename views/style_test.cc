// Palette, status colours, font scaling and text fallbacks.
#include "views/style.h"

#include <cmath>

#include <gtest/gtest.h>

namespace spherecal {
namespace {

TEST(StyleTest, FontsScaleWithThePageHeight) {
  EXPECT_EQ(ScaledFontPx(16, 1080), 16);
  EXPECT_EQ(ScaledFontPx(16, 2160), 32);
  EXPECT_EQ(ScaledFontPx(16, 540), 8);
  EXPECT_EQ(ScaledFontPx(16, 100), 7) << "never unreadably small";
}

TEST(StyleTest, StatusesHaveDistinctOkabeItoColoursAndLabels) {
  EXPECT_EQ(StatusColor(SampleStatus::kUsed), okabe_ito::kBlue);
  EXPECT_EQ(StatusColor(SampleStatus::kOutsideWindow), okabe_ito::kOrange);
  EXPECT_EQ(StatusColor(SampleStatus::kOperator), okabe_ito::kReddishPurple);
  EXPECT_EQ(StatusColor(SampleStatus::kFitFailed), okabe_ito::kVermillion);
  EXPECT_EQ(StatusLabel(SampleStatus::kOutsideWindow), "outside r/R window");
  EXPECT_EQ(StatusLabel(SampleStatus::kFitFailed), "arc fit failed");
  EXPECT_EQ(ToBytes(okabe_ito::kBlue), (std::array<unsigned char, 3>{0, 114, 178}));
}

TEST(StyleTest, ResidualColourMapRunsFromDarkToLightAndClamps) {
  const Rgb low = ResidualColor(0.0, 0.1), high = ResidualColor(0.1, 0.1);
  EXPECT_LT(low[0] + low[1] + low[2], 0.7);
  EXPECT_GT(high[0] + high[1] + high[2], 1.9);
  EXPECT_EQ(ResidualColor(-1.0, 0.1), low);
  EXPECT_EQ(ResidualColor(5.0, 0.1), high);
  EXPECT_EQ(ResidualColor(NAN, 0.1), low);
  double last = -1;
  for (int k = 0; k <= 10; ++k) {
    const Rgb c = ResidualColor(k * 0.01, 0.1);
    const double luminance = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    EXPECT_GT(luminance, last) << "monotonic lightness: readable in grey print";
    last = luminance;
  }
}

TEST(StyleTest, TextIsKeptWithAUnicodeFontAndSpelledOutWithout) {
  const std::string text = "ΔD ± 1σ, r/R ≤ 0.92";
  if (HaveUnicodeFont()) {
    EXPECT_EQ(DisplayText(text), text);
  } else {
    EXPECT_EQ(DisplayText(text), "dD +- 1sigma, r/R <= 0.92");
  }
}

TEST(StyleTest, SignedDistanceColorDivergesFromGreyToBlueInsideAndVermillionOutside) {
  EXPECT_EQ(SignedDistanceColor(-0.1, 0.1), okabe_ito::kBlue);
  EXPECT_EQ(SignedDistanceColor(-7.0, 0.1), okabe_ito::kBlue);
  EXPECT_EQ(SignedDistanceColor(0.1, 0.1), okabe_ito::kVermillion);
  const Rgb zero = SignedDistanceColor(0.0, 0.1);
  EXPECT_EQ(SignedDistanceColor(std::nan(""), 0.1), zero);
  EXPECT_EQ(SignedDistanceColor(0.05, 0.0), zero);
  // Grey, light but darker than the page.
  EXPECT_NEAR(zero[0], zero[1], 0.03);
  EXPECT_LT(zero[0] + zero[1] + zero[2], 2.6);
  EXPECT_GT(zero[0] + zero[1] + zero[2], 2.0);
  // Half way: half way between the grey and the end, on either side.
  const Rgb in = SignedDistanceColor(-0.05, 0.1);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(in[k], 0.5 * (zero[k] + okabe_ito::kBlue[k]), 1e-12);
}

}  // namespace
}  // namespace spherecal
