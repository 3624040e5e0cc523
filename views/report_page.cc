#include "views/report_page.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include <vtkAxis.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>

#include "core/pose.h"
#include "views/off_scale_labels.h"
#include "views/page_parts.h"
#include "views/style.h"

namespace spherecal {
namespace {

// The legend's entries split into lines no wider than `width` pixels.
std::vector<std::vector<LegendEntry>> LegendLines(const std::vector<LegendEntry>& entries,
                                                  double width, int f) {
  std::vector<std::vector<LegendEntry>> lines(1);
  double used = 0;
  for (const LegendEntry& e : entries) {
    const double w = TextWidth(e.symbol, FontFace::kSans, f) + 0.5 * f +
                     TextWidth(e.label, FontFace::kSans, f) + 1.7 * f;
    if (!lines.back().empty() && used + w > width) {
      lines.emplace_back();
      used = 0;
    }
    lines.back().push_back(e);
    used += w;
  }
  return lines;
}

// Legend lines centred at cx, the first with its baseline at y, the next below.
void DrawLegend(vtkRenderer* renderer, const std::vector<std::vector<LegendEntry>>& lines,
                double cx, double y, int f) {
  const double gap = 1.7 * f, inner = 0.5 * f;
  for (const auto& entries : lines) {
    double total = 0;
    for (const LegendEntry& e : entries) {
      total += TextWidth(e.symbol, FontFace::kSans, f) + inner +
               TextWidth(e.label, FontFace::kSans, f) + gap;
    }
    double x = cx - 0.5 * (total - gap);
    for (const LegendEntry& e : entries) {
      Text(renderer, e.symbol, x, y, FontFace::kSans, f, e.color);
      x += TextWidth(e.symbol, FontFace::kSans, f) + inner;
      Text(renderer, e.label, x, y, FontFace::kSans, f, kTextColor);
      x += TextWidth(e.label, FontFace::kSans, f) + gap;
    }
    y -= 1.45 * f;
  }
}

// A per-sample chart in its own renderer: title on top, then the legend, then the chart.
void LayOutSampleChart(vtkRenderWindow* window, const Box& box, SampleChart* chart,
                       const ChartMargins& base, const ChartStyle& cs,
                       vtkSmartPointer<vtkRenderer>* renderer) {
  *renderer = AddRenderer(window, box, kPageBackground);
  const int f = cs.font_px;
  const int tf = static_cast<int>(std::lround(f * 1.15));
  const std::string title = chart->chart->GetTitle();
  chart->chart->SetTitle("");
  ChartMargins m = base;
  const double plot_w = box.w - m.left - m.right;
  const auto lines = LegendLines(chart->legend, plot_w, f);
  const double title_y = box.h - 0.5 * tf;
  const double legend_y = title_y - 1.75 * tf - f;
  m.top = static_cast<int>(box.h - legend_y + (lines.size() - 1) * 1.45 * f + 2.6 * f);
  PlaceChart(chart->chart, box.w, box.h, m);
  AddChart(*renderer, chart->chart);
  Text(*renderer, title, m.left + 0.5 * plot_w, title_y, FontFace::kSansBold, tf, kTextColor, false,
       true)
      ->GetTextProperty()
      ->SetJustificationToCentered();
  DrawLegend(*renderer, lines, m.left + 0.5 * plot_w, legend_y, f);
  // Values above the axis: an arrow and the value beside each marker, in one row just below
  // the top edge (no label hides a neighbour's marker); neighbours whose labels would overlap
  // share one ("↑3 up to 15.2"), in the colour of the value it names.
  const double axes_top = box.h - m.top, span = chart->axis.max - chart->axis.min;
  std::vector<float> marker_x;
  for (const SampleChart::OffScale& p : chart->off_scale_points) {
    marker_x.push_back(
        static_cast<float>(m.left + (chart->axis.x[p.sample] - chart->axis.min) / span * plot_w));
  }
  const auto width = [&](const std::string& t) {
    return static_cast<float>(TextWidth(t, FontFace::kSans, f));
  };
  for (const OffScaleGroup& g :
       GroupOffScaleLabels(chart->off_scale_points, marker_x, static_cast<float>(m.left),
                           static_cast<float>(m.left + plot_w), 0.4f * f, width)) {
    int top = g.points.front();
    for (int p : g.points) {
      top = chart->off_scale_points[p].value > chart->off_scale_points[top].value ? p : top;
    }
    Text(*renderer, g.text, g.x, axes_top - 0.6 * f, FontFace::kSans, f,
         StatusColor(chart->off_scale_points[top].status), false, true);
  }
}

std::string Num(double v, int decimals) {
  std::string s = Format("%.*f", decimals, v);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // "-0.000"
  return s;
}

// The title bar: report name and session on the left, date and version on the right, and a
// line with the method and the data.
void BuildTitleBar(vtkRenderer* r, const Box& b, const ReportInput& in, const std::string& what,
                   int page_height) {
  const Session& s = *in.session;
  const CalibrationResult& res = *in.result;
  const int big = ScaledFontPx(27, page_height);
  const int small = ScaledFontPx(15, page_height);
  const double pad = 0.9 * big;
  const Rgb white = {1, 1, 1};
  const Rgb light = {0.80, 0.85, 0.90};
  std::string name = s.name.empty() ? s.folder.filename().string() : s.name;
  if (name.empty()) name = "unnamed session";
  const double date_w = TextWidth(in.date, FontFace::kSansBold, big);
  // The verdict, coloured, between the title and the date.
  std::string verdict = "● " + VerdictLevelName(res.verdict.level);
  for (char& ch : verdict) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const double verdict_w = TextWidth(verdict, FontFace::kSansBold, big);
  const std::string title = FitText(what + " — " + name, b.w - 4 * pad - date_w - verdict_w,
                                    FontFace::kSansBold, big, false);
  Text(r, title, pad, b.h - 0.55 * big, FontFace::kSansBold, big, white, false, true);
  Text(r, verdict, b.w - 2 * pad - date_w, b.h - 0.55 * big, FontFace::kSansBold, big,
       VerdictColor(res.verdict.level), true, true);
  Text(r, in.date, b.w - pad, b.h - 0.55 * big, FontFace::kSansBold, big, white, true, true);
  const std::string folder = s.folder.empty() ? "" : "session " + s.folder.string() + " · ";
  const std::string window =
      res.window
          ? Format("r/R window [%.2f, %.2f]", (*res.window)[0], (*res.window)[1]) +
                (res.window_shift_sigma >= 0
                     ? Format(", a bound moved shifts the hand-eye ≤ %.1f σ of the difference",
                              res.window_shift_sigma)
                     : std::string())
          : "no r/R window";
  const std::string rest = std::to_string(s.samples.size()) + " samples · method " + res.method +
                           " · " + window + (in.source.empty() ? "" : " · " + in.source);
  const double version_w = TextWidth(in.version, FontFace::kSans, small);
  const double room = b.w - 3 * pad - version_w - TextWidth(rest, FontFace::kSans, small);
  Text(r, FitText(folder, room, FontFace::kSans, small, true) + rest, pad, 0.45 * small + 2,
       FontFace::kSans, small, light);
  Text(r, in.version, b.w - pad, 0.45 * small + 2, FontFace::kSans, small, light, true);
}

int WorstUsedSample(const CalibrationResult& result) {
  int best = -1;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    const SampleResult& s = result.samples[i];
    if (s.status != SampleStatus::kUsed || !s.arc.ok) continue;
    if (best < 0 || s.delta_d > result.samples[best].delta_d) best = static_cast<int>(i);
  }
  return best;
}

}  // namespace

