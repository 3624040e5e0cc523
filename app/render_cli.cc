#include "app/render_cli.h"

#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include "app/cli_common.h"
#include "app/commands.h"
#include "app/gui_command.h"
#include "app/offscreen_window.h"
#include "app/paths.h"
#include "app/report_command.h"
#include "app/verify_command.h"
#include "views/verify_page.h"

namespace spherecal {

std::string RenderVerifyPng(const Session& session, const VerifyResult& result,
                            const std::string& reference) {
  std::string error, png;
  auto window = OffscreenWindow::Create(1600, 1000, &error);
  if (!window) throw std::runtime_error("cannot create the off-screen renderer: " + error);
  VerifyPageInput input;
  input.session = &session;
  input.result = &result;
  input.reference = reference;
  input.date = LocalDate();
  input.version = kVersion;
  const VerifyPage page = BuildVerifyPage(input, window->render_window());
  if (!window->RenderPng(&png, &error)) throw InputError("--report: " + error);
  return png;
}

int RunRenderCli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  FLAGS_minloglevel = google::GLOG_FATAL;  // As RunCli: one-line errors only.
  CLI::App app{"spherecal: hand-eye calibration of a line-laser scanner with a calibration sphere"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);
  LimitFlags limits;

  ReportCommandOptions report_options;
  CLI::App* report = app.add_subcommand("report", kReportHelp);
  AddReportOptions(report, &report_options);
  AddLimitOptions(report, &limits);

  GuiCommandOptions gui_options;
  CLI::App* gui = app.add_subcommand("gui", kGuiHelp);
  AddGuiOptions(gui, &gui_options);
  AddLimitOptions(gui, &limits);

  VerifyCommandOptions verify_options;
  CLI::App* verify = AddVerifySubcommand(&app, &verify_options, &limits);

  if (const std::optional<int> done = ParseCommandLine(app, argc, argv, out, err)) return *done;
  return RunGuarded(
      [&] {
        const SessionReadOptions read = ParseLimits(limits);
        if (report->parsed()) {
          report_options.read = read;
          CheckDistinctPaths(
              {{"--output", report_options.output},
               {"--outliers gallery",
                report_options.outliers > 0 ? GalleryPath(report_options.output) : std::string()}},
              {{"--result", report_options.result}});
          return RunReportCommand(report_options, out);
        }
        if (verify->parsed()) {
          verify_options.read = read;
          return RunVerifyCommand(verify_options, out, RenderVerifyPng);
        }
        gui_options.read = read;
        return RunGuiCommand(gui_options, out, err);
      },
      err);
}

}  // namespace spherecal
