// The spherecal executable: dispatches to the command functions of spherecal_cli; the
// commands that render run in spherecal-render beside it (render_cli.h).
#include <iostream>

#include "app/commands.h"

int main(int argc, char** argv) {
  if (spherecal::NeedsRenderer(argc, argv)) {
    return spherecal::StartRenderer(argc, argv, std::cerr);
  }
  return spherecal::RunCli(argc, argv, std::cout, std::cerr);
}