std::vector<TextLine> ReportTextLines(const Session& session, const CalibrationResult& result,
                                      size_t wrap, int summary) {
  const int max_group_rows = summary >= 2 ? 4 : 8;
  const size_t max_pairs = summary >= 2 ? 3 : 6;
  std::vector<TextLine> out;
  auto add = [&](const std::string& text, TextLine::Style style = TextLine::kBody,
                 const Rgb& color = kTextColor) {
    out.push_back({text, style, color, {}});
  };
  auto add_bullet = [&](const std::string& text, const Rgb& bullet) {
    out.push_back({text, TextLine::kBody, kTextColor, bullet});
  };
  auto gap = [&]() {
    if (summary < 3) add("", TextLine::kBody);  // The headings' own space is left at 3.
  };
  const std::string u = session.units;
  const double to_mm = session.LengthToMm();
  const int ld = PoseValueDecimals(u);  // Decimals of lengths.
  const Eigen::Isometry3d& he = result.solution.flange_from_sensor;
  const bool std_ok = result.has_std;

  // The verdict first: whether to use this hand-eye at all.
  {
    const Verdict& v = result.verdict;
    std::string level = VerdictLevelName(v.level);
    for (char& ch : level) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    add("Verdict: " + level +
            (v.level == VerdictLevel::kFail   ? " — do not use this hand-eye"
             : v.level == VerdictLevel::kWarn ? " — read the reasons before using it"
                                              : ""),
        TextLine::kHeading, VerdictColor(v.level));
    if (v.reasons.empty()) {
      // The checks that ran, as people write them; a result.json without the list says less.
      std::string ran;
      for (size_t k = 0; k < result.checks.size(); ++k) {
        std::string c = result.checks[k] == "chi^2"     ? "χ²"
                        : result.checks[k] == "1 sigma" ? "1σ"
                                                        : result.checks[k];
        ran += (k == 0 ? "" : k + 1 == result.checks.size() ? " and " : ", ") + c;
      }
      add(ran.empty() ? std::string("no reason found against this hand-eye")
                      : ran + (result.checks.size() == 1 ? " check passed" : " checks passed"),
          TextLine::kNote, kMutedTextColor);
    }
    const size_t shown = std::min<size_t>(v.reasons.size(), 3);
    for (size_t k = 0; k < shown; ++k) {
      const auto lines = Wrap("• " + v.reasons[k], wrap);
      for (size_t l = 0; l < lines.size() && l < 3; ++l) {
        add(l == 2 && lines.size() > 3 ? lines[l] + " …" : lines[l], TextLine::kBody,
            k == 0 ? VerdictColor(v.level) : kTextColor);
      }
    }
    if (v.reasons.size() > shown) {
      add(Format("… %zu more reasons in result.json", v.reasons.size() - shown), TextLine::kNote,
          kMutedTextColor);
    }
    gap();
  }
  add("Hand-eye: flange ← sensor", TextLine::kHeading);
  add("M_T_S maps sensor to flange coordinates (" + u + ")", TextLine::kNote, kMutedTextColor);
  for (int i = 0; i < 4; ++i) {
    std::string row = i == 0 ? "⎡" : i == 3 ? "⎣" : "⎢";
    for (int j = 0; j < 4; ++j) {
      const double v = j == 3 && i < 3 ? he(i, j) / to_mm : he(i, j);
      row += Format(j == 3 ? "%12s" : "%10s", Num(v, j == 3 ? ld : 6).c_str());
    }
    row += i == 0 ? " ⎤" : i == 3 ? " ⎦" : " ⎥";
    add(row, TextLine::kMono);
  }
  const char* axes[] = {"x", "y", "z"};
  add("translation (" + u + ")" +
          (!std_ok                       ? ""
           : result.sigma_includes_robot ? ", ± 1σ uncertainty"
                                         : ", ± 1σ of the sensor noise only"),
      TextLine::kBody);
  for (int k = 0; k < 3; ++k) {
    std::string line = Format("  %s %12s", axes[k], Num(he.translation()[k] / to_mm, ld).c_str());
    if (std_ok) line += Format("  ± %s", Num(result.std_translation_mm[k] / to_mm, ld).c_str());
    add(line, TextLine::kMono);
  }
  if (session.convention != PoseConvention::kMatrix) {
    const std::vector<double> values = ValuesFromPose(session.convention, he, to_mm);
    const std::vector<std::string> names = PoseValueNames(session.convention);
    const std::vector<std::string> units = PoseValueUnits(session.convention, u);
    add("rotation, " + PoseConventionName(session.convention) + " (as the controller takes it)");
    std::string line = " ";
    for (size_t k = 3; k < values.size(); ++k) {
      const int decimals = PoseValueDecimals(units[k]);
      line += Format(" %s %s%s", names[k].c_str(), Num(values[k], decimals).c_str(),
                     units[k] == "deg"  ? "°"
                     : units[k].empty() ? ""
                                        : (" " + units[k]).c_str());
    }
    add(line, TextLine::kMono);
  }
  if (std_ok) {
    add(Format("  1σ about flange x, y, z: %.4f, %.4f, %.4f°", result.std_rotation_deg[0],
               result.std_rotation_deg[1], result.std_rotation_deg[2]),
        TextLine::kMono);
  }
  Eigen::Quaterniond q(he.linear());
  if (q.w() < 0) q.coeffs() *= -1.0;
  add("quaternion (w, x, y, z)");
  add(Format("  %.6f  %.6f  %.6f  %.6f", q.w(), q.x(), q.y(), q.z()), TextLine::kMono);
  gap();

  add("Sphere, base frame", TextLine::kHeading);
  const Eigen::Vector3d& c = result.solution.sphere_center;
  const char* base_axes[] = {"X", "Y", "Z"};
  for (int k = 0; k < 3; ++k) {
    std::string line = Format("  %s %12s", base_axes[k], Num(c[k] / to_mm, ld).c_str());
    if (std_ok) line += Format("  ± %s", Num(result.std_center_mm[k] / to_mm, ld).c_str());
    add(line + " " + u, TextLine::kMono);
  }
  const double certified = session.sphere_radius_mm;
  if (result.std_radius_mm > 0) {
    // r/R is taken against the estimate (or, when the window was applied again at a first
    // estimate, against that one).
    const double ratio = result.ratio_radius_mm > 0 ? result.ratio_radius_mm : certified;
    const std::string against = std::abs(ratio - result.solution.sphere_radius) < 1e-6
                                    ? std::string("r/R against it")
                                    : "r/R against " + Num(ratio / to_mm, ld);
    add(Format("  R %s ± %s %s (estimated, %s; certified %s)",
               Num(result.solution.sphere_radius / to_mm, ld).c_str(),
               Num(result.std_radius_mm / to_mm, ld).c_str(), u.c_str(), against.c_str(),
               Num(certified / to_mm, ld).c_str()),
        TextLine::kMono);
  } else {
    add(Format("  R %s %s (certified, fixed)",
               Num(result.solution.sphere_radius / to_mm, ld).c_str(), u.c_str()),
        TextLine::kMono);
  }
  gap();

  add("Consistency (paper eq. 12–13), not accuracy", TextLine::kHeading);
  std::map<std::string, int> total;
  for (const SampleResult& s : result.samples) ++total[s.group];
  add(Format("  %-8s %8s %13s", "group", "used", "σ (mm)"), TextLine::kMono, kMutedTextColor);
  std::vector<std::string> singles;
  std::map<std::string, bool> spread;  // Groups with a sigma.
  int rows = 0;
  for (const GroupStats& g : result.groups) {
    spread[g.name] = g.used > 1;
    if (total[g.name] < 2) {
      singles.push_back(g.name);
      continue;
    }
    if (++rows > max_group_rows) continue;
    add(Format("  %-8s %5d/%-3d %11s", g.name.c_str(), g.used, total[g.name],
               g.used > 1 ? Num(g.sigma, 4).c_str() : "–"),
        TextLine::kMono);
  }
  if (rows > max_group_rows) add(Format("  … and %d more groups", rows - max_group_rows));
  if (!singles.empty()) {
    add(Format("  %zu single-sample group%s (%s%s%s): no σ", singles.size(),
               singles.size() > 1 ? "s" : "", singles.front().c_str(),
               singles.size() > 1 ? "…" : "", singles.size() > 1 ? singles.back().c_str() : ""));
  }
  if (!result.between_groups.empty()) {
    std::vector<const BetweenGroups*> pairs, others;
    for (const BetweenGroups& b : result.between_groups) {
      (spread[b.a] && spread[b.b] ? pairs : others).push_back(&b);
    }
    if (!pairs.empty()) add("ΔD between group means (mm)");
    std::stable_sort(pairs.begin(), pairs.end(),
                     [&](const BetweenGroups* x, const BetweenGroups* y) {
                       return pairs.size() > 6 && x->delta_d > y->delta_d;
                     });
    for (size_t k = 0; k < pairs.size() && k < max_pairs; ++k) {
      add(Format("  %-8s %11s", (pairs[k]->a + "–" + pairs[k]->b).c_str(),
                 Num(pairs[k]->delta_d, 4).c_str()),
          TextLine::kMono);
    }
    if (pairs.size() > max_pairs) {
      add(Format("  … %zu more pairs, the largest listed", pairs.size() - max_pairs));
    }
    if (!others.empty()) {
      const BetweenGroups* worst = others.front();
      for (const BetweenGroups* b : others) {
        if (b->delta_d > worst->delta_d) worst = b;
      }
      add(Format("ΔD with single-sample groups: %zu pairs, max %.4f mm (%s–%s)", others.size(),
                 worst->delta_d, worst->a.c_str(), worst->b.c_str()));
    }
  }
  {
    double max_dd = 0.0, sum = 0.0;
    int count = 0;
    std::string worst;
    for (const SampleResult& s : result.samples) {
      if (s.status != SampleStatus::kUsed) continue;
      sum += s.delta_d;
      ++count;
      if (s.delta_d >= max_dd) {
        max_dd = s.delta_d;
        worst = s.id;
      }
    }
    if (count > 0) {
      add(Format("ΔD per used sample: mean %.4f, max %.4f mm (%s)", sum / count, max_dd,
                 worst.c_str()));
    }
  }
  gap();

  std::map<SampleStatus, int> counts;
  for (const SampleResult& s : result.samples) ++counts[s.status];
  add(Format("Samples: %zu, %d used, %zu rejected", result.samples.size(),
             counts[SampleStatus::kUsed], result.samples.size() - counts[SampleStatus::kUsed]),
      TextLine::kHeading);
  for (SampleStatus st : {SampleStatus::kOutsideWindow, SampleStatus::kOperator,
                          SampleStatus::kFitFailed, SampleStatus::kSolveRejected}) {
    if (counts[st] > 0 && summary == 0)
      add_bullet(Format("%d %s", counts[st], StatusLabel(st).c_str()), StatusColor(st));
  }
  if (summary > 0) {
    // By status, the ids on at most two lines; then the reasons the charts do not show.
    for (SampleStatus st : {SampleStatus::kOutsideWindow, SampleStatus::kOperator,
                            SampleStatus::kFitFailed, SampleStatus::kSolveRejected}) {
      std::string ids;
      for (const SampleResult& s : result.samples) {
        if (s.status == st) ids += (ids.empty() ? "" : ", ") + s.id;
      }
      if (ids.empty()) continue;
      std::vector<std::string> lines =
          Wrap(Format("%d %s: ", counts[st], StatusLabel(st).c_str()) + ids, wrap - 3);
      if (lines.size() > 2) {
        lines.resize(2);
        lines[1] += " …";
      }
      add_bullet(lines[0], StatusColor(st));
      if (lines.size() > 1) add("   " + lines[1]);
    }
  }
  const int max_listed = summary == 0 ? 6 : summary == 1 ? 3 : summary == 2 ? 1 : 0;
  int listed = 0;
  int rejected = 0;
  for (const SampleResult& s : result.samples) {
    if (s.status == SampleStatus::kUsed) continue;
    // Summarised: only the reasons of samples the solve or the arc fit left out.
    if (summary > 0 && s.status != SampleStatus::kSolveRejected &&
        s.status != SampleStatus::kFitFailed) {
      continue;
    }
    ++rejected;
    if (listed >= max_listed) continue;
    ++listed;
    const auto lines = Wrap(s.id + ": " + s.reason, wrap - 3);
    for (size_t k = 0; k < lines.size(); ++k) {
      if (k == 0) {
        add_bullet(lines[k], StatusColor(s.status));
      } else {
        add("   " + lines[k]);
      }
    }
  }
  if (rejected > listed) add(Format("  … and %d more (see the gallery page)", rejected - listed));
  if (!result.warnings.empty()) {
    gap();
    add("Warnings", TextLine::kHeading, okabe_ito::kVermillion);
    for (const std::string& w : result.warnings) {
      for (const auto& l : Wrap("• " + w, wrap)) add(l, TextLine::kWarning, okabe_ito::kVermillion);
    }
  }
  return out;
}

