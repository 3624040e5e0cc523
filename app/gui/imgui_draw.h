// Drawing ImGui's frame with less of llvmpipe's fragment work: the panels' backgrounds by
// scissored clears, and, for a framebuffer that keeps its pixels between frames, only what
// changed since the last frame.
#pragma once

#include <cstddef>
#include <vector>

#include <imgui.h>

#include "app/gui/gui_views.h"
#include "views/style.h"

namespace spherecal {

// Fills the rectangle of each ImGui window placed at (r.x, r.y) with size (r.w, r.h) (display
// coordinates, origin top left) in the bound framebuffer with `color`, by a scissored glClear:
// exactly the pixels ImGui's own background of that window would cover, given it no background
// of its own (ImGuiCol_WindowBg transparent: ImGui then draws none). With Mesa's llvmpipe a clear
// costs next to nothing while ImGui's filled rectangle is shaded and blended pixel by pixel: the
// panels' backgrounds are about two thirds of the pixels ImGui drew at 1600x1000, and clearing
// them took BM_GuiImGuiDraw from 9.3-9.9 to 7.2-7.7 ms. Only inside `clip` (framebuffer pixels,
// origin top left) when given. GL state is left as found.
void ClearWindowBackgrounds(const std::vector<PixelRect>& rects, const Rgb& color,
                            const ImDrawData& data, const std::vector<IntBox>* clip = nullptr);

// Where ImGui's frame may look different from the last frame given to Update(): ImGui redraws
// every widget every frame, and with llvmpipe its ~7 000 triangles cost ~6.5 ms a frame at
// 1600x1000 whether anything changed or not.
class ImGuiDamage {
 public:
  // Compares the draw lists of `data` with those of the last call, list by list in drawing
  // order, and returns boxes (framebuffer pixels, origin top left) that hold every pixel ImGui
  // draws differently. A list is a sequence of triangles, each drawn over the ones before it;
  // a pixel outside every triangle that differs (in its vertices, texture or scissor) between
  // the two sequences is drawn the same. So for a list that changed, the boxes are those of the
  // old and new triangles between the common start and the common end, taken run by run when
  // the two have as many triangles there (a number changed in a table redraws its cell, not the
  // table). A list that appeared or went: the box of its drawing. The whole display on the
  // first call, when the display's size changed, and for a list with a callback.
  std::vector<IntBox> Update(const ImDrawData& data);
  // The box of list `i` of the last Update()'s data (empty for a list that draws nothing).
  const IntBox& box(int i) const { return lists_[static_cast<size_t>(i)].box; }

  // A triangle as the backend draws it.
  struct Triangle {
    ImDrawVert v[3];
    ImVec4 clip;
    ImTextureID texture;
    bool operator==(const Triangle& o) const;
  };

 private:
  struct List {
    const ImDrawList* id = nullptr;
    std::vector<ImDrawVert> vtx;
    std::vector<ImDrawIdx> idx;
    std::vector<ImDrawCmd> cmd;
    std::vector<Triangle> triangles;  // Empty for a list with a callback.
    bool callback = false;
    IntBox box;
  };
  std::vector<List> lists_;
  int width_ = -1, height_ = -1;
};

// What a box of a retained frame costs beyond its pixels, in pixels: each box is a pass of the
// views' composition, the panels' clears and ImGui's commands, and a copy to the window.
constexpr long kDamageBoxSlack = 4000;

// Replaces boxes that are cheaper to draw as one by their union, until none are: two boxes
// become one when the union has at most `slack` pixels more than the two cover. Empty boxes are
// dropped; more than kMaxDamageBoxes become their union (merging is quadratic or worse).
constexpr size_t kMaxDamageBoxes = 64;
void MergeNearbyBoxes(std::vector<IntBox>* boxes, long slack = kDamageBoxSlack);

// Replaces `boxes` by boxes that cover the same pixels and do not overlap, so that a frame drawn
// box by box draws each pixel once (translucent text drawn twice would come out darker). Empty
// boxes are dropped.
void MakeDisjoint(std::vector<IntBox>* boxes);

// Draws lists [first, first + count) of `data` with ImGui's OpenGL 3 backend into the bound
// framebuffer: as ImGui_ImplOpenGL3_RenderDrawData does without `clip`; with it, each command
// once for each of its boxes (disjoint, see MakeDisjoint), scissored to exactly the pixels it
// covers without clipping inside the box, in one pass (each list uploaded once). `damage` gives the
// lists' boxes (lists outside a box are not drawn for it).
void RenderDrawLists(const ImDrawData& data, int first, int count,
                     const std::vector<IntBox>* clip = nullptr,
                     const ImGuiDamage* damage = nullptr);

}  // namespace spherecal
