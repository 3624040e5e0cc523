// The window's frame from its layers: the views' last images copied into their rectangles (the
// presenters: blits), the page background between them, ImGui's drawing on top with the
// panels' backgrounds cleared, and, for a framebuffer that keeps its pixels between frames,
// only the boxes where something changed (the damage), or the whole frame on FramePath::kPlain.
#pragma once

#include <vector>

#include "app/gui/cached_view.h"
#include "app/gui/imgui_draw.h"
#include "app/gui/pixel_rect.h"

struct ImDrawData;

namespace spherecal {

class GuiViews;

// Clears the bound framebuffer (`height` pixels high) to the page background, only inside
// `clip` when given.
void ClearToBackground(const std::vector<IntBox>* clip = nullptr, int height = 0);
// Copies `image` (a view's last image) into the bound framebuffer, scaled (linear) if its
// source and target sizes differ, inside the scissor box if the scissor test is on. False on a
// GL error or without an image.
bool BlitImage(const ViewImage& image);
// The page background, then each view's last image in `views`' order, inside `clip` when given,
// in the bound framebuffer `height` pixels high.
void PresentViews(const std::vector<CachedView*>& views, const std::vector<IntBox>* clip,
                  int height);

class FrameCompositor {
 public:
  // The panels drawn this frame, whose backgrounds DrawImGui clears (ClearWindowBackgrounds)
  // instead of ImGui drawing them, when clear_panels().
  void SetPanels(const std::vector<PixelRect>& rects) { panel_rects_ = rects; }
  // Default true; takes effect at the next frame (the panels' style is chosen in the UI step).
  void set_clear_panels(bool v) { clear_panels_ = v; }
  bool clear_panels() const { return clear_panels_; }

  // The frame's VTK layer into the bound framebuffer (width x height): `views`' images (null:
  // no session, the page background), after ImGui's frame `data` (null: no frame yet, the page
  // background, everything redrawn next). `views_rendered`: the views' scheduler stepped this
  // frame (its changed() boxes are damage). `retained`: the framebuffer keeps its pixels, so
  // only the damage is redrawn (on the views' plain path the whole frame if anything changed);
  // else everything.
  void ComposeViews(const ImDrawData* data, const GuiViews* views, bool views_rendered,
                    bool retained, int width, int height);
  // ImGui's layer over it: the background list, the panels' backgrounds, the windows; only
  // inside the damage when `retained`.
  void DrawImGui(ImDrawData* data, bool retained);
  // The boxes this frame redraws (after ComposeViews): empty when it looks as the last one.
  const std::vector<IntBox>& damage() const { return damage_; }
  // The next frame redraws everything (the framebuffer was recreated or lost its pixels).
  void Invalidate() { redraw_all_ = true; }

 private:
  ImGuiDamage imgui_damage_;
  std::vector<IntBox> damage_;
  // The panels' cleared rectangles this frame and in the last frame drawn.
  std::vector<PixelRect> panel_rects_, drawn_panel_rects_;
  bool redraw_all_ = true;
  bool clear_panels_ = true;
};

}  // namespace spherecal
