// `spherecal simulate --out DIR [...]`: writes a simulated session (core/simulator.h) with its
// truth.json, for trying the tool and for the verdict's faults (--radius-error, --bump-mm, ...).
#pragma once

#include <ostream>
#include <string>

#include "core/simulator.h"

namespace CLI {
class App;
}

namespace spherecal {

struct SimulateCommandOptions {
  SimulatorOptions sim;                    // The cell. Defaults of SimulatorOptions.
  std::string out;                         // Session folder to write (required).
  std::string convention = "kuka_xyzabc";  // Pose convention of session.json.
  std::string profile_axes = "y,z";        // Sensor axes of the profile columns.
  bool force = false;                      // Replace an existing output folder.
};

// Registers the simulate subcommand's options on `simulate`.
void AddSimulateOptions(CLI::App* simulate, SimulateCommandOptions* options);

// Writes the session; throws InputError like the other commands.
int RunSimulateCommand(SimulateCommandOptions options, std::ostream& out);

}  // namespace spherecal
