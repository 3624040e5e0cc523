// Window panel: the hard r/R window. Sliders recompute live while dragged (samples outside
// change colour at once) and become one decision when released; typed values commit on Enter.
#include <cmath>

#include <imgui.h>

#include "app/gui/app_state.h"
#include "app/gui/panels.h"

namespace spherecal {

void DrawWindowPanel(AppState& state, const PixelRect& rect, PanelContext& ctx) {
  BeginPanel("r/R window", rect);
  ctx.layout->Window("panel.window");
  Decisions d = state.decisions();
  bool apply = d.window.has_value();
  if (ImGui::Checkbox("apply a hard r/R window", &apply)) {
    if (apply) {
      d.window = std::array<double, 2>{0.6, 0.92};
    } else {
      d.window.reset();
    }
    state.Commit(d);
  }
  ctx.layout->Item("window.apply");
  if (!d.window) {
    ImGui::TextDisabled("none: samples are weighted by their sensitivity");
    ImGui::TextDisabled("(the paper's window is [0.60, 0.92])");
    ImGui::End();
    return;
  }
  float lo = static_cast<float>((*d.window)[0]), hi = static_cast<float>((*d.window)[1]);
  ImGui::SetNextItemWidth(-90);
  bool changed = ImGui::SliderFloat("lower##slider", &lo, 0.0f, 1.02f, "%.3f");
  ctx.layout->Item("window.lo_slider");
  bool released = ImGui::IsItemDeactivatedAfterEdit();
  ImGui::SetNextItemWidth(-90);
  changed |= ImGui::SliderFloat("upper##slider", &hi, 0.0f, 1.02f, "%.3f");
  ctx.layout->Item("window.hi_slider");
  released |= ImGui::IsItemDeactivatedAfterEdit();
  // Typed values: committed on Enter.
  ImGui::SetNextItemWidth(110);
  // Doubles, so that review.json holds what was typed (a float 0.6 is 0.6000000238).
  double lo_typed = (*d.window)[0], hi_typed = (*d.window)[1];
  const bool lo_done = ImGui::InputDouble("##lo_typed", &lo_typed, 0, 0, "%.4f",
                                          ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("window.lo_input");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  const bool hi_done = ImGui::InputDouble("typed (Enter)##hi_typed", &hi_typed, 0, 0, "%.4f",
                                          ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("window.hi_input");
  if (lo_done || hi_done) {
    lo = static_cast<float>(lo_typed);
    hi = static_cast<float>(hi_typed);
    changed = released = true;
  }
  if (ImGui::Button("paper [0.60, 0.92]")) {
    lo = 0.6f;
    hi = 0.92f;
    changed = released = true;
  }
  ctx.layout->Item("window.paper");
  if (changed || released) {
    if (!(lo < hi) || ((lo_done || hi_done) && !(lo_typed < hi_typed))) {
      ctx.status = "r/R window: the lower bound must be below the upper one";
    } else {
      // Round to what is shown, so review.json holds the values the operator saw.
      d.window =
          std::array<double, 2>{std::round(lo * 1000.0) / 1000.0, std::round(hi * 1000.0) / 1000.0};
      if (lo_done || hi_done) d.window = std::array<double, 2>{lo_typed, hi_typed};
      if (released) {
        state.Commit(d);
      } else {
        state.Preview(d);
      }
    }
  }
  ctx.layout->Value("window.lo", Format("%.3f", (*d.window)[0]));
  ctx.layout->Value("window.hi", Format("%.3f", (*d.window)[1]));
  // From the arcs and the decisions, so that it holds after a solve that failed too.
  const int outside = state.OutsideWindowCount();
  StatusDot(StatusColor(SampleStatus::kOutsideWindow));
  ImGui::Text("%d sample(s) outside [%.3f, %.3f]", outside, (*d.window)[0], (*d.window)[1]);
  ctx.layout->Value("window.outside", std::to_string(outside));
  ImGui::End();
}

}  // namespace spherecal
