// Drawing ImGui's frame with less of llvmpipe's fragment work.
#pragma once

#include <vector>

#include "app/gui/gui_views.h"
#include "views/style.h"

struct ImDrawData;

namespace spherecal {

// Fills the rectangle of each ImGui window placed at (r.x, r.y) with size (r.w, r.h) (display
// coordinates, origin top left) in the bound framebuffer with `color`, by a scissored glClear:
// exactly the pixels ImGui's own background of that window would cover, given it no background
// of its own (ImGuiCol_WindowBg transparent: ImGui then draws none). With Mesa's llvmpipe a clear
// costs next to nothing while ImGui's filled rectangle is shaded and blended pixel by pixel: the
// panels' backgrounds are about two thirds of the pixels ImGui drew at 1600x1000, and clearing
// them took BM_GuiImGuiDraw from 9.3-9.9 to 7.2-7.7 ms. GL state is left as found.
void ClearWindowBackgrounds(const std::vector<PixelRect>& rects, const Rgb& color,
                            const ImDrawData& data);

}  // namespace spherecal
