// Samples panel: every sample in a sortable table; the checkbox rejects or restores it (one
// decision), clicking a row selects it everywhere.
#include <algorithm>
#include <string>

#include <imgui.h>

#include "app/gui/app_state.h"
#include "app/gui/panels.h"

namespace spherecal {

namespace {
enum Column {
  kId,
  kUse,
  kGroup,
  kRatio,
  kDeltaD,
  kRms,
  kSide,
  kInfluence,
  kStatus,
  kReason,
  kColumns
};
}

// Why the decisions leave a sample out (or "no result": they keep it, but nothing was solved).
static const char* DecidedReason(SampleStatus status) {
  switch (status) {
    case SampleStatus::kOperator:
      return "rejected by the operator";
    case SampleStatus::kOutsideWindow:
      return "outside the r/R window";
    case SampleStatus::kFitFailed:
      return "arc fit failed";
    default:
      return "no result";
  }
}

// The reason up to its first parenthesis or semicolon ("outlier: its sphere centre is 818 sigma
// from the solution …"), whole when it has none.
static std::string FirstClause(const std::string& reason) {
  const size_t cut = std::min(reason.find(" ("), reason.find("; "));
  return cut == std::string::npos ? reason : reason.substr(0, cut) + " …";
}

void DrawSamplesPanel(AppState& state, const PixelRect& rect, PanelContext& ctx) {
  BeginPanel("Samples", rect);
  ctx.layout->Window("panel.samples");
  const Session& session = state.session();
  const CalibrationResult* r = state.last_good();
  const bool stale = r != state.result() || state.solving();
  const int n = static_cast<int>(session.samples.size());
  if (r != nullptr && static_cast<int>(r->samples.size()) != n) r = nullptr;
  // After a failed solve the rows show what the decisions make of each sample (the numbers
  // are the last valid result's), never a stale "used".
  const bool failed = state.failed();
  const char* note = failed  ? "  (solve failed: statuses from the decisions)"
                     : stale ? "  (updating…)"
                             : "";
  // Wrapped: the note after a failed solve does not fit a narrow panel's line.
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("tick = used (untick rejects); click a row to select it%s", note);
  ImGui::PopStyleColor();
  ctx.layout->Value("samples.note", note);
  const ImGuiTableFlags flags = ImGuiTableFlags_Sortable | ImGuiTableFlags_RowBg |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_ScrollX |
                                ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingFixedFit |
                                ImGuiTableFlags_Resizable;
  if (!ImGui::BeginTable("samples", kColumns, flags, ImVec2(0, 0))) {
    ImGui::End();
    return;
  }
  // Id and tick stay in view when the reason (the widest column) scrolls into it.
  ImGui::TableSetupScrollFreeze(2, 1);
  ImGui::TableSetupColumn("id", ImGuiTableColumnFlags_DefaultSort, 0, kId);
  ImGui::TableSetupColumn("use", ImGuiTableColumnFlags_NoSort, 0, kUse);
  ImGui::TableSetupColumn("group", 0, 0, kGroup);
  ImGui::TableSetupColumn("r/R", 0, 0, kRatio);
  ImGui::TableSetupColumn("ΔD mm", ImGuiTableColumnFlags_PreferSortDescending, 0, kDeltaD);
  ImGui::TableSetupColumn("RMS mm", ImGuiTableColumnFlags_PreferSortDescending, 0, kRms);
  ImGui::TableSetupColumn("side", ImGuiTableColumnFlags_NoSort, 0, kSide);
  // How far leaving the sample out moves the hand-eye, in its 1 sigma (the verdict's check).
  ImGui::TableSetupColumn("influence σ", ImGuiTableColumnFlags_PreferSortDescending, 0, kInfluence);
  // Widths for the widest entries: the status and reason of a sample that is not yet rejected
  // when the table first lays itself out would otherwise be cut later.
  ImGui::TableSetupColumn("status", ImGuiTableColumnFlags_WidthFixed,
                          ImGui::GetTextLineHeight() + ImGui::CalcTextSize(" rejected").x + 8,
                          kStatus);
  // As wide as its widest entry (each the reason's first clause; the row's tooltip and the
  // Review panel give it whole), so that no reason is cut by its column.
  ImGui::TableSetupColumn("reason",
                          ImGuiTableColumnFlags_NoSort | ImGuiTableColumnFlags_WidthFixed |
                              ImGuiTableColumnFlags_NoResize,
                          0.0f, kReason);
  ImGui::TableHeadersRow();
  ctx.layout->Item("samples.header");

  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  if (ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs(); specs && specs->SpecsCount > 0) {
    const ImGuiTableColumnSortSpecs& c = specs->Specs[0];
    const bool asc = c.SortDirection == ImGuiSortDirection_Ascending;
    auto key = [&](int i) -> double {
      if (r == nullptr) return i;
      const SampleResult& s = r->samples[i];
      switch (c.ColumnUserID) {
        case kRatio:
          return s.arc.ok ? s.r_over_R : -1;
        case kDeltaD:
          return s.arc.ok ? s.delta_d : -1;
        case kRms:
          return s.arc.ok ? s.arc.rms : -1;
        case kInfluence:
          return s.status == SampleStatus::kUsed ? s.influence_sigma : -1;
        case kStatus:
          return static_cast<double>(s.status);
        default:
          return i;
      }
    };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      if (c.ColumnUserID == kId || c.ColumnUserID == kGroup) {
        const std::string& x =
            c.ColumnUserID == kId ? session.samples[a].id : (r ? r->samples[a].group : "");
        const std::string& y =
            c.ColumnUserID == kId ? session.samples[b].id : (r ? r->samples[b].group : "");
        return asc ? x < y : y < x;
      }
      return asc ? key(a) < key(b) : key(b) < key(a);
    });
  }
  const std::set<std::string>& rejected = state.decisions().operator_rejected;
  for (int i : order) {
    const Sample& sample = session.samples[i];
    ImGui::TableNextRow();
    ImGui::PushID(i);
    ImGui::TableNextColumn();
    const bool selected = state.selected == i;
    if (ImGui::Selectable(
            sample.id.c_str(), selected,
            ImGuiSelectableFlags_SpanAllColumns | ImGuiSelectableFlags_AllowItemOverlap)) {
      state.selected = i;
      ctx.frame_selection = true;
    }
    ctx.layout->Item("samples.row." + sample.id);
    // The whole row: its reason in full, however narrow the panel, and its diagnosis
    // (core/diagnosis.h; of the current result only) coloured as in the Review panel.
    if (r != nullptr && ImGui::IsItemHovered()) {
      const SampleDiagnosis d =
          r == state.result() ? CurrentDiagnosis(state, ctx, i) : SampleDiagnosis();
      if (!r->samples[i].reason.empty() || !d.text.empty()) {
        ImGui::BeginTooltip();
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 40.0f);
        if (!r->samples[i].reason.empty()) {
          ImGui::Text("%s: %s", sample.id.c_str(), r->samples[i].reason.c_str());
        }
        if (!d.text.empty()) {
          ImGui::PushStyleColor(ImGuiCol_Text,
                                ToImColor(d.problem ? okabe_ito::kVermillion : kMutedTextColor));
          ImGui::Text("%s%s", d.problem ? "⚠ diagnosis: " : "diagnosis: ", d.text.c_str());
          ImGui::PopStyleColor();
          ctx.layout->Item("samples.tooltip_diagnosis");
        }
        ImGui::PopTextWrapPos();
        ImGui::EndTooltip();
      }
      ctx.layout->Value("samples.tooltip_diagnosis", d.text);
    }
    ImGui::TableNextColumn();
    bool use = rejected.count(sample.id) == 0;
    // A sample the r/R window leaves out is not used, whatever its tick: the tick greys.
    const bool windowed = state.DecidedStatus(i) == SampleStatus::kOutsideWindow;
    if (windowed) ImGui::PushStyleVar(ImGuiStyleVar_Alpha, ImGui::GetStyle().Alpha * 0.45f);
    if (ImGui::Checkbox("##use", &use)) SetRejected(state, i, !use);
    if (windowed) ImGui::PopStyleVar();
    if (windowed && ImGui::IsItemHovered()) {
      ImGui::SetTooltip("outside the r/R window: not used (untick to reject it as well)");
    }
    ctx.layout->Item("samples.use." + sample.id);
    if (r == nullptr) {
      // No result at all (the first solve failed): what the decisions make of the sample.
      for (int c = kGroup; c < kStatus; ++c) ImGui::TableNextColumn();
      const SampleStatus status = state.DecidedStatus(i);
      ImGui::TableNextColumn();
      StatusDot(StatusColor(status));
      ImGui::TextUnformatted(status == SampleStatus::kUsed ? "—" : "rejected");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(DecidedReason(status));
      ctx.layout->Value("status." + sample.id,
                        status == SampleStatus::kUsed ? "no result" : SampleStatusName(status));
      ImGui::PopID();
      continue;
    }
    const SampleResult& s = r->samples[i];
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(s.group.c_str());
    ImGui::TableNextColumn();
    if (s.arc.ok) {
      ImGui::Text("%.3f", s.r_over_R);
      ctx.layout->Value("samples.ratio." + sample.id, Format("%.3f", s.r_over_R));
    }
    ImGui::TableNextColumn();
    if (s.arc.ok) ImGui::Text("%.4f", s.delta_d);
    ImGui::TableNextColumn();
    if (s.arc.ok) ImGui::Text("%.4f", s.arc.rms);
    ImGui::TableNextColumn();
    SideCombo(state, i, &s);
    ctx.layout->Item("samples.side." + sample.id);
    ImGui::TableNextColumn();
    if (s.status == SampleStatus::kUsed) {
      const bool high = s.influence_sigma > 2.0;  // The verdict warns above 2 sigma.
      if (high) ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
      if (s.influence_sigma >= 1e6) {
        ImGui::TextUnformatted("rests on it");  // Undetermined without this sample.
      } else {
        ImGui::Text("%.1f", s.influence_sigma);
      }
      if (high) ImGui::PopStyleColor();
    }
    ImGui::TableNextColumn();
    const SampleStatus status = failed ? state.DecidedStatus(i) : s.status;
    StatusDot(StatusColor(status));
    ImGui::TextUnformatted(status == SampleStatus::kUsed ? (failed ? "—" : "used") : "rejected");
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(failed ? DecidedReason(status) : FirstClause(s.reason).c_str());
    ctx.layout->Item("samples.reason." + sample.id);
    ctx.layout->Value("status." + sample.id, failed && status == SampleStatus::kUsed
                                                 ? "no result"
                                                 : SampleStatusName(status));
    ImGui::PopID();
  }
  ImGui::EndTable();
  ImGui::End();
}

}  // namespace spherecal
