// How the window's views reach the screen, chosen from the GL renderer the window runs on.
#pragma once

#include <string_view>

namespace spherecal {

enum class FramePath {
  // A software rasterizer (Mesa's llvmpipe, softpipe, swrast), where every pixel rendered costs
  // CPU time: at most one view renders a frame, the 3D view as a reduced-resolution draft while
  // it changes and its final image afterwards in strips, one a frame (ViewScheduler,
  // ProgressiveView3D).
  kProgressive,
  // A GPU: every view whose image is out of date renders whole, final, in the same frame (no
  // drafts, no strips), and a frame that changes anything is drawn whole (FrameCompositor).
  kPlain,
};

// The path for the GL renderer named `gl_renderer` (glGetString(GL_RENDERER), e.g. "llvmpipe
// (LLVM 15.0.6, 256 bits)"): kProgressive for llvmpipe, softpipe and swrast (any case) and for
// an empty or unknown name, kPlain for any other. `override_value` (the environment variable
// SPHERECAL_FRAME_PATH), when "plain" or "progressive", decides instead; null or anything else:
// no override.
FramePath ChooseFramePath(std::string_view gl_renderer, const char* override_value);

// ChooseFramePath for the context current now and the environment's SPHERECAL_FRAME_PATH.
FramePath CurrentFramePath();

const char* FramePathName(FramePath path);  // "progressive" or "plain".

}  // namespace spherecal
