#include "app/report_command.h"

#include <CLI/CLI.hpp>

#include "core/error.h"

namespace spherecal {

void AddReportOptions(CLI::App* report, ReportCommandOptions* o) {
  report->add_option("SESSION", o->session, "Session folder")->required();
  report->add_option("--result", o->result, "result.json to show (default: calibrate first)");
  report->add_option("-o,--output", o->output, "PNG to write")->required();
  report->add_option("--size", o->size, "Page size WxH")->capture_default_str();
  report->add_option("--outliers", o->outliers, "Also write a gallery of the N worst samples")
      ->capture_default_str();
  report->add_option("--method", o->method, "As calibrate --method")->capture_default_str();
  report->add_option("--window", o->window, "As calibrate --window")->capture_default_str();
}

int RunReportCommand(const ReportCommandOptions&, std::ostream&) {
  throw InputError("report: not built yet");
}

}  // namespace spherecal
