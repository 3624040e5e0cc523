// Session panel: what was opened (name, sphere, convention, units, counts, warnings), or, with
// no session, a path field and the recent sessions.
#include <map>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "core/pose.h"

namespace spherecal {

void DrawSessionPanel(AppState* state, const PixelRect& rect, PanelContext& ctx) {
  BeginPanel("Session", rect);
  ctx.layout->Window("panel.session");
  if (state == nullptr) {
    ImGui::TextWrapped("Open a session folder (containing session.json):");
    std::string& path = ctx.open_path;
    ImGui::SetNextItemWidth(-80);
    const bool enter = ImGui::InputText("##path", &path, ImGuiInputTextFlags_EnterReturnsTrue);
    ctx.layout->Item("session.path");
    ImGui::SameLine();
    if (ImGui::Button("Open") || enter) ctx.open_request = path;
    ctx.layout->Item("session.open");
    if (!ctx.open_error.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
      ImGui::TextWrapped("%s", ctx.open_error.c_str());
      ImGui::PopStyleColor();
    }
    ImGui::Separator();
    ImGui::TextUnformatted("Recent sessions:");
    if (ctx.recent.empty()) ImGui::TextDisabled("(none yet)");
    for (size_t i = 0; i < ctx.recent.size(); ++i) {
      ImGui::PushID(static_cast<int>(i));
      if (ImGui::Selectable(ctx.recent[i].c_str())) ctx.open_request = ctx.recent[i];
      ctx.layout->Item("session.recent." + std::to_string(i));
      ImGui::PopID();
    }
    ImGui::End();
    return;
  }
  const Session& s = state->session();
  const double u = s.LengthToMm();
  ImGui::TextWrapped("%s", s.name.empty() ? s.folder.filename().c_str() : s.name.c_str());
  ImGui::TextDisabled("%s", s.folder.c_str());
  // The radius of every r/R shown (table, review, charts): the estimated one with its 1 sigma
  // in place of the certified one when the radius is estimated.
  const CalibrationResult* r = state->result();
  if (r != nullptr && r->std_radius_mm > 0) {
    const int d = PoseValueDecimals(s.units) + 1;
    const std::string text =
        Format("R %.*f ± %.*f %s estimated (certified %.*f)", d, r->solution.sphere_radius / u, d,
               r->std_radius_mm / u, s.units.c_str(), d - 1, s.sphere_radius_mm / u);
    ImGui::TextUnformatted(text.c_str());
    ctx.layout->Value("session.estimated_radius", text);
  } else {
    ImGui::Text("certified R %.*f %s, units %s", PoseValueDecimals(s.units), s.sphere_radius_mm / u,
                s.units.c_str(), s.units.c_str());
  }
  // The radius the base-frame cloud gives at this hand-eye (core/base_cloud.h; C shows it).
  if (const BaseCloud* c = state->cloud(); r != nullptr && c != nullptr) {
    const int d = PoseValueDecimals(s.units);
    const std::string text = c->fit.ok
                                 ? Format("cloud R %.*f ± %.*f %s, RMS %.*f %s", d,
                                          c->fit.radius_mm / u, d, c->fit.radius_sigma_mm / u,
                                          s.units.c_str(), d, c->fit.rms_mm / u, s.units.c_str())
                                 : "cloud: " + c->fit.reason;
    ImGui::TextWrapped("%s", text.c_str());
    ctx.layout->Value("session.cloud_radius", text);
  }
  ImGui::Text("poses %s, profile axes %s,%s", PoseConventionName(s.convention).c_str(),
              AxisName(s.profile_axes[0]).c_str(), AxisName(s.profile_axes[1]).c_str());
  int fit_ok = 0;
  for (const ArcFit& a : state->arcs()) fit_ok += a.ok;
  const std::vector<std::string> groups =
      EffectiveGroups(s, CalibrationOptions().group_tolerance_deg);
  std::map<std::string, int> per_group;
  for (const auto& g : groups) ++per_group[g];
  ImGui::Text("%zu samples, %zu groups, %d arcs fitted", s.samples.size(), per_group.size(),
              fit_ok);
  if (r != nullptr) {
    ImGui::Text("used %d, rejected %d (operator %zu)", r->used,
                static_cast<int>(r->samples.size()) - r->used,
                state->decisions().operator_rejected.size());
  }
  // Warnings: review.json, saving, arc fits.
  const ReviewLoad& review = state->review();
  const bool review_bad =
      !review.kept_aside.empty() || (!review.found && review.message.find("review.json:") == 0);
  ImGui::PushStyleColor(
      ImGuiCol_Text, review_bad ? ToImColor(okabe_ito::kVermillion) : ToImColor(kMutedTextColor));
  if (state->saves() > 0 && !review_bad) {
    ImGui::TextWrapped("decisions saved to review.json (%d change%s this session)", state->saves(),
                       state->saves() == 1 ? "" : "s");
  } else {
    ImGui::TextWrapped("%s", review.message.c_str());
  }
  ImGui::PopStyleColor();
  ctx.layout->Item("session.review_message");
  if (!state->persist()) ImGui::TextDisabled("read-only view: decisions are not saved");
  if (!state->save_error().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
    ImGui::TextWrapped("%s", state->save_error().c_str());
    ImGui::PopStyleColor();
  }
  if (fit_ok < static_cast<int>(s.samples.size())) {
    ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
    ImGui::TextWrapped("%d arc fit(s) failed (see Samples)",
                       static_cast<int>(s.samples.size()) - fit_ok);
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

}  // namespace spherecal
