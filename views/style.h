// Shared look of the views: the colour-blind-safe palette (Okabe & Ito 2008), the colour of each
// sample status, fonts and text helpers. Everything a report or the window draws takes its
// colours and fonts from here, so a sample has the same colour in every view.
#pragma once

#include <array>
#include <string>

#include "core/calibration.h"

class vtkTextProperty;

namespace spherecal {

// An RGB colour, components in [0, 1].
using Rgb = std::array<double, 3>;

// The Okabe-Ito palette.
namespace okabe_ito {
inline constexpr Rgb kOrange = {0.902, 0.624, 0.0};
inline constexpr Rgb kSkyBlue = {0.337, 0.706, 0.914};
inline constexpr Rgb kBluishGreen = {0.0, 0.620, 0.451};
inline constexpr Rgb kYellow = {0.941, 0.894, 0.259};
inline constexpr Rgb kBlue = {0.0, 0.447, 0.698};
inline constexpr Rgb kVermillion = {0.835, 0.369, 0.0};
inline constexpr Rgb kReddishPurple = {0.800, 0.475, 0.655};
inline constexpr Rgb kBlack = {0.0, 0.0, 0.0};
}  // namespace okabe_ito

// Neutral colours of the page.
inline constexpr Rgb kPageBackground = {1.0, 1.0, 1.0};
inline constexpr Rgb kPanelBackground = {0.965, 0.969, 0.976};
inline constexpr Rgb kTitleBackground = {0.169, 0.243, 0.314};
inline constexpr Rgb kTextColor = {0.12, 0.12, 0.14};
inline constexpr Rgb kMutedTextColor = {0.40, 0.42, 0.45};
inline constexpr Rgb kSphereColor = {0.62, 0.66, 0.72};  // Translucent grey-blue.
inline constexpr Rgb kGridColor = {0.85, 0.86, 0.88};

// Colour of a sample status: used blue, outside the r/R window orange, rejected by the operator
// reddish purple, arc fit failed vermillion.
// Colour of a verdict: pass bluish green, warn orange, fail vermillion (Okabe-Ito).
Rgb VerdictColor(VerdictLevel level);

Rgb StatusColor(SampleStatus status);

// Short label of a status for legends: "used", "outside r/R window", "operator-rejected",
// "arc fit failed".
std::string StatusLabel(SampleStatus status);

// Colour of residual `value` on the residual colour map (viridis-like, colour-blind safe,
// light at high values): value is clamped to [0, max].
Rgb ResidualColor(double value, double max);

// Colour of signed distance `value` on the diverging map of the base-frame cloud: blue inside
// (-max), a light grey at 0 (visible on the page and on the sphere), vermillion outside (+max);
// clamped to [-max, max]; the grey for a NaN or max <= 0.
Rgb SignedDistanceColor(double value, double max);

// Unsigned char components of a colour.
std::array<unsigned char, 3> ToBytes(const Rgb& c);

enum class FontFace { kSans, kSansBold, kMono };

// Font size in pixels for a page `page_height` pixels high, given the size wanted at 1080 pixels;
// never below 7 pixels.
int ScaledFontPx(double size_at_1080, int page_height);

// Sets family (a Unicode TrueType font from the system when one is installed, else VTK's
// embedded Arial/Courier), size in pixels, colour and no shadow.
void ApplyFont(vtkTextProperty* property, FontFace face, int size_px,
               const Rgb& color = kTextColor);

// `utf8` as the chosen fonts can draw it: unchanged with a Unicode font; with VTK's embedded
// fonts, the few non-ASCII symbols the views use (sigma, Delta, +-, ...) spelled in ASCII.
std::string DisplayText(const std::string& utf8);

// True if a Unicode TrueType font was found (DejaVu, Noto or Liberation).
bool HaveUnicodeFont();

// printf-style formatting of one line.
std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace spherecal
