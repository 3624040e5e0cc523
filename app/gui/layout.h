// Test mode: where the widgets are. Each frame the panels name the widgets they drew; the
// rectangles (window pixels, origin top left) are written as JSON when they change, so tests
// drive the window with real input events without hard-coded pixel positions.
#pragma once

#include <map>
#include <string>

#include "app/gui/gui_views.h"

namespace spherecal {

class LayoutRecorder {
 public:
  // Records the last ImGui item under `name`.
  void Item(const std::string& name);
  // Records the current ImGui window under `name`.
  void Window(const std::string& name);
  void Rect(const std::string& name, const PixelRect& rect);
  void Value(const std::string& name, const std::string& value);
  const std::map<std::string, std::string>& values() const { return values_; }
  const std::map<std::string, PixelRect>& rects() const { return rects_; }
  void Clear() {
    rects_.clear();
    values_.clear();
  }
  // The JSON text of this frame's layout.
  std::string ToJson(int width, int height) const;
  // Writes the layout (atomically) when it differs from the last one written. False and a
  // message on failure.
  bool WriteIfChanged(const std::string& path, int width, int height, std::string* error);

 private:
  std::map<std::string, PixelRect> rects_;
  std::map<std::string, std::string> values_;
  std::string last_written_;
};

}  // namespace spherecal