ReportPage BuildReportPage(const ReportInput& in, vtkRenderWindow* window) {
  ReportPage page;
  const Session& session = *in.session;
  const CalibrationResult& result = *in.result;
  int* size = window->GetSize();
  const int W = size[0], H = size[1];
  const int title_h = static_cast<int>(std::lround(84.0 * H / 1080.0));
  const int panel_w = static_cast<int>(std::lround(W * 0.30));
  const int left_w = W - panel_w;
  const int body_h = H - title_h;
  const int chart_h = static_cast<int>(std::lround(body_h * 0.42));
  const int view_h = body_h - chart_h;
  const int delta_w = static_cast<int>(std::lround(left_w * 0.54));

  page.title_bar = AddRenderer(window, {0, H - title_h, W, title_h}, kTitleBackground);
  BuildTitleBar(page.title_bar, {0, H - title_h, W, title_h}, in, "Hand-eye calibration report", H);

  // 3D view.
  const Box view_box{0, chart_h, left_w, view_h};
  page.view3d = AddRenderer(window, view_box, kPageBackground);
  page.selected_sample = WorstUsedSample(result);
  SceneOptions so;
  so.sensor = in.sensor;
  so.font_px = ScaledFontPx(15, H);
  so.point_size_px = std::max(2.0, 4.0 * H / 1080.0);
  so.line_width_px = std::max(1.5, 2.5 * H / 1080.0);
  page.scene = BuildScene(session, result, so);
  page.scene.AddTo(page.view3d);
  FrameCamera(page.scene, static_cast<double>(view_box.w) / view_box.h, page.view3d, 0.13, 0.12);
  page.view3d->SetUseFXAA(true);
  const int triad_side = static_cast<int>(std::lround(130.0 * H / 1080.0));
  page.triad = AddRenderer(window, {view_box.x + 4, view_box.y + 4, triad_side, triad_side},
                           kPageBackground);
  page.scene.AddTriadTo(page.triad);
  SyncTriadCamera(page.view3d, page.triad);
  Text(page.triad, "base", 4, 4, FontFace::kSans, ScaledFontPx(13, H), kMutedTextColor);
  // Inset: where the sensor of the selected sample was, with its whole field of view.
  if (page.selected_sample >= 0) {
    const Box inset{view_box.x + view_box.w - static_cast<int>(view_box.w * 0.27) - 8,
                    view_box.y + view_box.h - static_cast<int>(view_box.h * 0.62) - 8,
                    static_cast<int>(view_box.w * 0.27), static_cast<int>(view_box.h * 0.62)};
    page.overview = AddRenderer(window, inset, kPanelBackground);
    SceneOptions oo = so;
    oo.selected_sample = page.selected_sample;
    oo.only_selected = true;
    oo.label_sensor_frame = false;
    oo.residual_bar = false;
    oo.font_px = ScaledFontPx(13, H);
    page.overview_scene = BuildScene(session, result, oo);
    page.overview_scene.AddTo(page.overview);
    FrameCamera(page.overview_scene, static_cast<double>(inset.w) / inset.h, page.overview, 0.1,
                0.0);
    page.overview->SetUseFXAA(true);
    const int f = ScaledFontPx(13, H);
    Text(page.overview,
         "sensor frame of " + result.samples[page.selected_sample].id +
             " and its whole field of view",
         0.7 * f, inset.h - 0.6 * f, FontFace::kSans, f, kTextColor, false, true);
  }
  {
    const int f = ScaledFontPx(15, H);
    const double pad = 0.9 * f;
    Text(page.view3d, "3D view, robot base frame (mm)", pad, view_box.h - pad, FontFace::kSansBold,
         ScaledFontPx(17, H), kTextColor, false, true);
    Text(page.view3d,
         Format("Sphere R %.3f mm at the calibrated centre, laser planes near it, arc points",
                result.solution.sphere_radius),
         pad, view_box.h - pad - 1.6 * f, FontFace::kSans, f, kMutedTextColor, false, true);
    Text(page.view3d,
         Format("Dots inside: sphere-centre observations, deviation from the centre drawn ×%g",
                page.scene.center_exaggeration),
         pad, view_box.h - pad - 3.0 * f, FontFace::kSans, f, kMutedTextColor, false, true);
    // Status legend.
    std::map<SampleStatus, int> counts;
    for (const SampleResult& s : result.samples) ++counts[s.status];
    const double lx = triad_side + 2.0 * pad;
    double y = pad;
    for (SampleStatus st :
         {SampleStatus::kFitFailed, SampleStatus::kOperator, SampleStatus::kOutsideWindow,
          SampleStatus::kSolveRejected, SampleStatus::kUsed}) {
      if (counts[st] == 0) continue;
      Text(page.view3d, "●", lx, y, FontFace::kSans, f, StatusColor(st));
      Text(page.view3d, Format("%s (%d)", StatusLabel(st).c_str(), counts[st]), lx + 1.3 * f, y,
           FontFace::kSans, f, kTextColor);
      y += 1.45 * f;
    }
    Text(page.view3d, "planes, arcs and centres by status:", lx, y, FontFace::kSans, f,
         kMutedTextColor);
  }

  // Charts.
  ChartStyle cs;
  cs.font_px = ScaledFontPx(14, H);
  cs.line_width = static_cast<float>(std::max(1.5, 2.0 * H / 1080.0));
  cs.marker_size = static_cast<float>(std::max(5.0, 8.0 * H / 1080.0));
  size_t longest_id = 1;
  for (const SampleResult& s : result.samples) longest_id = std::max(longest_id, s.id.size());
  const ChartMargins margins =
      DefaultMargins(cs, 0.62 * static_cast<double>(std::min<size_t>(longest_id, 12)), true);
  page.delta_d = BuildDeltaDChart(result, cs, in.delta_d_threshold_mm);
  LayOutSampleChart(window, {0, 0, delta_w, chart_h}, &page.delta_d, margins, cs,
                    &page.delta_d_view);
  page.ratio = BuildRatioChart(result, cs);
  LayOutSampleChart(window, {delta_w, 0, left_w - delta_w, chart_h}, &page.ratio, margins, cs,
                    &page.ratio_view);

  // Text panel: its font shrunk if the lines would not fit, down to a size still read at arm's
  // length (14 px at 1080 lines), then the samples left out summarised rather than smaller.
  const Box panel{left_w, 0, panel_w, body_h};
  page.text_panel = AddRenderer(window, panel, kPanelBackground);
  const int min_f = std::max(7, ScaledFontPx(14, H));
  int f = ScaledFontPx(18, H);
  for (int summary = 0; summary <= 3; ++summary) {
    f = ScaledFontPx(18, H);
    bool fits = false;
    for (int attempt = 0; attempt < 8; ++attempt) {
      const size_t wrap = static_cast<size_t>((panel.w - 2.2 * f) / (0.60 * f));
      page.text = ReportTextLines(session, result, wrap, summary);
      double needed = 2.0 * f;
      for (const TextLine& l : page.text) {
        needed += (l.style == TextLine::kHeading ? 1.9 : 1.38) * f;
      }
      needed += 4 * 1.3 * f;  // Footer.
      fits = needed <= panel.h;
      if (fits || f <= min_f) break;
      f = std::max(min_f, static_cast<int>(f * 0.92));
    }
    page.text_summary = summary;
    if (fits) break;
    // Summarised and still too long (many warnings): smaller, as a last resort.
    for (int attempt = 0; summary == 3 && attempt < 4; ++attempt) {
      const int next = std::min(f - 1, static_cast<int>(f * 0.92));
      if (next < std::max(7, ScaledFontPx(13, H))) break;
      f = next;
      const size_t wrap = static_cast<size_t>((panel.w - 2.2 * f) / (0.60 * f));
      page.text = ReportTextLines(session, result, wrap, summary);
      double needed = 2.0 * f + 4 * 1.3 * f;
      for (const TextLine& l : page.text) {
        needed += (l.style == TextLine::kHeading ? 1.9 : 1.38) * f;
      }
      if (needed <= panel.h) break;
    }
  }
  page.font_px = f;
  {
    const double pad = 1.1 * f;
    double y = panel.h - pad;
    for (const TextLine& l : page.text) {
      const bool heading = l.style == TextLine::kHeading;
      if (heading) y -= 0.45 * f;
      const FontFace face = heading                      ? FontFace::kSansBold
                            : l.style == TextLine::kMono ? FontFace::kMono
                                                         : FontFace::kSans;
      const int size = heading                      ? static_cast<int>(std::lround(f * 1.12))
                       : l.style == TextLine::kNote ? std::max(7, f - 2)
                                                    : f;
      double x = pad;
      if (l.bullet) {
        Text(page.text_panel, "●", pad + 0.6 * f, y, FontFace::kSans, size, *l.bullet, false, true);
        x = pad + 1.9 * f;
      }
      if (!l.text.empty()) Text(page.text_panel, l.text, x, y, face, size, l.color, false, true);
      y -= (heading ? 1.45 : 1.38) * f;
    }
    const int nf = std::max(7, f - 3);
    const std::string note =
        "± values are 1σ uncertainty from the solver's covariance. σ and ΔD (paper eq. 12–13) "
        "measure how consistently the samples agree with each other, not accuracy: a biased "
        "hand-eye can be perfectly consistent.";
    const auto lines = Wrap(note, static_cast<size_t>((panel.w - 2.2 * f) / (0.58 * nf)));
    double fy = pad * 0.8 + (lines.size() - 1) * 1.3 * nf;
    for (const auto& l : lines) {
      Text(page.text_panel, l, pad, fy, FontFace::kSans, nf, kMutedTextColor);
      fy -= 1.3 * nf;
    }
  }
  return page;
}

