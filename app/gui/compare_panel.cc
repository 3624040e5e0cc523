// The Solve panel's A/B section (issue 19): "pin as A" keeps the current result; every later
// result is B, shown beside A (the hand-eye in the session's convention), with B − A per
// parameter, its 1σ and whether it is significant (app/gui/ab_compare.h says how the σ is
// taken); "clear A" ends it. The charts overlay A's points in grey (GuiViews).
#include <imgui.h>

#include <string>
#include <vector>

#include "app/gui/ab_compare.h"
#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "core/pose.h"
#include "views/style.h"

namespace spherecal {

void DrawCompareSection(AppState& state, PanelContext& ctx) {
  const CalibrationResult* a = state.pinned_a();
  const CalibrationResult* b = state.result();
  if (a == nullptr) {
    if (b == nullptr) ImGui::BeginDisabled();
    if (ImGui::SmallButton("pin as A") && state.PinA()) {
      ctx.status = "this result pinned as A: every later result is compared with it";
    }
    if (b == nullptr) ImGui::EndDisabled();
    ctx.layout->Item("solve.pin_a");
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip(
          "Keep this result as A: every later result (another method, a rejection, a window) is "
          "B,\n"
          "compared with A here and drawn over A's points (grey) in the ΔD and r/R charts.");
    }
    ImGui::SameLine();
    ImGui::TextDisabled("to compare a later solve with this one");
    ctx.layout->Value("solve.ab", "");
    return;
  }
  if (ImGui::SmallButton("clear A")) {
    state.ClearA();
    ctx.status = "A cleared";
    ctx.layout->Value("solve.ab", "");
    return;
  }
  ctx.layout->Item("solve.clear_a");
  if (b != nullptr) {
    ImGui::SameLine();
    if (ImGui::SmallButton("pin B as A") && state.PinA()) {
      ctx.status = "B pinned as A";
      a = state.pinned_a();  // The A read above may be gone with the pin.
    }
    ctx.layout->Item("solve.pin_a");
  }
  const std::string change =
      b != nullptr ? DescribeChange(state.pinned_a_decisions(), state.result_decisions())
                   : std::string();
  ImGui::SameLine();
  if (b == nullptr) {
    ImGui::TextWrapped("A/B: no B (no result for these decisions, see above)");
  } else {
    ImGui::TextWrapped("A/B: B = A with %s",
                       change.empty() ? "the same decisions" : change.c_str());
  }
  ctx.layout->Value("solve.ab.change", change);
  if (b == nullptr) {
    ctx.layout->Value("solve.ab", "no B");
    return;
  }
  const AbComparison c = CompareAb(*a, state.pinned_a_decisions(), *b, state.result_decisions());
  const std::string summary = c.Summary();
  ImGui::PushStyleColor(ImGuiCol_Text, c.significant() ? ToImColor(okabe_ito::kVermillion)
                                                       : ImGui::GetStyleColorVec4(ImGuiCol_Text));
  ImGui::TextWrapped("%s", summary.c_str());
  ImGui::PopStyleColor();
  ctx.layout->Item("solve.ab.summary");
  if (ImGui::BeginTable("ab_delta", 4, ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupColumn("B − A (flange axes)");
    ImGui::TableSetupColumn("");
    ImGui::TableSetupColumn("1σ");
    ImGui::TableSetupColumn("|B − A| / σ");
    ImGui::TableHeadersRow();
    for (int k = 0; k < 6; ++k) {
      const int decimals = k < 3 ? 4 : 3;
      const bool beyond = c.basis != DifferenceSigma::kNone && c.ratio[k] > c.limit_sigma;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(DifferenceName(k));
      ImGui::TableNextColumn();
      ImGui::Text("%+.*f %s", decimals, c.delta[k], DifferenceUnit(k));
      ImGui::TableNextColumn();
      if (c.basis != DifferenceSigma::kNone) ImGui::Text("± %.*f", decimals, c.sigma[k]);
      ImGui::TableNextColumn();
      if (c.basis != DifferenceSigma::kNone) {
        if (beyond) ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
        ImGui::Text("%.2fσ", c.ratio[k]);
        if (beyond) ImGui::PopStyleColor();
      }
    }
    ImGui::EndTable();
  }
  const std::string basis = c.BasisText();
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("%s", basis.c_str());
  ImGui::PopStyleColor();
  const Session& s = state.session();
  const std::vector<double> va =
      ValuesFromPose(s.convention, a->solution.flange_from_sensor, s.LengthToMm());
  const std::vector<double> vb =
      ValuesFromPose(s.convention, b->solution.flange_from_sensor, s.LengthToMm());
  const std::vector<std::string> names = PoseValueNames(s.convention);
  const std::vector<std::string> units = PoseValueUnits(s.convention, s.units);
  if (ImGui::BeginTable("ab_values", 3, ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupColumn(PoseConventionName(s.convention).c_str());
    ImGui::TableSetupColumn("A");
    ImGui::TableSetupColumn("B");
    ImGui::TableHeadersRow();
    for (size_t k = 0; k < va.size() && k < vb.size(); ++k) {
      const int decimals = PoseValueDecimals(units[k]);
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(names[k].c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.*f %s", decimals, va[k], units[k].c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.*f %s", decimals, vb[k], units[k].c_str());
    }
    ImGui::EndTable();
  }
  ctx.layout->Value("solve.ab", c.significant() ? "significant" : "not significant");
  ctx.layout->Value("solve.ab.summary", summary);
  ctx.layout->Value("solve.ab.basis", basis);
  ctx.layout->Value("solve.ab.delta",
                    Format("%.6f %.6f %.6f %.6f %.6f %.6f", c.delta[0], c.delta[1], c.delta[2],
                           c.delta[3], c.delta[4], c.delta[5]));
  ctx.layout->Value("solve.ab.sigma",
                    Format("%.6f %.6f %.6f %.6f %.6f %.6f", c.sigma[0], c.sigma[1], c.sigma[2],
                           c.sigma[3], c.sigma[4], c.sigma[5]));
}

}  // namespace spherecal
