// Whole report pages laid out into a vtkRenderWindow of any size: several renderers in
// viewports (title bar, 3D view, charts, text panel). No window code: the caller owns the
// window (on-screen or off-screen) and renders or screenshots it.
//
//   ReportInput input{&session, &result, "2026-12-01 14:03"};
//   ReportPage page = BuildReportPage(input, window->render_window());
//   window->Screenshot("report.png", &error);
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include "core/calibration.h"
#include "core/session.h"
#include "core/simulator.h"
#include "views/charts.h"
#include "views/scene.h"
#include "views/style.h"

class vtkRenderWindow;

namespace spherecal {

struct ReportInput {
  const Session* session = nullptr;           // Required.
  const CalibrationResult* result = nullptr;  // Required; belongs to *session.
  std::string date;    // Shown in the title bar, e.g. "2026-12-01 14:03". Default empty.
  std::string source;  // Where the result comes from, e.g. "result.json". Default empty.
  std::string version = "spherecal 0.1.0";  // Shown in the title bar.
  SensorModel sensor;  // The laser fan drawn in the 3D view. Default SensorModel().
  std::optional<double> delta_d_threshold_mm;  // Default DefaultDeltaDThreshold.
};

// One line of a text panel.
struct TextLine {
  std::string text;
  enum Style { kHeading, kBody, kMono, kNote, kWarning } style = kBody;
  Rgb color = kTextColor;
  std::optional<Rgb> bullet;  // A "●" of this colour before the text (a status colour).
};

// The lines of the main page's text panel: hand-eye (matrix, translation, rotation in the
// session's convention, quaternion) with 1 sigma uncertainty, sphere, consistency per group and
// between groups (paper eq. 12-13, labelled as consistency), sample counts, rejected samples,
// warnings. Long lines are wrapped at `wrap` characters. `summary` 0 (default) lists up to six
// samples left out, each with its reason; 1 names the samples left out by status on at most two
// lines each ("18 outside r/R window: x01, x04, …") and lists the reasons only of those the
// solve or the arc fit left out (up to three); 2 as 1 with one such reason, up to four groups
// and three group pairs; 3 as 2 with no reason (the gallery page has them) and no blank lines
// between the sections (the page uses more summary rather than text too small to read).
std::vector<TextLine> ReportTextLines(const Session& session, const CalibrationResult& result,
                                      size_t wrap = 60, int summary = 0);

struct ReportPage {
  vtkSmartPointer<vtkRenderer> title_bar, view3d, text_panel, delta_d_view, ratio_view;
  vtkSmartPointer<vtkRenderer> overview;  // Inset of the 3D view; null without a used sample.
  vtkSmartPointer<vtkRenderer> triad;     // Base axes in the 3D view's corner.
  Scene scene;                            // The 3D view: every sample near the sphere.
  Scene overview_scene;  // The inset: the selected sample's sensor and whole field of view.
  DeltaDChart delta_d;
  RatioChart ratio;
  std::vector<TextLine> text;
  int selected_sample = -1;  // The sample the inset shows: the used one of largest ΔD.
  int font_px = 16;          // Body text size used: 18 px at 1080 lines, at least 14 unless
                             // the panel holds more than summary 3 gives at 14.
  int text_summary = 0;      // The ReportTextLines summary level the panel needed to fit.
};

// Lays the main page out into `window` (its current size): title bar with session name and
// date; the 3D scene framed by its camera; ΔD and r/R charts; the text panel. Replaces nothing:
// the window should have no renderers yet.
ReportPage BuildReportPage(const ReportInput& input, vtkRenderWindow* window);

// The samples of the outlier gallery, in order: the `count` used samples of largest ΔD (largest
// first), then up to `count` rejected samples (fit failed, then outside the window and
// operator-rejected, each by ΔD).
std::vector<int> GallerySamples(const CalibrationResult& result, int count);

struct GalleryCell {
  int sample = 0;
  vtkSmartPointer<vtkRenderer> renderer;
  ProfileChart chart;
  std::vector<std::string> caption;  // Id, group, status, r/R, ΔD, reason.
};

struct GalleryPage {
  vtkSmartPointer<vtkRenderer> title_bar;
  std::vector<GalleryCell> cells;
  int columns = 0, rows = 0;
};

// Lays the gallery of GallerySamples(result, count) out into `window`: per sample its in-plane
// profile with the fitted circle, inliers and outliers, residuals, and a caption.
GalleryPage BuildGalleryPage(const ReportInput& input, int count, vtkRenderWindow* window);

}  // namespace spherecal
