// Solve panel: method and its options, the result in the session's convention +- 1 sigma,
// group sigma, ΔD between groups, warnings, a CalibrationError as a message, and the exports.
#include <imgui.h>
#include <imgui_stdlib.h>

#include "app/gui/app_state.h"
#include "app/gui/panels.h"
#include "core/methods.h"
#include "core/pose.h"
#include "views/style.h"

#include <algorithm>
#include <map>
#include <vector>

namespace spherecal {

namespace {
// Robust losses: "" is the method's own (core/methods.h: eiv huber, joint cauchy).
const std::optional<RobustLoss> kLosses[] = {std::nullopt, RobustLoss::kHuber, RobustLoss::kCauchy,
                                             RobustLoss::kNone};
const char* const kLossLabels[] = {"loss: method's own", "huber", "cauchy", "none (least squares)"};

void Warning(const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

// The verdict as a band in its colour across the panel: the level and the first reason; the
// others in a tooltip (issue 15: a failed result must not look like a good one).
void VerdictBanner(const Verdict& v, PanelContext& ctx) {
  std::string level = VerdictLevelName(v.level);
  for (char& ch : level) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  std::string text = level;
  if (v.level == VerdictLevel::kFail) text += ": do not use this hand-eye";
  if (!v.reasons.empty()) {
    const std::string& first = v.reasons.front();
    const bool prefixed = first.rfind("fail: ", 0) == 0 || first.rfind("warn: ", 0) == 0;
    text += "\n" + (prefixed ? first.substr(6) : first);
  }
  if (v.reasons.size() > 1) text += " (+" + std::to_string(v.reasons.size() - 1) + " more)";
  const float pad = 4.0f;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float w = ImGui::GetContentRegionAvail().x;
  const ImVec2 size = ImGui::CalcTextSize(text.c_str(), nullptr, false, w - 2 * pad);
  ImGui::GetWindowDrawList()->AddRectFilled(
      p, ImVec2(p.x + w, p.y + size.y + 2 * pad),
      ImGui::ColorConvertFloat4ToU32(ToImColor(VerdictColor(v.level))), 3.0f);
  ImGui::SetCursorScreenPos(ImVec2(p.x + pad, p.y + pad));
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + w - 2 * pad);
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));
  ImGui::TextUnformatted(text.c_str());
  ImGui::PopStyleColor();
  ImGui::PopTextWrapPos();
  ImGui::SetCursorScreenPos(ImVec2(p.x, p.y + size.y + 2 * pad));
  ImGui::Dummy(ImVec2(w, 2.0f));
  if (ImGui::IsItemHovered() ||
      ImGui::IsMouseHoveringRect(p, ImVec2(p.x + w, p.y + size.y + 2 * pad))) {
    if (v.reasons.size() > 1) {
      ImGui::BeginTooltip();
      ImGui::PushTextWrapPos(ImGui::GetFontSize() * 40.0f);
      for (const std::string& r : v.reasons) ImGui::BulletText("%s", r.c_str());
      ImGui::PopTextWrapPos();
      ImGui::EndTooltip();
    }
  }
  ctx.layout->Rect("solve.verdict", {p.x, p.y, w, size.y + 2 * pad});
  ctx.layout->Value("solve.verdict", VerdictLevelName(v.level));
}
}  // namespace

