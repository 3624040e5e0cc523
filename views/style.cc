#include "views/style.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include <vtkTextProperty.h>

namespace spherecal {
namespace {

struct FontFiles {
  std::string sans, bold, mono;
};

const FontFiles& Fonts() {
  static const FontFiles files = [] {
    FontFiles f;
    auto first = [](std::initializer_list<const char*> paths) {
      for (const char* p : paths) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(p, ec)) return std::string(p);
      }
      return std::string();
    };
    f.sans = first({"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
                    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf"});
    f.bold = first({"/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
                    "/usr/share/fonts/truetype/noto/NotoSans-Bold.ttf",
                    "/usr/share/fonts/truetype/liberation/LiberationSans-Bold.ttf"});
    f.mono = first({"/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf",
                    "/usr/share/fonts/truetype/noto/NotoSansMono-Regular.ttf",
                    "/usr/share/fonts/truetype/liberation/LiberationMono-Regular.ttf"});
    if (f.sans.empty() || f.bold.empty() || f.mono.empty()) f = FontFiles();
    return f;
  }();
  return files;
}

}  // namespace

Rgb VerdictColor(VerdictLevel level) {
  switch (level) {
    case VerdictLevel::kPass:
      return okabe_ito::kBluishGreen;
    case VerdictLevel::kWarn:
      return okabe_ito::kOrange;
    case VerdictLevel::kFail:
      return okabe_ito::kVermillion;
  }
  return okabe_ito::kVermillion;
}

Rgb StatusColor(SampleStatus status) {
  switch (status) {
    case SampleStatus::kUsed:
      return okabe_ito::kBlue;
    case SampleStatus::kOutsideWindow:
      return okabe_ito::kOrange;
    case SampleStatus::kOperator:
      return okabe_ito::kReddishPurple;
    case SampleStatus::kFitFailed:
      return okabe_ito::kVermillion;
    case SampleStatus::kSolveRejected:
      return okabe_ito::kBlack;
  }
  return okabe_ito::kBlack;
}

std::string StatusLabel(SampleStatus status) {
  switch (status) {
    case SampleStatus::kUsed:
      return "used";
    case SampleStatus::kOutsideWindow:
      return "outside r/R window";
    case SampleStatus::kOperator:
      return "operator-rejected";
    case SampleStatus::kFitFailed:
      return "arc fit failed";
    case SampleStatus::kSolveRejected:
      return "left out by the solve";
  }
  return "";
}

Rgb ResidualColor(double value, double max) {
  // Viridis at five stops.
  static const Rgb kStops[] = {{0.267, 0.005, 0.329},
                               {0.230, 0.322, 0.546},
                               {0.128, 0.567, 0.551},
                               {0.369, 0.789, 0.383},
                               {0.993, 0.906, 0.144}};
  double t = max > 0 && std::isfinite(value) ? std::clamp(value / max, 0.0, 1.0) : 0.0;
  t *= 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = kStops[i][k] * (1 - f) + kStops[i + 1][k] * f;
  return c;
}

Rgb SignedDistanceColor(double value, double max) {
  static constexpr Rgb kZero = {0.78, 0.78, 0.80};
  const double t = max > 0 && std::isfinite(value) ? std::clamp(value / max, -1.0, 1.0) : 0.0;
  const Rgb& end = t < 0 ? okabe_ito::kBlue : okabe_ito::kVermillion;
  const double f = std::abs(t);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = kZero[k] * (1 - f) + end[k] * f;
  return c;
}

std::array<unsigned char, 3> ToBytes(const Rgb& c) {
  std::array<unsigned char, 3> b;
  for (int k = 0; k < 3; ++k) {
    b[k] = static_cast<unsigned char>(std::lround(std::clamp(c[k], 0.0, 1.0) * 255.0));
  }
  return b;
}

int ScaledFontPx(double size_at_1080, int page_height) {
  return std::max(7, static_cast<int>(std::lround(size_at_1080 * page_height / 1080.0)));
}

bool HaveUnicodeFont() { return !Fonts().sans.empty(); }

void ApplyFont(vtkTextProperty* p, FontFace face, int size_px, const Rgb& color) {
  const FontFiles& f = Fonts();
  if (!f.sans.empty()) {
    p->SetFontFamily(VTK_FONT_FILE);
    p->SetFontFile(face == FontFace::kMono       ? f.mono.c_str()
                   : face == FontFace::kSansBold ? f.bold.c_str()
                                                 : f.sans.c_str());
    p->SetBold(false);
  } else {
    p->SetFontFamily(face == FontFace::kMono ? VTK_COURIER : VTK_ARIAL);
    p->SetBold(face == FontFace::kSansBold);
  }
  p->SetItalic(false);
  p->SetShadow(false);
  p->SetFontSize(size_px);
  p->SetColor(color[0], color[1], color[2]);
  p->SetOpacity(1.0);
}

std::string DisplayText(const std::string& utf8) {
  if (HaveUnicodeFont()) return utf8;
  static const std::vector<std::pair<std::string, std::string>> kAscii = {
      {"σ", "sigma"}, {"Δ", "d"}, {"±", "+-"},  {"‖", "|"},    {"×", "x"}, {"²", "^2"},
      {"–", "-"},     {"—", "-"}, {"−", "-"},   {"°", " deg"}, {"·", "-"}, {"≤", "<="},
      {"≥", ">="},    {"●", "o"}, {"◆", "<>"},  {"■", "#"},    {"╌", "-"}, {"█", "#"},
      {"━", "-"},     {"↑", "^"}, {"…", "..."}, {"←", "<-"},   {"⎡", "["}, {"⎢", "["},
      {"⎣", "["},     {"⎤", "]"}, {"⎥", "]"},   {"⎦", "]"},    {"•", "*"}};
  std::string s = utf8;
  for (const auto& [from, to] : kAscii) {
    for (size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos)) {
      s.replace(pos, from.size(), to);
      pos += to.size();
    }
  }
  return s;
}

std::string Format(const char* format, ...) {
  char buffer[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

}  // namespace spherecal
