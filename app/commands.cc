#include "app/commands.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include "app/calibrate_command.h"
#include "app/check_command.h"
#include "app/cli_common.h"
#include "app/import_command.h"
#include "app/plan_command.h"
#include "app/simulate_command.h"
#include "app/verify_command.h"

namespace spherecal {

int RunCli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  // Ceres logs through glog to stderr ("Linear solver failure ..." when a step fails, which the
  // solver recovers from): that would break the one-line error output. Its failures reach us
  // through its summary and become CalibrationErrors, so only fatal messages are kept.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"spherecal: hand-eye calibration of a line-laser scanner with a calibration sphere"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);
  LimitFlags limits;  // Shared by the commands that read: only one subcommand runs.

  std::string check_session;
  CLI::App* check = app.add_subcommand("check", "Validate a session folder and print a summary");
  check->add_option("SESSION", check_session, "Session folder")->required();
  AddLimitOptions(check, &limits);

  SimulateCommandOptions simulate_options;
  CLI::App* simulate = app.add_subcommand("simulate", "Write a simulated session with truth.json");
  AddSimulateOptions(simulate, &simulate_options);

  CalibrateCommandOptions calibrate_options;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Calibrate flange_from_sensor");
  AddCalibrateOptions(calibrate, &calibrate_options);
  AddLimitOptions(calibrate, &limits);

  // Listed for the help; main starts spherecal-render for them (render_cli.h).
  CLI::App* report = app.add_subcommand("report", kReportHelp)->allow_extras();
  CLI::App* gui = app.add_subcommand("gui", kGuiHelp)->allow_extras();

  ImportCommandOptions import_options;
  CLI::App* import =
      app.add_subcommand("import", "Build a session from a robot program and profile files");
  AddImportOptions(import, &import_options);
  AddLimitOptions(import, &limits);

  PlanCommandOptions plan_options;
  CLI::App* plan = app.add_subcommand(
      "plan", "Choose flange poses for an accurate calibration and write them as a robot program");
  AddPlanOptions(plan, &plan_options);

  VerifyCommandOptions verify_options;
  CLI::App* verify = AddVerifySubcommand(&app, &verify_options, &limits);

  if (const std::optional<int> done = ParseCommandLine(app, argc, argv, out, err)) return *done;
  return RunGuarded(
      [&] {
        // The limits first: nothing is read before they are known to be valid.
        const SessionReadOptions read = ParseLimits(limits);
        if (check->parsed()) return CheckCommand(check_session, read, out);
        if (simulate->parsed()) return RunSimulateCommand(simulate_options, out);
        if (calibrate->parsed()) {
          calibrate_options.read = read;
          return RunCalibrateCommand(calibrate_options, out, err);
        }
        if (report->parsed() || gui->parsed()) {
          throw std::logic_error("report and gui run in spherecal-render (StartRenderer)");
        }
        if (plan->parsed()) return RunPlanCommand(plan_options, out);
        if (verify->parsed()) {
          verify_options.read = read;
          return RunVerifyCommand(verify_options, out);
        }
        if (import->parsed()) {
          import_options.limits = read;
          return RunImportCommand(import_options, out);
        }
        return kExitOk;
      },
      err);
}

bool IsRenderCommand(std::string_view subcommand) {
  return subcommand == "report" || subcommand == "gui";
}

bool NeedsRenderer(int argc, char** argv) {
  if (argc < 2) return false;
  if (IsRenderCommand(argv[1])) return true;
  if (std::string_view(argv[1]) != "verify") return false;
  for (int i = 2; i < argc; ++i) {
    const std::string_view a(argv[i]);
    if (a == "--") break;
    if (a == "--report" || a.rfind("--report=", 0) == 0) return true;
  }
  return false;
}

int StartRenderer(int argc, char** argv, std::ostream& err) {
  (void)argc;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path renderer = self.parent_path() / "spherecal-render";
  if (!ec) ::execv(renderer.c_str(), argv);  // Returns only on failure.
  err << "spherecal: internal error: cannot start " << renderer.string() << " (which renders "
      << "the report and the window): " << (ec ? ec.message() : std::strerror(errno)) << "\n";
  return kExitInternal;
}

}  // namespace spherecal
