#include "app/gui/layout.h"

#include <imgui.h>
#include <nlohmann/json.hpp>

#include "core/session_io.h"

namespace spherecal {

void LayoutRecorder::Item(const std::string& name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  rects_[name] = {a.x, a.y, b.x - a.x, b.y - a.y};
}

void LayoutRecorder::Window(const std::string& name) {
  const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
  rects_[name] = {p.x, p.y, s.x, s.y};
}

void LayoutRecorder::Rect(const std::string& name, const PixelRect& r) { rects_[name] = r; }

void LayoutRecorder::Value(const std::string& name, const std::string& value) {
  values_[name] = value;
}

std::string LayoutRecorder::ToJson(int width, int height) const {
  nlohmann::json j;
  j["format"] = "spherecal-gui-layout/1";
  j["size"] = {width, height};
  j["widgets"] = nlohmann::json::object();
  for (const auto& [name, r] : rects_) {
    j["widgets"][name] = {{"x", r.x},
                          {"y", r.y},
                          {"w", r.w},
                          {"h", r.h},
                          {"cx", r.x + 0.5f * r.w},
                          {"cy", r.y + 0.5f * r.h}};
  }
  j["values"] = values_;
  return j.dump(1) + "\n";
}

bool LayoutRecorder::WriteIfChanged(const std::string& path, int width, int height,
                                    std::string* error) {
  const std::string text = ToJson(width, height);
  if (text == last_written_) return true;
  try {
    WriteFileAtomically(path, text);
    last_written_ = text;
    return true;
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
}

}  // namespace spherecal
