#include "views/verify_page.h"

#include <algorithm>
#include <cmath>

#include "views/charts.h"
#include "views/page_parts.h"
#include "views/style.h"

namespace spherecal {

std::string VerifyLevelLabel(VerifyLevel level) {
  switch (level) {
    case VerifyLevel::kStillValid:
      return "STILL VALID";
    case VerifyLevel::kMoved:
      return "MOVED";
    case VerifyLevel::kInconclusive:
      return "INCONCLUSIVE";
  }
  return "INCONCLUSIVE";
}

Rgb VerifyLevelColor(VerifyLevel level) {
  return VerdictColor(level == VerifyLevel::kStillValid ? VerdictLevel::kPass
                      : level == VerifyLevel::kMoved    ? VerdictLevel::kFail
                                                        : VerdictLevel::kWarn);
}

VerifyPage BuildVerifyPage(const VerifyPageInput& in, vtkRenderWindow* window) {
  VerifyPage page;
  const Session& session = *in.session;
  const VerifyResult& r = *in.result;
  int* size = window->GetSize();
  const int W = size[0], H = size[1];
  const int title_h = static_cast<int>(std::lround(84.0 * H / 1080.0));
  const int big = ScaledFontPx(27, H), mid = ScaledFontPx(19, H), small = ScaledFontPx(15, H);
  const Rgb white = {1, 1, 1};

  // Title bar: what, session, level, date.
  page.title_bar = AddRenderer(window, {0, H - title_h, W, title_h}, kTitleBackground);
  {
    const double pad = 0.9 * big;
    std::string name = session.name.empty() ? session.folder.filename().string() : session.name;
    const std::string level = "● " + VerifyLevelLabel(r.level);
    const double date_w = TextWidth(in.date, FontFace::kSansBold, big);
    const double level_w = TextWidth(level, FontFace::kSansBold, big);
    Text(page.title_bar,
         FitText("Hand-eye check — " + name, W - 4 * pad - date_w - level_w, FontFace::kSansBold,
                 big, false),
         pad, title_h - 0.55 * big, FontFace::kSansBold, big, white, false, true);
    Text(page.title_bar, level, W - 2 * pad - date_w, title_h - 0.55 * big, FontFace::kSansBold,
         big, VerifyLevelColor(r.level), true, true);
    Text(page.title_bar, in.date, W - pad, title_h - 0.55 * big, FontFace::kSansBold, big, white,
         true, true);
    const std::string rest = "session " + session.folder.string() + " · " + std::to_string(r.used) +
                             " of " + std::to_string(session.samples.size()) +
                             " poses used · reference " + in.reference;
    Text(page.title_bar,
         FitText(rest, W - 3 * pad - TextWidth(in.version, FontFace::kSans, small), FontFace::kSans,
                 small, true),
         pad, 0.45 * small + 2, FontFace::kSans, small, {0.80, 0.85, 0.90});
    Text(page.title_bar, in.version, W - pad, 0.45 * small + 2, FontFace::kSans, small,
         {0.80, 0.85, 0.90}, true);
  }

  // The verdict band: the headline, wrapped, in the level's colour, then the reasons.
  const size_t wrap = static_cast<size_t>(std::max(40.0, W / (0.55 * mid)));
  std::vector<std::string> head = Wrap(r.headline, wrap);
  std::vector<std::string> reasons;
  for (const std::string& reason : r.reasons) {
    for (const std::string& l : Wrap(reason, static_cast<size_t>(wrap * 1.2))) reasons.push_back(l);
  }
  const int band_h = static_cast<int>(
      std::lround((head.size() * 1.35 * mid + reasons.size() * 1.35 * small) + 1.2 * mid));
  page.verdict = AddRenderer(window, {0, H - title_h - band_h, W, band_h}, kPanelBackground);
  {
    double y = band_h - 0.6 * mid;
    const Rgb c = VerifyLevelColor(r.level);
    for (const std::string& l : head) {
      Text(page.verdict, l, 0.9 * big, y, FontFace::kSansBold, mid, c, false, true);
      y -= 1.35 * mid;
    }
    for (const std::string& l : reasons) {
      Text(page.verdict, l, 0.9 * big, y, FontFace::kSans, small, kTextColor, false, true);
      y -= 1.35 * small;
    }
  }

  // Left: the chart; right: the numbers.
  const int body_h = H - title_h - band_h;
  const int panel_w = static_cast<int>(std::lround(W * 0.40));
  const int chart_w = W - panel_w;
  page.chart_view = AddRenderer(window, {0, 0, chart_w, body_h}, kPageBackground);
  ChartStyle style;
  style.font_px = small;
  page.chart = BuildVerifyChart(r, style);
  PlaceChart(page.chart, chart_w, body_h, DefaultMargins(style));
  AddChart(page.chart_view, page.chart);

  page.panel = AddRenderer(window, {chart_w, 0, panel_w, body_h}, kPanelBackground);
  const double u = 1.0 / session.LengthToMm();
  const std::string un = session.units;
  auto& lines = page.panel_lines;
  lines.push_back(Format("Test: χ² %.1f for %.0f dof, limit %.1f", r.chi2, r.dof, r.limit));
  lines.push_back(Format("  centres scatter %.3f %s RMS; robot σ %.3f %s", r.scatter_rms_mm * u,
                         un.c_str(), r.robot_sigma_mm * u, un.c_str()));
  lines.push_back(r.sphere_free ? "  sphere centre estimated (free)"
                                : "  sphere where the calibration found it");
  lines.push_back(Format("  sees a %.2f mm / %.2f° move with %.0f%% odds", r.resolution_mm,
                         r.resolution_deg, 100.0 * r.power));
  lines.push_back("");
  lines.push_back("Change from the reference (± 1σ):");
  const char* axes[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    lines.push_back(Format("  t%s %+8.3f ± %.3f %s    r%s %+8.4f ± %.4f°", axes[k],
                           r.change.translation_mm[k] * u, r.change_sigma[3 + k] * u, un.c_str(),
                           axes[k], r.change.rotation_deg[k], r.change_sigma[k]));
  }
  lines.push_back(Format("  |t| %.3f %s, |r| %.4f°  (about the flange axes)",
                         r.change.translation_mm.norm() * u, un.c_str(),
                         r.change.rotation_deg.norm()));
  lines.push_back("");
  lines.push_back("Pose     r/R    side  distance");
  for (const VerifySample& s : r.samples) {
    if (s.used) {
      lines.push_back(Format("  %-6s %.3f  %s     %.3f %s (%.1f σ)", s.id.c_str(), s.r_over_R,
                             s.side > 0 ? "+" : "−", s.offset_mm * u, un.c_str(), s.offset_sigma));
    } else {
      lines.push_back("  " + s.id + "  not used: " + s.reason);
    }
  }
  {
    const double pad = 0.9 * small;
    double y = body_h - pad;
    for (const std::string& l : lines) {
      Text(page.panel, FitText(l, panel_w - 2 * pad, FontFace::kMono, small, false), pad, y,
           FontFace::kMono, small, kTextColor, false, true);
      y -= 1.45 * small;
    }
  }
  return page;
}

}  // namespace spherecal
