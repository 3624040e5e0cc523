// The base-frame cloud's toggle over the 3D view (CloudView; the C key does the same).
#include <imgui.h>

#include "app/gui/gui_views.h"
#include "app/gui/panels.h"

namespace spherecal {

void DrawCloudToggle(const PixelRect& view3d, PanelContext& ctx) {
  if (ctx.views == nullptr || view3d.w < 200 || view3d.h < 100) return;
  ImGui::SetNextWindowPos(ImVec2(view3d.x + view3d.w - 8, view3d.y + 8), ImGuiCond_Always,
                          ImVec2(1.0f, 0.0f));
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("##cloud_toggle", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                   ImGuiWindowFlags_NoNav);
  ctx.layout->Window("view3d.cloud_toggle");
  bool shown = ctx.views->cloud().shown();
  if (ImGui::Checkbox("base-frame cloud (C)", &shown)) ctx.views->cloud().SetShown(shown);
  ctx.layout->Item("view3d.cloud");
  ImGui::End();
}

}  // namespace spherecal
