// The window's panels, one file each. Each draws one ImGui window at a rectangle the frame
// chose, reads the AppState and changes it only through its decisions (Preview / Commit) and
// the selection. Per-frame UI needs that are not application state travel in PanelContext.
#pragma once

#include <string>
#include <vector>

#include "app/gui/gui_views.h"
#include "app/gui/layout.h"
#include "core/diagnosis.h"
#include "views/style.h"

struct ImVec4;

namespace spherecal {

class AppState;
class ReportExport;
struct GlContextSwitch;

struct PanelContext {
  GuiViews* views = nullptr;
  LayoutRecorder* layout = nullptr;
  std::vector<std::string> recent;  // Recently opened sessions, newest first.
  std::string open_path;            // The path being typed in the session panel.
  std::string open_request;         // Set by the session panel: a folder to open.
  std::string open_error;           // Why the last open failed.
  std::string status;               // One line for the status bar.
  bool frame_selection = false;     // Set when the 3D view should frame the selection.
  int review_order = 0;             // 0 by ΔD (largest first), 1 by status (rejected first).
  std::string export_folder;        // Where the Solve panel exports to.
  // An export of a result whose verdict is "fail", asked to be confirmed: "result.json",
  // "OpenCV YAML" or "report PNG" (the button's label); empty when none is pending.
  std::string pending_export;
  // Exports (the same functions as the CLI); return a message for the status line.
  std::string (*export_result_json)(const AppState&, const std::string&) = nullptr;
  std::string (*export_opencv_yaml)(const AppState&, const std::string&) = nullptr;
  std::string (*export_report_png)(const AppState&, const std::string&,
                                   const GlContextSwitch*) = nullptr;
  const GlContextSwitch* export_context = nullptr;
  // Renders the report PNG off the UI thread (the window's); null: export_report_png, at once.
  ReportExport* report = nullptr;
  bool export_folder_used = false;  // Set when an export wrote into export_folder, or created it.
  // The sub-folders offered for export_folder while it does not exist, listed for that text.
  std::string export_completion_for;
  std::vector<std::string> export_completions;
  // The diagnosis yardsticks (core/diagnosis.h) of the result they were computed for, kept
  // until AppState::result_generation() changes (CurrentDiagnosis).
  struct DiagnosisCache {
    unsigned long generation = ~0ul;
    const CalibrationResult* result = nullptr;
    DiagnosisScale scale;
  } diagnosis;
};

// Rectangles are window pixels, origin top left.
void DrawSessionPanel(AppState* state, const PixelRect& rect, PanelContext& ctx);
void DrawWindowPanel(AppState& state, const PixelRect& rect, PanelContext& ctx);
void DrawSolvePanel(AppState& state, const PixelRect& rect, PanelContext& ctx);
void DrawSamplesPanel(AppState& state, const PixelRect& rect, PanelContext& ctx);
void DrawReviewPanel(AppState& state, const PixelRect& rect, PanelContext& ctx);
// The base-frame cloud's checkbox at the top right of the 3D view `view3d` (cloud_panel.cc).
void DrawCloudToggle(const PixelRect& view3d, PanelContext& ctx);
// The Solve panel's exports (export_panel.cc), for the result `r` shown.
void DrawExportSection(AppState& state, const CalibrationResult& r, PanelContext& ctx);
// The Solve panel's A/B comparison (compare_panel.cc): "pin as A", then A beside the current
// result (B), B − A with its 1 sigma and significance, and "clear A".
void DrawCompareSection(AppState& state, PanelContext& ctx);

// Shared helpers of the panels (panels.cc).
ImVec4 ToImColor(const Rgb& c, float alpha = 1.0f);
// Begins a fixed panel window at `rect`; always paired with ImGui::End().
bool BeginPanel(const char* title, const PixelRect& rect);
// `text` as it fits `width` pixels in ImGui's current font: whole, or cut at a character
// boundary and ended with "…".
std::string FitToWidth(const std::string& text, float width);
// A coloured "●" status marker followed by the label on the same line.
void StatusDot(const Rgb& color);
// Toggles the operator rejection of sample `index` as one decision.
void SetRejected(AppState& state, int index, bool rejected);
// Sets (+1 / -1) or clears (0: the search decides) the operator's side of sample `index` as one
// decision (undoable).
void SetSide(AppState& state, int index, int side);
// A small combo "auto (+)" / "+" / "−" for sample `index` whose result is `r` (may be null);
// returns true when the operator changed it.
bool SideCombo(AppState& state, int index, const SampleResult* r);
// The sample order of the Review panel (session indices).
std::vector<int> ReviewOrder(const AppState& state, int order);
// Moves the selection to the next (+1) / previous (-1) sample in ReviewOrder.
void StepSelection(AppState& state, PanelContext& ctx, int step);
// The diagnosis of sample `index` in the current result (none while there is no current
// result: solving, or the solve failed), its yardsticks computed once per result
// (review_panel.cc).
SampleDiagnosis CurrentDiagnosis(const AppState& state, PanelContext& ctx, int index);

}  // namespace spherecal
