// The commands that render (report, gui, verify --report), in the `spherecal-render` executable
// that `spherecal` starts for them (commands.h: StartRenderer): only they load VTK, GL, GLFW and
// ImGui, so check, simulate, calibrate and import start in a millisecond. Same flags, messages
// and exit statuses as every other command.
#pragma once

#include <ostream>
#include <string>

#include "core/session.h"
#include "core/verify.h"

namespace spherecal {

// The one-page PNG of `verify --report` (views/verify_page.h), 1600x1000, as PNG bytes.
std::string RenderVerifyPng(const Session& session, const VerifyResult& result,
                            const std::string& reference);

// Parses argv ("spherecal report ...", "spherecal gui ..." or "spherecal verify ... --report")
// and runs the command.
int RunRenderCli(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace spherecal
