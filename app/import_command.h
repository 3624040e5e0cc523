// `spherecal import --poses FILE --profiles FILES|DIR|GLOB --radius MM --out DIR [...]`: reads a
// robot program or pose table and the sensor's profile files (core/import.h), pairs them, prints
// the pairing, writes a session folder (atomically, validated with ReadSession before it is
// moved into place) and prints a summary. `--list` only prints the parsed poses (declaration
// and motion order), the profiles and the pairing, and writes nothing.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "core/session_io.h"

namespace CLI {
class App;
}

namespace spherecal {

struct ImportCommandOptions {
  std::string poses;                  // Pose file (required).
  std::vector<std::string> profiles;  // Profile files, folders or globs (required unless list).
  double radius_mm = 0.0;             // Certified sphere radius, mm (required unless list).
  std::string out;                    // Session folder to write (required unless list).
  std::string convention;             // Pose convention name; default: the file's.
  std::string units;                  // Pose units mm or m; default: the file's.
  std::string profile_units = "mm";   // Units of the profile files. Default mm.
  std::string profile_axes;           // Sensor axes "A,B" of the profiles; default detected.
  std::string profile_key;            // FileStorage node of the points; default found.
  std::string side;                   // "+" or "-": recorded for every sample. Default none.
  std::string pair_by = "order";      // "order" or "name". Default order.
  std::string name;                   // Session name. Default "imported from FILE".
  bool force = false;                 // Replace an existing session folder.
  bool list = false;                  // Print what would be imported; write nothing.
  // Read limits (README "Limits"): max_session_json_bytes for the pose file, the profile limits
  // for each profile file, max_samples for the number of poses and profiles, max_json_depth
  // for FileStorage nesting; the written session is validated with them.
  SessionReadOptions limits;
};

// Registers the import subcommand's options on `import`.
void AddImportOptions(CLI::App* import, ImportCommandOptions* options);

// Runs the import; throws InputError (exit 2, nothing written) on any problem with the inputs.
int RunImportCommand(const ImportCommandOptions& options, std::ostream& out);

}  // namespace spherecal
