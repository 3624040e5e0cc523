// The Solve panel's export section (issue 19 #8): the folder (typed, Tab completing it, the
// matching sub-folders offered below it while it does not exist, and "create"), the exports of
// result.json, the OpenCV YAML, samples.csv and the report PNG (rendered off the UI thread, its
// progress shown), and the confirmation a result whose verdict is "fail" asks for.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app/gui/app_state.h"
#include "app/gui/export.h"
#include "app/gui/panels.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

// Sub-folders of what `typed` names the parent of, whose names start with its last part (all
// of them after a trailing '/'); hidden ones only when that part starts with '.'. Sorted, at
// most `limit`.
std::vector<std::string> FolderCompletions(const std::string& typed, size_t limit) {
  std::vector<std::string> out;
  if (typed.empty()) return out;
  const fs::path p(typed);
  const bool whole = typed.back() == '/';
  const fs::path dir = whole ? p : (p.has_parent_path() ? p.parent_path() : fs::path("."));
  const std::string stem = whole ? "" : p.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (!it->is_directory(e2)) continue;
    const std::string name = it->path().filename().string();
    if (name.rfind(stem, 0) != 0 || (name[0] == '.' && (stem.empty() || stem[0] != '.'))) continue;
    out.push_back((whole ? typed + name : (dir / name).string()));
    if (out.size() > 200) break;  // A huge folder: enough to choose from.
  }
  std::sort(out.begin(), out.end());
  if (out.size() > limit) out.resize(limit);
  return out;
}

// Tab: the one completion (with a '/'), or the longest prefix the completions share.
int CompleteFolder(ImGuiInputTextCallbackData* data) {
  if (data->EventFlag != ImGuiInputTextFlags_CallbackCompletion) return 0;
  const std::string typed(data->Buf, static_cast<size_t>(data->BufTextLen));
  const std::vector<std::string> all = FolderCompletions(typed, 64);
  if (all.empty()) return 0;
  std::string next = all.size() == 1 ? all[0] + "/" : all[0];
  for (const std::string& c : all) {
    size_t n = 0;
    while (n < next.size() && n < c.size() && next[n] == c[n]) ++n;
    next.resize(n);
  }
  if (next.size() > typed.size()) {
    data->DeleteChars(0, data->BufTextLen);
    data->InsertChars(0, next.c_str());
  }
  return 0;
}

// Whether `folder` is the session folder or inside it (spherecal never writes there).
bool InsideSession(const std::string& folder, const fs::path& session) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  const fs::path s = fs::weakly_canonical(session, ec);
  const auto m = std::mismatch(s.begin(), s.end(), f.begin(), f.end());
  return m.first == s.end();
}

}  // namespace

