#include "app/gui/frame_path.h"

#include <GL/gl.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>

namespace spherecal {

FramePath ChooseFramePath(std::string_view gl_renderer, const char* override_value) {
  if (override_value != nullptr) {
    const std::string_view o(override_value);
    if (o == "plain") return FramePath::kPlain;
    if (o == "progressive") return FramePath::kProgressive;
  }
  std::string name(gl_renderer);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name.empty()) return FramePath::kProgressive;  // No context: the safe way.
  for (const char* software : {"llvmpipe", "softpipe", "swrast"}) {
    if (name.find(software) != std::string::npos) return FramePath::kProgressive;
  }
  return FramePath::kPlain;
}

FramePath CurrentFramePath() {
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return ChooseFramePath(name != nullptr ? name : "", std::getenv("SPHERECAL_FRAME_PATH"));
}

const char* FramePathName(FramePath path) {
  return path == FramePath::kPlain ? "plain" : "progressive";
}

}  // namespace spherecal
