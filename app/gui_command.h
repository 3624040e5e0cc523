// `spherecal gui [SESSION]`: the operator's window (GLFW, GL 3.2 core, VTK views and ImGui
// panels). `spherecal gui SESSION --screenshot out.png [--size WxH] [--select ID]
// [--window LO,HI] [calibration flags]` renders one complete frame with no X server (EGL) and
// exits; it never writes review.json.
#pragma once

#include <ostream>
#include <string>

#include "app/calibration_flags.h"
#include "core/session_io.h"

namespace CLI {
class App;
}

namespace spherecal {

struct GuiCommandOptions {
  std::string session;             // Session folder; empty: the session panel asks for one.
  std::string screenshot;          // PNG to render headlessly instead of opening a window.
  std::string size = "1600x1000";  // Window / screenshot size WxH. Default 1600x1000.
  std::string select;              // Sample id to select at start. Default none.
  // Decisions to show instead of review.json's (screenshot only; never saved): calibrate's
  // flags but --max-iterations. Default none.
  CalibrationFlags calibration;
  std::string layout_json;     // Test mode: write the widgets' rectangles to this file.
  bool always_render = false;  // Test mode: render VTK every frame, no cached image.
  int frames = 0;              // Window: quit after this many frames (0: run until closed).
  // Measuring: append one line per frame to this file: "ms vtk" with the frame's time in ms and
  // what VTK did (blit, draft, final, charts, or a '+' of them). Default none.
  std::string frame_log;
  bool help = false;        // Start with the help overlay shown.
  bool cloud = false;       // Start with the base-frame cloud shown in the 3D view (C).
  SessionReadOptions read;  // Read limits (the --max-* flags). Defaults of the struct.
};

// Registers the gui subcommand's options on `gui`.
void AddGuiOptions(CLI::App* gui, GuiCommandOptions* options);

// Runs the window or the screenshot; throws InputError like the other commands.
int RunGuiCommand(const GuiCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace spherecal
