// Review panel: steps through the samples by ΔD or by status (N / P keys), shows the selected
// one and lets the operator reject or restore it; the 3D view frames it and the profile chart
// shows its points, fit and residuals.
#include <imgui.h>

#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "core/diagnosis.h"

namespace spherecal {

SampleDiagnosis CurrentDiagnosis(const AppState& state, PanelContext& ctx, int index) {
  const CalibrationResult* r = state.result();
  if (r == nullptr || state.failed() || index < 0 ||
      r->samples.size() != state.session().samples.size() ||
      index >= static_cast<int>(r->samples.size())) {
    return SampleDiagnosis();
  }
  PanelContext::DiagnosisCache& cache = ctx.diagnosis;
  if (cache.generation != state.result_generation() || cache.result != r) {
    cache.scale = ComputeDiagnosisScale(state.session(), *r);
    cache.generation = state.result_generation();
    cache.result = r;
  }
  return DiagnoseSample(state.session(), *r, cache.scale, static_cast<size_t>(index));
}

void DrawReviewPanel(AppState& state, const PixelRect& rect, PanelContext& ctx) {
  BeginPanel("Review", rect);
  ctx.layout->Window("panel.review");
  // What the last change did to the result, when the operator must know: the hand-eye moved
  // beyond 3 sigma of the result before, or the search changed a side (each selectable).
  const ResultChange& change = state.last_change();
  ctx.layout->Value("review.change", change.Text());
  if (change.announce()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
    ImGui::TextWrapped("⚠ %s", change.Text().c_str());
    ImGui::PopStyleColor();
    ctx.layout->Item("review.change");
    for (size_t k = 0; k < change.sides.size() && k < 8; ++k) {
      if (k > 0) ImGui::SameLine();
      ImGui::PushID(static_cast<int>(k));
      if (ImGui::SmallButton(change.sides[k].id.c_str())) {
        state.selected = change.sides[k].index;
        ctx.frame_selection = true;
      }
      ctx.layout->Item("review.change_side." + change.sides[k].id);
      ImGui::PopID();
    }
  }
  const char* orders[] = {"by ΔD, largest first", "by status, rejected first"};
  ImGui::SetNextItemWidth(-120);
  ImGui::Combo("step order", &ctx.review_order, orders, 2);
  ctx.layout->Item("review.order");
  if (ImGui::Button("◀ previous (P)")) StepSelection(state, ctx, -1);
  ctx.layout->Item("review.previous");
  ImGui::SameLine();
  if (ImGui::Button("next (N) ▶")) StepSelection(state, ctx, +1);
  ctx.layout->Item("review.next");
  ImGui::SameLine();
  // The views keep their scales for the session (before/after compare) until this.
  if (ImGui::Button("rescale views (S)") && ctx.views != nullptr) ctx.views->Rescale();
  ctx.layout->Item("review.rescale");
  const CalibrationResult* r = state.last_good();
  const int i = state.selected;
  if (r == nullptr || i < 0 || i >= static_cast<int>(r->samples.size())) {
    ImGui::TextDisabled("no sample selected: click one in 3D, a chart or the table");
    ImGui::End();
    return;
  }
  const SampleResult& s = r->samples[i];
  const std::vector<int> order = ReviewOrder(state, ctx.review_order);
  int pos = 0;
  for (size_t k = 0; k < order.size(); ++k) pos = order[k] == i ? static_cast<int>(k) : pos;
  ImGui::SameLine();
  ImGui::TextDisabled("%d / %zu", pos + 1, order.size());
  StatusDot(StatusColor(s.status));
  ImGui::Text("%s  (group %s): %s", s.id.c_str(), s.group.c_str(), StatusLabel(s.status).c_str());
  ctx.layout->Value("review.selected", s.id);
  if (s.arc.ok) {
    ImGui::Text("r/R %.3f   ΔD %.4f mm   RMS %.4f mm", s.r_over_R, s.delta_d, s.arc.rms);
    ImGui::Text("arc %d of %d points, span %.0f°, side %s%s", s.arc.arc_points, s.arc.points,
                s.arc.span_deg, s.side > 0 ? "+" : "−", s.side_inferred ? " (inferred)" : "");
  }
  if (!s.reason.empty()) ImGui::TextWrapped("reason: %s", s.reason.c_str());
  // What is most likely wrong with it (core/diagnosis.h), of the current result only: a
  // problem in vermillion like the window's other warnings, a decision muted.
  const SampleDiagnosis diagnosis =
      r == state.result() ? CurrentDiagnosis(state, ctx, i) : SampleDiagnosis();
  ctx.layout->Value("review.diagnosis", diagnosis.text);
  if (!diagnosis.text.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text,
                          ToImColor(diagnosis.problem ? okabe_ito::kVermillion : kMutedTextColor));
    ImGui::TextWrapped("%s%s",
                       diagnosis.problem ? "⚠ diagnosis: " : "diagnosis: ", diagnosis.text.c_str());
    ImGui::PopStyleColor();
    ctx.layout->Item("review.diagnosis");
  }
  bool use = state.decisions().operator_rejected.count(s.id) == 0;
  if (ImGui::Checkbox("use this sample", &use)) SetRejected(state, i, !use);
  ctx.layout->Item("review.use");
  ImGui::SameLine();
  ImGui::TextUnformatted("side");
  ImGui::SameLine();
  SideCombo(state, i, &s);
  ctx.layout->Item("review.side");
  ImGui::SameLine();
  if (ImGui::Button("frame in 3D")) ctx.frame_selection = true;
  ctx.layout->Item("review.frame");
  ImGui::End();
}

}  // namespace spherecal
