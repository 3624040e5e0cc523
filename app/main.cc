// The spherecal executable: dispatches to the command functions of spherecal_app.
#include <iostream>

#include "app/commands.h"

int main(int argc, char** argv) { return spherecal::RunCli(argc, argv, std::cout, std::cerr); }
