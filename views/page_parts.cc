// The pieces every report page is built of (page_parts.h).
#include "views/page_parts.h"

#include <algorithm>
#include <sstream>

#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>

namespace spherecal {

vtkSmartPointer<vtkRenderer> AddRenderer(vtkRenderWindow* window, const Box& b, const Rgb& bg) {
  int* size = window->GetSize();
  const double w = std::max(1, size[0]), h = std::max(1, size[1]);
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetViewport(b.x / w, b.y / h, (b.x + b.w) / w, (b.y + b.h) / h);
  renderer->SetBackground(bg[0], bg[1], bg[2]);
  renderer->SetBackgroundAlpha(1.0);
  window->AddRenderer(renderer);
  return renderer;
}

vtkSmartPointer<vtkTextActor> Text(vtkRenderer* renderer, const std::string& text, double x,
                                   double y, FontFace face, int size, const Rgb& color, bool right,
                                   bool top) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(DisplayText(text).c_str());
  ApplyFont(actor->GetTextProperty(), face, size, color);
  if (right) actor->GetTextProperty()->SetJustificationToRight();
  if (top) actor->GetTextProperty()->SetVerticalJustificationToTop();
  actor->SetPosition(x, y);
  renderer->AddActor2D(actor);
  return actor;
}

void AddChart(vtkRenderer* renderer, vtkChartXY* chart) {
  vtkNew<vtkContextActor> actor;
  actor->GetScene()->AddItem(chart);
  renderer->AddActor(actor);
}

double TextWidth(const std::string& text, FontFace face, int size) {
  vtkNew<vtkTextProperty> p;
  ApplyFont(p, face, size);
  int bbox[4] = {0, 0, 0, 0};
  if (!vtkTextRenderer::GetInstance()->GetBoundingBox(p, DisplayText(text), bbox, 72)) {
    return 0.6 * size * text.size();
  }
  return bbox[1] - bbox[0];
}

std::string FitText(const std::string& text, double width, FontFace face, int size, bool keep_end) {
  if (TextWidth(text, face, size) <= width) return text;
  std::string t = text;
  while (!t.empty()) {
    // Drop one UTF-8 character.
    if (keep_end) {
      size_t n = 1;
      while (n < t.size() && (static_cast<unsigned char>(t[n]) & 0xC0) == 0x80) ++n;
      t.erase(0, n);
    } else {
      size_t n = t.size() - 1;
      while (n > 0 && (static_cast<unsigned char>(t[n]) & 0xC0) == 0x80) --n;
      t.erase(n);
    }
    const std::string candidate = keep_end ? "…" + t : t + "…";
    if (TextWidth(candidate, face, size) <= width) return candidate;
  }
  return "";
}

std::vector<std::string> Wrap(const std::string& text, size_t width) {
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line = "  " + word;
    } else {
      line += (line.empty() ? "" : " ") + word;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace spherecal
