#include "app/gui/compositor.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>

#include <imgui.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLRenderWindow.h>

#include "app/gui/gui_views.h"
#include "views/style.h"

namespace spherecal {

void ClearToBackground(const std::vector<IntBox>* clip, int height) {
  glClearColor(static_cast<float>(kPageBackground[0]), static_cast<float>(kPageBackground[1]),
               static_cast<float>(kPageBackground[2]), 1.0f);
  ForEachScissor(clip, height, [] { glClear(GL_COLOR_BUFFER_BIT); });
}

bool BlitImage(const ViewImage& im) {
  auto* gl = vtkOpenGLRenderWindow::SafeDownCast(im.window);
  vtkOpenGLFramebufferObject* fbo = gl != nullptr ? gl->GetDisplayFramebuffer() : nullptr;
  if (fbo == nullptr || fbo->GetFBOIndex() == 0) return false;
  while (glGetError() != GL_NO_ERROR) {
  }
  GLint read = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo->GetFBOIndex());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  const GlRect& s = im.source;
  const GlRect& d = im.target;
  const bool scaled = s.w != d.w || s.h != d.h;
  glBlitFramebuffer(s.x, s.y, s.x + s.w, s.y + s.h, d.x, d.y, d.x + d.w, d.y + d.h,
                    GL_COLOR_BUFFER_BIT, scaled ? GL_LINEAR : GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read));
  return glGetError() == GL_NO_ERROR;
}

void PresentViews(const std::vector<CachedView*>& views, const std::vector<IntBox>* clip,
                  int height) {
  // The background, for any gap between the views (the panels cover the rest, and with
  // llvmpipe every copied pixel costs), then each view's last image.
  ClearToBackground(clip, height);
  ForEachScissor(clip, height, [&views] {
    for (const CachedView* v : views) {
      const ViewImage im = v->image();
      if (im.window != nullptr) BlitImage(im);
    }
  });
}

void FrameCompositor::ComposeViews(const ImDrawData* data, const GuiViews* views,
                                   bool views_rendered, bool retained, int width, int height) {
  const IntBox window = {0, 0, width, height};
  if (data == nullptr) {
    ClearToBackground();
    redraw_all_ = true;
    damage_ = {window};
    return;
  }
  if (!retained) {
    damage_ = {window};
    if (views != nullptr) {
      views->Compose();
    } else {
      ClearToBackground();  // No session yet: the open panel over the page.
    }
    return;
  }
  damage_ = imgui_damage_.Update(*data);
  if (redraw_all_ || panel_rects_ != drawn_panel_rects_) {
    damage_ = {window};
  } else if (views != nullptr && views_rendered) {
    damage_.insert(damage_.end(), views->changed().begin(), views->changed().end());
  }
  // Within the window: a box beyond it (a modal's dimmed background is drawn a pixel past the
  // display) made glXCopySubBufferMESA fail with BadValue, and an X error ends the process.
  for (IntBox& b : damage_) b = b.Intersect(window);
  damage_.erase(
      std::remove_if(damage_.begin(), damage_.end(), [](const IntBox& b) { return b.empty(); }),
      damage_.end());
  // A GPU draws a whole frame for less than sorting out its boxes costs: all of it, if any.
  if (views != nullptr && views->frame_path() == FramePath::kPlain && !damage_.empty()) {
    damage_ = {window};
  }
  // Few boxes (each costs a pass and a copy), then none overlapping.
  MergeNearbyBoxes(&damage_);
  MakeDisjoint(&damage_);
  redraw_all_ = false;
  drawn_panel_rects_ = panel_rects_;
  if (damage_.empty()) return;
  if (views != nullptr) {
    views->Compose(&damage_);
  } else {
    ClearToBackground(&damage_, height);
  }
}

void FrameCompositor::DrawImGui(ImDrawData* data, bool retained) {
  if (data == nullptr) return;
  if (retained && damage_.empty()) return;
  const std::vector<IntBox>* clip = retained ? &damage_ : nullptr;
  const ImGuiDamage* boxes = retained ? &imgui_damage_ : nullptr;
  // ImGui's background list (the views' captions and overlays) is below every window: drawn
  // first, then the panels' backgrounds (empty unless cleared), then the windows.
  const int below =
      data->CmdListsCount > 0 && data->CmdLists[0] == ImGui::GetBackgroundDrawList() ? 1 : 0;
  RenderDrawLists(*data, 0, below, clip, boxes);
  ClearWindowBackgrounds(panel_rects_, kPanelBackground, *data, clip);
  RenderDrawLists(*data, below, data->CmdListsCount - below, clip, boxes);
}

}  // namespace spherecal
