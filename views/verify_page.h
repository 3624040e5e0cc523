// The one-page PNG of `spherecal verify --report`: the verdict (coloured) with its reasons, the
// per-pose chart (BuildVerifyChart) and the numbers behind it (test, change with its 1 sigma,
// each pose). No window code: the caller owns the window and screenshots it.
#pragma once

#include <string>
#include <vector>

#include <vtkChartXY.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include "core/session.h"
#include "core/verify.h"
#include "views/style.h"

namespace spherecal {

struct VerifyPageInput {
  const Session* session = nullptr;      // Required: the check poses.
  const VerifyResult* result = nullptr;  // Required.
  std::string reference;                 // What was checked, e.g. "old.json (eiv)".
  std::string date;                      // Shown in the title bar. Default empty.
  std::string version = "spherecal 0.1.0";
};

struct VerifyPage {
  vtkSmartPointer<vtkRenderer> title_bar, verdict, chart_view, panel;
  vtkSmartPointer<vtkChartXY> chart;
  std::vector<std::string> panel_lines;  // The text panel, in order.
};

// "STILL VALID", "MOVED" or "INCONCLUSIVE" and its colour (pass, fail, warn).
std::string VerifyLevelLabel(VerifyLevel level);
Rgb VerifyLevelColor(VerifyLevel level);

// Lays the page out into `window` (its current size; no renderers yet).
VerifyPage BuildVerifyPage(const VerifyPageInput& input, vtkRenderWindow* window);

}  // namespace spherecal
