// The commands that render (report, gui), in the `spherecal-render` executable that
// `spherecal` starts for them (commands.h: StartRenderer): only they load VTK, GL, GLFW and
// ImGui, so check, simulate, calibrate and import start in a millisecond. Same flags, messages
// and exit statuses as every other command.
#pragma once

#include <ostream>

namespace spherecal {

// Parses argv ("spherecal report ..." or "spherecal gui ...") and runs the command.
int RunRenderCli(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace spherecal