void DrawExportSection(AppState& state, const CalibrationResult& r, PanelContext& ctx) {
  ImGui::TextUnformatted("export to folder (Tab completes):");
  ImGui::SetNextItemWidth(-1);
  ImGui::InputText("##export_folder", &ctx.export_folder, ImGuiInputTextFlags_CallbackCompletion,
                   &CompleteFolder);
  ctx.layout->Item("solve.export_folder");
  ctx.layout->Value("solve.export_folder", ctx.export_folder);
  // A folder that does not exist is said before an export fails on it, with "create" and the
  // sub-folders that match what was typed (listed again only when the text changes).
  const std::string problem = ExportFolderProblem(ctx.export_folder);
  ctx.layout->Value("solve.export_folder_problem", problem);
  if (!problem.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(okabe_ito::kVermillion));
    ImGui::TextWrapped("%s", problem.c_str());
    ImGui::PopStyleColor();
    if (!ctx.export_folder.empty() && ImGui::Button("create")) {
      std::error_code ec;
      if (InsideSession(ctx.export_folder, state.session().folder)) {
        ctx.status = "not created: '" + ctx.export_folder +
                     "' is inside the session folder; spherecal never writes into its input";
      } else if (fs::create_directories(ctx.export_folder, ec), ec) {
        ctx.status = "cannot create folder '" + ctx.export_folder + "': " + ec.message();
      } else {
        ctx.status = "created folder '" + ctx.export_folder + "'";
        ctx.export_folder_used = true;
      }
    }
    ctx.layout->Item("solve.export_create");
    if (ctx.export_completion_for != ctx.export_folder) {
      ctx.export_completion_for = ctx.export_folder;
      ctx.export_completions = FolderCompletions(ctx.export_folder, 5);
    }
    for (size_t i = 0; i < ctx.export_completions.size(); ++i) {
      const std::string c = ctx.export_completions[i];
      if (ImGui::Selectable(("  " + c + "/").c_str())) ctx.export_folder = c;
      ctx.layout->Item("solve.export_completion." + std::to_string(i));
    }
  }
  const std::string base = ctx.export_folder + "/";
  auto said = [&ctx](const std::string& message) {
    ctx.status = message;
    if (message.rfind("wrote ", 0) == 0) ctx.export_folder_used = true;
  };
  const auto run_export = [&](const std::string& what) {
    if (what == "result.json" && ctx.export_result_json) {
      said(ctx.export_result_json(state, base + "result.json"));
    } else if (what == "OpenCV YAML" && ctx.export_opencv_yaml) {
      said(ctx.export_opencv_yaml(state, base + "hand_eye.yaml"));
    } else if (what == "samples.csv") {
      said(ExportSamplesCsv(state, base + "samples.csv"));
    } else if (what == "report PNG" && ctx.report != nullptr) {
      ctx.status = ctx.report->Start(state, base + "report.png");  // Said when it is done.
    } else if (what == "report PNG" && ctx.export_report_png) {
      said(ctx.export_report_png(state, base + "report.png", ctx.export_context));
    }
  };
  // A result whose verdict is "fail" is exported only when the operator confirms it (the
  // report PNG shows why; a result.json or YAML is what gets typed into the controller).
  const auto request_export = [&](const char* what) {
    if (r.verdict.level == VerdictLevel::kFail) {
      ctx.pending_export = what;
      ImGui::OpenPopup("export a failed result?");
    } else {
      run_export(what);
    }
  };
  // The next button on this line where it fits, else on the next.
  const auto same_line_if_fits = [](const char* label) {
    const ImGuiStyle& style = ImGui::GetStyle();
    const float needed = ImGui::CalcTextSize(label).x + 2.0f * style.FramePadding.x;
    ImGui::SameLine();
    if (ImGui::GetContentRegionAvail().x < needed) ImGui::NewLine();
  };
  if (ImGui::Button("result.json")) request_export("result.json");
  ctx.layout->Item("solve.export_json");
  same_line_if_fits("OpenCV YAML");
  if (ImGui::Button("OpenCV YAML")) request_export("OpenCV YAML");
  ctx.layout->Item("solve.export_yaml");
  same_line_if_fits("samples.csv");
  if (ImGui::Button("samples.csv")) request_export("samples.csv");
  ctx.layout->Item("solve.export_csv");
  same_line_if_fits("report PNG");
  const bool rendering = ctx.report != nullptr && ctx.report->running();
  if (rendering) ImGui::BeginDisabled();
  if (ImGui::Button("report PNG")) request_export("report PNG");
  if (rendering) ImGui::EndDisabled();
  ctx.layout->Item("solve.export_png");
  if (rendering) {
    // Its progress, by the time the last render took (about 1.2 s the first time): in steps
    // of a tenth of a second, so that the panel redraws ten times a second, not every frame.
    const double t = std::floor(ctx.report->seconds() * 10.0) / 10.0;
    const double expected = ctx.report->last_seconds() > 0 ? ctx.report->last_seconds() : 1.5;
    const float fraction = static_cast<float>(std::min(0.95, t / expected));
    ImGui::ProgressBar(fraction, ImVec2(-1, 0), Format("rendering report.png … %.1f s", t).c_str());
    ctx.layout->Item("solve.report_progress");
  }
  ctx.layout->Value("solve.report_progress", rendering ? "rendering" : "");
  if (ImGui::BeginPopupModal("export a failed result?", nullptr,
                             ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove)) {
    ImGui::PushStyleColor(ImGuiCol_Text, ToImColor(VerdictColor(VerdictLevel::kFail)));
    ImGui::TextUnformatted("The verdict is FAIL: do not type this hand-eye into the controller.");
    ImGui::PopStyleColor();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 40.0f);
    ImGui::TextUnformatted(r.verdict.Headline().c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::Button(("export the " + ctx.pending_export + " anyway").c_str())) {
      run_export(ctx.pending_export);
      ctx.pending_export.clear();
      ImGui::CloseCurrentPopup();
    }
    ctx.layout->Item("solve.confirm_export");
    ImGui::SameLine();
    if (ImGui::Button("cancel") || ImGui::IsKeyPressed(ImGuiKey_Escape)) {
      ctx.status = "not exported: the verdict is fail";
      ctx.pending_export.clear();
      ImGui::CloseCurrentPopup();
    }
    ctx.layout->Item("solve.cancel_export");
    ImGui::EndPopup();
  }
  ctx.layout->Value("solve.pending_export", ctx.pending_export);  // After the question's frame.
}

}  // namespace spherecal
