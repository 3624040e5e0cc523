// `spherecal verify SESSION (--result OLD.json | --tcp V1,...)`: is a hand-eye still right?
// A few poses measured now are checked against the reference (core/verify.h). Prints the
// verdict first ("verify: still valid: ..." / "moved by ...: recalibrate" / "inconclusive:
// ..."), then the estimated change and each pose; exit 0 when still valid, 4 otherwise, 2 on
// bad input, 3 when fewer than 3 poses have an arc. --json writes the outcome
// (spherecal-verify/1) atomically.
#pragma once

#include <functional>
#include <ostream>
#include <string>

#include "core/session_io.h"
#include "core/verify.h"

namespace CLI {
class App;
}

namespace spherecal {

struct VerifyCommandOptions {
  std::string session;         // Session folder of the check poses.
  std::string result;          // --result: the reference result.json.
  std::string tcp;             // --tcp: V1,...,Vn as the controller shows the tool frame.
  std::string convention;      // --convention of --tcp; empty: the session's.
  std::string units;           // --units of --tcp; empty: the session's.
  std::string tcp_std;         // --tcp-std MM,DEG; empty: exact.
  std::string robot_accuracy;  // --robot-accuracy MM,DEG; empty: 0.05,0.01.
  bool sphere_moved = false;   // --sphere-moved.
  std::string reject;          // --reject ID,ID.
  std::string sides;           // --side ID=+,ID=-.
  std::string json;            // --json FILE.
  std::string report;          // --report FILE.png (rendered by spherecal-render).
  SessionReadOptions read;     // Read limits (set by the caller from the --max-* flags).
};

struct LimitFlags;

// Adds the `verify` subcommand to `app` with its flags and the read limits' (spherecal and
// spherecal-render register it the same way); returns it.
CLI::App* AddVerifySubcommand(CLI::App* app, VerifyCommandOptions* o, LimitFlags* limits);

// The one-page PNG of a check (app/render_cli.cc gives it; spherecal_cli renders nothing):
// PNG bytes from the session, the result and the reference's name.
using VerifyPngRenderer =
    std::function<std::string(const Session&, const VerifyResult&, const std::string&)>;

// Runs the check; --json and --report are written together (all or none). Without `render`,
// --report is an internal error (main starts spherecal-render for it).
int RunVerifyCommand(const VerifyCommandOptions& o, std::ostream& out,
                     const VerifyPngRenderer& render = nullptr);

}  // namespace spherecal