void DrawSolvePanel(AppState& state, const PixelRect& rect, PanelContext& ctx) {
  BeginPanel("Solve", rect);
  ctx.layout->Window("panel.solve");
  if (state.result() != nullptr && state.solve_error().empty()) {
    VerdictBanner(state.result()->verdict, ctx);
  }
  Decisions d = state.decisions();
  const std::vector<MethodInfo>& methods = Methods();
  const MethodInfo* info = &InfoOf(d.method);
  ImGui::SetNextItemWidth(-70);
  if (ImGui::BeginCombo("method", info->label.c_str())) {
    for (const MethodInfo& m : methods) {
      if (ImGui::Selectable(m.label.c_str(), &m == info) && &m != info) {
        d.method = m.method;
        // Options the new method does not have are dropped, not kept hidden.
        if (!m.can_estimate_radius) d.estimate_radius = false;
        state.Commit(d);
      }
    }
    ImGui::EndCombo();
  }
  ctx.layout->Item("solve.method");
  // Disabled where the method cannot estimate R, unless it is ticked (a review.json of an
  // older version): then it stays clickable so it can be unticked.
  const bool radius_off = !info->can_estimate_radius && !d.estimate_radius;
  if (radius_off) ImGui::BeginDisabled();
  if (ImGui::Checkbox("estimate the sphere radius", &d.estimate_radius)) state.Commit(d);
  if (radius_off) ImGui::EndDisabled();
  if (!info->can_estimate_radius) {
    ImGui::SameLine();
    ImGui::TextDisabled("(not with %s)", info->name.c_str());
  }
  ctx.layout->Item("solve.estimate_radius");
  double mm = d.robot_accuracy_mm, deg = d.robot_accuracy_deg;
  ImGui::SetNextItemWidth(90);
  const bool mm_done =
      ImGui::InputDouble("##acc_mm", &mm, 0, 0, "%.4f", ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("solve.accuracy_mm");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  const bool deg_done = ImGui::InputDouble("robot mm, deg##acc_deg", &deg, 0, 0, "%.4f",
                                           ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("solve.accuracy_deg");
  if ((mm_done || deg_done) && mm > 0 && deg > 0) {
    d.robot_accuracy_mm = mm;
    d.robot_accuracy_deg = deg;
    state.Commit(d);
  }
  if (!info->uses_robot_accuracy) {
    ImGui::TextDisabled("(robot accuracy is not used by %s)", info->name.c_str());
  }
  // The operator's 1 sigma target (calibrate --target, review.json "target"): above it the
  // verdict fails. 0 and 0: none (then a 1 sigma above 1 mm / 0.2 deg warns).
  double target_mm = d.target_mm, target_deg = d.target_deg;
  ImGui::SetNextItemWidth(90);
  const bool target_mm_done = ImGui::InputDouble("##target_mm", &target_mm, 0, 0, "%.3f",
                                                 ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("solve.target_mm");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  const bool target_deg_done = ImGui::InputDouble("1σ target mm, deg##target_deg", &target_deg, 0,
                                                  0, "%.3f", ImGuiInputTextFlags_EnterReturnsTrue);
  ctx.layout->Item("solve.target_deg");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "The 1σ the tool frame must reach: above it the verdict fails.\n0 and 0: no target (a "
        "1σ above 1 mm / 0.2° is a warning).");
  }
  if ((target_mm_done || target_deg_done) && target_mm >= 0 && target_mm < 1000 &&
      target_deg >= 0 && target_deg < 90) {
    d.target_mm = target_mm;
    d.target_deg = target_deg;
    state.Commit(d);
  }
  // Robust loss of the refining methods (eiv, joint).
  if (info->default_loss) {
    int loss = 0;
    for (int i = 1; i < 4; ++i) loss = d.robust_loss == kLosses[i] ? i : loss;
    ImGui::SetNextItemWidth(150);
    if (ImGui::Combo("##loss", &loss, kLossLabels, 4)) {
      d.robust_loss = kLosses[loss];
      state.Commit(d);
    }
    ctx.layout->Item("solve.robust_loss");
    ImGui::SameLine();
    double scale = d.robust_scale_sigma > 0 ? d.robust_scale_sigma : info->default_loss_scale_sigma;
    ImGui::SetNextItemWidth(60);
    if (ImGui::InputDouble("robust loss, σ##scale", &scale, 0, 0, "%.1f",
                           ImGuiInputTextFlags_EnterReturnsTrue) &&
        scale > 0 && scale <= 100) {
      d.robust_scale_sigma = scale;
      state.Commit(d);
    }
    ctx.layout->Item("solve.robust_scale");
  }

  if (state.solving()) {
    ImGui::TextColored(ToImColor(okabe_ito::kBlue), "solving %s … %.1f s, %d iterations",
                       MethodName(d.method).c_str(), state.solving_seconds(),
                       state.solving_iterations());
    ImGui::SameLine();
    if (ImGui::SmallButton("cancel")) state.CancelSolve();
  }
  ImGui::Separator();
  const Session& s = state.session();
  const CalibrationResult* r = state.result();
  if (!state.solve_error().empty()) {
    Warning("calibration impossible: " + state.solve_error());
    if (state.last_good() != nullptr) {
      ImGui::TextDisabled("the views show the last valid solution");
    }
    ctx.layout->Value("solve.error", state.solve_error());
  }
  if (r == nullptr) {
    if (state.pinned_a() != nullptr) DrawCompareSection(state, ctx);  // A can still be cleared.
    ImGui::End();
    return;
  }
  ctx.layout->Value("solve.error", "");
  const double u = s.LengthToMm();
  const std::vector<double> values =
      ValuesFromPose(s.convention, r->solution.flange_from_sensor, u);
  const std::vector<std::string> names = PoseValueNames(s.convention);
  const std::vector<std::string> units = PoseValueUnits(s.convention, s.units);
  ImGui::Text("flange_from_sensor (%s), %s, %.1f ms", PoseConventionName(s.convention).c_str(),
              r->method.c_str(), state.last_solve_ms());
  if (!r->robust_loss.empty()) ImGui::TextDisabled("robust loss %s", r->robust_loss.c_str());
  ctx.layout->Value("solve.robust_loss", r->robust_loss);
  if (ImGui::BeginTable("he", 3, ImGuiTableFlags_SizingStretchProp)) {
    for (size_t k = 0; k < values.size(); ++k) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(names[k].c_str());
      ImGui::TableNextColumn();
      const int decimals = PoseValueDecimals(units[k]);
      ImGui::Text("%12.*f %s", decimals, values[k], units[k].c_str());
      ImGui::TableNextColumn();
      if (r->has_std && k < 3 && s.convention != PoseConvention::kMatrix) {
        ImGui::Text("± %.*f", decimals, r->std_translation_mm[k] / u);
      }
    }
    ImGui::EndTable();
  }
  ctx.layout->Value("solve.translation",
                    Format("%.6f %.6f %.6f", r->solution.flange_from_sensor.translation().x(),
                           r->solution.flange_from_sensor.translation().y(),
                           r->solution.flange_from_sensor.translation().z()));
  if (r->has_std) {
    // Issue 15 #5: a 1 sigma without the robot's error says so wherever it is shown.
    const std::string sigma =
        r->sigma_includes_robot ? "1σ" : "1σ, sensor noise only, not the robot's error";
    const std::string rotation =
        Format("rotation ± %.4f %.4f %.4f deg (%s, flange x y z)", r->std_rotation_deg[0],
               r->std_rotation_deg[1], r->std_rotation_deg[2], sigma.c_str());
    ImGui::TextWrapped("%s", rotation.c_str());
    ctx.layout->Value("solve.rotation_sigma", rotation);
    if (!r->sigma_includes_robot) {
      const char* note = "the ± above are the sensor noise only (eiv's include the robot's error)";
      ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
      ImGui::TextWrapped("%s", note);
      ImGui::PopStyleColor();
      ctx.layout->Value("solve.sigma_note", note);
    }
  } else {
    ImGui::TextDisabled("this method reports no uncertainty (eiv does)");
  }
  // Export next to the result it writes (the consistency lists below may scroll).
  DrawExportSection(state, *r, ctx);
  ImGui::Separator();
  DrawCompareSection(state, ctx);
  ImGui::Separator();
  // The radius r/R is taken against: the estimated one with its 1 sigma, else the certified.
  const std::string radius =
      r->std_radius_mm > 0
          ? Format("sphere R %.4f ± %.4f mm (estimated), %d used", r->solution.sphere_radius,
                   r->std_radius_mm, r->used)
          : Format("sphere R %.4f mm (certified), %d used", r->solution.sphere_radius, r->used);
  ImGui::TextUnformatted(radius.c_str());
  ctx.layout->Value("solve.radius", radius);
  ImGui::TextUnformatted("consistency (paper eq. 12-13, not accuracy):");
  // Summaries, not lists: translation groups, single-pose samples counted, the 3 worst pairs.
  std::map<std::string, bool> is_group;
  int singles = 0;
  for (const GroupStats& g : r->groups) {
    is_group[g.name] = g.used > 1;
    if (g.used > 1) {
      ImGui::BulletText("group %s: %d used, σ %.4f mm", g.name.c_str(), g.used, g.sigma);
    } else {
      ++singles;
    }
  }
  if (singles > 0) {
    ImGui::BulletText("%d single-pose sample%s (no σ)", singles, singles > 1 ? "s" : "");
  }
  std::vector<const BetweenGroups*> pairs;
  for (const BetweenGroups& b : r->between_groups) {
    if (is_group[b.a] && is_group[b.b]) pairs.push_back(&b);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const BetweenGroups* a, const BetweenGroups* b) {
    return a->delta_d > b->delta_d;
  });
  for (size_t k = 0; k < pairs.size() && k < 3; ++k) {
    ImGui::BulletText("ΔD %s–%s: %.4f mm", pairs[k]->a.c_str(), pairs[k]->b.c_str(),
                      pairs[k]->delta_d);
  }
  if (pairs.size() > 3) ImGui::TextDisabled("… %zu more group pairs, smaller", pairs.size() - 3);
  for (const std::string& w : r->warnings) Warning("⚠ " + w);

  ImGui::End();
}

}  // namespace spherecal
