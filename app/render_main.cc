// spherecal-render: `spherecal report` and `spherecal gui`, started by spherecal (main.cc).
#include <iostream>

#include "app/render_cli.h"

int main(int argc, char** argv) {
  return spherecal::RunRenderCli(argc, argv, std::cout, std::cerr);
}
