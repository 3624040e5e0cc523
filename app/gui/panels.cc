#include "app/gui/panels.h"

#include <algorithm>
#include <string>

#include <imgui.h>

#include "app/gui/app_state.h"

namespace spherecal {

ImVec4 ToImColor(const Rgb& c, float alpha) {
  return ImVec4(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]),
                alpha);
}

bool BeginPanel(const char* title, const PixelRect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.x, rect.y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(rect.w, rect.h), ImGuiCond_Always);
  return ImGui::Begin(title, nullptr,
                      ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                          ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                          ImGuiWindowFlags_NoBringToFrontOnFocus);
}

std::string FitToWidth(const std::string& text, float width) {
  if (ImGui::CalcTextSize(text.c_str()).x <= width) return text;
  const float room = width - ImGui::CalcTextSize("…").x;
  size_t end = 0;
  for (size_t k = 1; k <= text.size(); ++k) {
    // Whole UTF-8 characters only (a continuation byte is 10xxxxxx).
    if (k < text.size() && (static_cast<unsigned char>(text[k]) & 0xC0) == 0x80) continue;
    if (ImGui::CalcTextSize(text.c_str(), text.c_str() + k).x > room) break;
    end = k;
  }
  return text.substr(0, end) + "…";
}

void StatusDot(const Rgb& color) {
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float h = ImGui::GetTextLineHeight();
  ImGui::GetWindowDrawList()->AddCircleFilled(ImVec2(p.x + 0.5f * h, p.y + 0.5f * h), 0.33f * h,
                                              ImGui::GetColorU32(ToImColor(color)));
  ImGui::Dummy(ImVec2(h, h));
  ImGui::SameLine();
}

void SetRejected(AppState& state, int index, bool rejected) {
  if (index < 0 || index >= static_cast<int>(state.session().samples.size())) return;
  Decisions d = state.decisions();
  const std::string& id = state.session().samples[index].id;
  if (rejected) {
    d.operator_rejected.insert(id);
  } else {
    d.operator_rejected.erase(id);
  }
  state.Commit(d);
}

void SetSide(AppState& state, int index, int side) {
  if (index < 0 || index >= static_cast<int>(state.session().samples.size())) return;
  Decisions d = state.decisions();
  const std::string& id = state.session().samples[index].id;
  if (side == 0) {
    d.side_overrides.erase(id);
  } else {
    d.side_overrides[id] = side > 0 ? 1 : -1;
  }
  state.Commit(d);
}

bool SideCombo(AppState& state, int index, const SampleResult* r) {
  const std::string& id = state.session().samples[index].id;
  const auto it = state.decisions().side_overrides.find(id);
  const int set = it == state.decisions().side_overrides.end() ? 0 : it->second;
  const bool recorded = state.session().samples[index].side.has_value();
  // What the search (or session.json) chose, shown with "auto".
  std::string automatic = recorded ? "file" : "auto";
  if (r != nullptr && r->arc.ok && set == 0) automatic += r->side > 0 ? " (+)" : " (−)";
  if (r != nullptr && r->side_ambiguous && set == 0) automatic += " ?";
  const char* items[] = {automatic.c_str(), "+", "−"};
  int current = set == 0 ? 0 : set > 0 ? 1 : 2;
  ImGui::SetNextItemWidth(ImGui::CalcTextSize("auto (+) ?").x + ImGui::GetFrameHeight() + 8);
  if (ImGui::Combo("##side", &current, items, 3)) {
    SetSide(state, index, current == 0 ? 0 : current == 1 ? 1 : -1);
    return true;
  }
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "side of the sphere centre: auto lets the search decide (\"?\": the data cannot), + or − "
        "sets it (never changed by the search; undo with Ctrl+Z)");
  }
  return false;
}

std::vector<int> ReviewOrder(const AppState& state, int order) {
  const CalibrationResult* r = state.last_good();
  std::vector<int> idx(state.session().samples.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  if (r == nullptr || r->samples.size() != idx.size()) return idx;
  auto dd = [&](int i) { return r->samples[i].arc.ok ? r->samples[i].delta_d : -1.0; };
  if (order == 0) {
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return dd(a) > dd(b); });
  } else {
    auto rank = [&](int i) {
      switch (r->samples[i].status) {
        case SampleStatus::kFitFailed:
          return 0;
        case SampleStatus::kOperator:
          return 1;
        case SampleStatus::kOutsideWindow:
          return 2;
        default:
          return 3;
      }
    };
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
      return rank(a) != rank(b) ? rank(a) < rank(b) : dd(a) > dd(b);
    });
  }
  return idx;
}

void StepSelection(AppState& state, PanelContext& ctx, int step) {
  const std::vector<int> order = ReviewOrder(state, ctx.review_order);
  if (order.empty()) return;
  const auto it = std::find(order.begin(), order.end(), state.selected);
  int pos = it == order.end() ? (step > 0 ? -1 : 0) : static_cast<int>(it - order.begin());
  pos = (pos + step + static_cast<int>(order.size())) % static_cast<int>(order.size());
  state.selected = order[pos];
  ctx.frame_selection = true;
}

}  // namespace spherecal