std::vector<int> GallerySamples(const CalibrationResult& result, int count) {
  std::vector<int> used, rejected;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    (result.samples[i].status == SampleStatus::kUsed ? used : rejected)
        .push_back(static_cast<int>(i));
  }
  auto by_dd = [&](int a, int b) {
    const SampleResult& x = result.samples[a];
    const SampleResult& y = result.samples[b];
    const int rank_x = x.status == SampleStatus::kFitFailed ? 0 : 1;
    const int rank_y = y.status == SampleStatus::kFitFailed ? 0 : 1;
    if (rank_x != rank_y) return rank_x < rank_y;
    return x.delta_d > y.delta_d;
  };
  std::stable_sort(used.begin(), used.end(), by_dd);
  std::stable_sort(rejected.begin(), rejected.end(), by_dd);
  std::vector<int> out;
  for (size_t k = 0; k < used.size() && static_cast<int>(k) < count; ++k) out.push_back(used[k]);
  for (size_t k = 0; k < rejected.size() && static_cast<int>(k) < count; ++k)
    out.push_back(rejected[k]);
  return out;
}

GalleryPage BuildGalleryPage(const ReportInput& in, int count, vtkRenderWindow* window) {
  GalleryPage page;
  const Session& session = *in.session;
  const CalibrationResult& result = *in.result;
  int* size = window->GetSize();
  const int W = size[0], H = size[1];
  const int title_h = static_cast<int>(std::lround(84.0 * H / 1080.0));
  page.title_bar = AddRenderer(window, {0, H - title_h, W, title_h}, kTitleBackground);
  BuildTitleBar(page.title_bar, {0, H - title_h, W, title_h}, in, "Worst samples", H);
  const std::vector<int> samples = GallerySamples(result, count);
  const int body_h = H - title_h;
  if (samples.empty()) {
    auto r = AddRenderer(window, {0, 0, W, body_h}, kPageBackground);
    Text(r, "No samples to show.", W / 2.0, body_h / 2.0, FontFace::kSans, ScaledFontPx(20, H),
         kTextColor);
    return page;
  }
  // The grid whose cells come closest to 4:3 while being largest.
  const int m = static_cast<int>(samples.size());
  double best = -1;
  for (int cols = 1; cols <= m; ++cols) {
    const int rows = (m + cols - 1) / cols;
    const double cw = static_cast<double>(W) / cols, ch = static_cast<double>(body_h) / rows;
    const double score = std::min(cw, ch * 4.0 / 3.0);
    if (score > best) {
      best = score;
      page.columns = cols;
      page.rows = rows;
    }
  }
  const int cw = W / page.columns, ch = body_h / page.rows;
  const double scale = std::min(1.0, std::min(cw / 640.0, ch / 480.0) * 1.25);
  ChartStyle cs;
  cs.font_px =
      std::max(7, static_cast<int>(std::lround(ScaledFontPx(14, H) * std::max(0.7, scale))));
  cs.line_width = static_cast<float>(std::max(1.5, 2.0 * H / 1080.0));
  cs.marker_size = static_cast<float>(std::max(5.0, 8.0 * H / 1080.0 * std::max(0.7, scale)));
  const int f = cs.font_px;
  const ArcFitOptions arc_options;
  for (int k = 0; k < m; ++k) {
    GalleryCell cell;
    cell.sample = samples[k];
    const SampleResult& r = result.samples[cell.sample];
    const Box box{(k % page.columns) * cw, body_h - (k / page.columns + 1) * ch, cw, ch};
    cell.renderer = AddRenderer(
        window, box, k % 2 == (k / page.columns) % 2 ? kPageBackground : kPanelBackground);
    cell.chart =
        BuildProfileChart(session, result, cell.sample, cs, arc_options.inlier_threshold_mm);
    // Caption on top; the profile with equal axes; the residuals below it on the same x axis
    // (whose tick labels and title only the residuals carry).
    cell.chart.profile->SetShowLegend(false);
    const auto legend_lines = LegendLines(cell.chart.legend, cw - 2.0 * f, f);
    const int caption_h = static_cast<int>((3.3 + 1.45 * legend_lines.size()) * f);
    const ChartMargins base = DefaultMargins(cs, 1.0);
    const int plot_h = ch - caption_h - static_cast<int>(0.6 * f) - base.bottom;
    const int resid_h = static_cast<int>(plot_h * 0.26);
    const int gap = static_cast<int>(0.7 * f);
    ChartMargins rm = base;
    rm.top = ch - base.bottom - resid_h;
    ChartMargins pm = base;
    pm.top = caption_h + static_cast<int>(0.6 * f);
    pm.bottom = base.bottom + resid_h + gap;
    PlaceChart(cell.chart.profile, cw, ch, pm);
    SetEqualAspect(cell.chart.profile, cell.chart.data_bounds, cw, ch, pm);
    vtkAxis* pb = cell.chart.profile->GetAxis(vtkAxis::BOTTOM);
    pb->SetTitle("");
    pb->SetLabelsVisible(false);
    PlaceChart(cell.chart.residuals, cw, ch, rm);
    vtkAxis* rb = cell.chart.residuals->GetAxis(vtkAxis::BOTTOM);
    rb->SetBehavior(vtkAxis::FIXED);
    rb->SetMinimum(pb->GetMinimum());
    rb->SetMaximum(pb->GetMaximum());
    rb->SetRange(pb->GetMinimum(), pb->GetMaximum());
    vtkNew<vtkContextActor> actor;
    actor->GetScene()->AddItem(cell.chart.profile);
    actor->GetScene()->AddItem(cell.chart.residuals);
    cell.renderer->AddActor(actor);

    // The leave-one-out influence of a used sample (issue 15 #4): how far leaving it out moves
    // the hand-eye, in its sigmas.
    const std::string influence = r.status != SampleStatus::kUsed ? std::string()
                                  : r.influence_sigma >= 1e6
                                      ? std::string(" · the hand-eye rests on it")
                                      : Format(" · influence %.1f σ", r.influence_sigma);
    const std::string value =
        r.arc.ok
            ? Format("r/R %.3f · ΔD %.4f mm · fit RMS %.4f mm", r.r_over_R, r.delta_d, r.arc.rms) +
                  influence
            : Format("%d points, %d on the best circle", r.arc.points, r.arc.arc_points);
    cell.caption = {r.id + "  (group " + r.group + ")", StatusLabel(r.status), value, r.reason};
    const double pad = 0.8 * f;
    Text(cell.renderer, r.id, pad, ch - pad, FontFace::kSansBold, static_cast<int>(f * 1.25),
         kTextColor, false, true);
    Text(cell.renderer, "group " + r.group + " · " + value, pad + (r.id.size() + 1.5) * 0.75 * f,
         ch - pad - 0.15 * f, FontFace::kSans, f, kTextColor, false, true);
    Text(cell.renderer, "●", pad, ch - pad - 1.75 * f, FontFace::kSans, f, StatusColor(r.status),
         false, true);
    Text(cell.renderer,
         r.status == SampleStatus::kUsed || r.status == SampleStatus::kOperator || r.reason.empty()
             ? StatusLabel(r.status)
             : r.reason,
         pad + 1.3 * f, ch - pad - 1.75 * f, FontFace::kSans, f, kTextColor, false, true);
    DrawLegend(cell.renderer, legend_lines, 0.5 * cw, ch - pad - 4.0 * f, f);
    page.cells.push_back(std::move(cell));
  }
  return page;
}

}  // namespace spherecal
