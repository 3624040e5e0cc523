// The pieces every report page is built of (report_page.cc, verify_page.cc): viewports in
// pixels, text actors, charts in a renderer, text measured and fitted.
#pragma once

#include <string>
#include <vector>

#include <vtkChartXY.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "views/style.h"

namespace spherecal {

// Pixel rectangle of a viewport, origin bottom left.
struct Box {
  int x = 0, y = 0, w = 0, h = 0;
};

// A renderer over the pixel box `b` of `window`, with background `bg`.
vtkSmartPointer<vtkRenderer> AddRenderer(vtkRenderWindow* window, const Box& b, const Rgb& bg);

// A text actor at pixel (x, y) of its renderer's viewport.
vtkSmartPointer<vtkTextActor> Text(vtkRenderer* renderer, const std::string& text, double x,
                                   double y, FontFace face, int size, const Rgb& color,
                                   bool right = false, bool top = false);

// Shows a chart in a renderer.
void AddChart(vtkRenderer* renderer, vtkChartXY* chart);

// Width of `text` in pixels as a vtkTextActor draws it.
double TextWidth(const std::string& text, FontFace face, int size);

// `text`, shortened with "…" (at its end, or at its start if `keep_end`) to fit `width` pixels.
std::string FitText(const std::string& text, double width, FontFace face, int size, bool keep_end);

// Splits `text` into lines of at most `width` characters at spaces (continuations indented).
std::vector<std::string> Wrap(const std::string& text, size_t width);

}  // namespace spherecal
