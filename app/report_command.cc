#include "app/report_command.h"

#include <ctime>
#include <filesystem>
#include <stdexcept>

#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <CLI/CLI.hpp>

#include "app/offscreen_window.h"
#include "app/paths.h"
#include "core/calibration.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/result_read.h"
#include "core/session_io.h"
#include "views/report_page.h"

namespace spherecal {
namespace fs = std::filesystem;

namespace {

// Below 640x360 the page's text no longer fits its panels.
constexpr int kMinWidth = 640;
constexpr int kMinHeight = 360;
constexpr int kMaxSide = 8192;
// At most 4096 x 4096 pixels in all: the page's renderers and Mesa's buffers take ~70 bytes a
// pixel (4096 x 4096: 1.1 GB peak; 8192 x 8192 was 3.9 GB), within 2 GB at the limit.
constexpr long kMaxPixels = 4096L * 4096L;

void ClearRenderers(vtkRenderWindow* window) {
  vtkRendererCollection* renderers = window->GetRenderers();
  while (renderers->GetNumberOfItems() > 0) {
    window->RemoveRenderer(vtkRenderer::SafeDownCast(renderers->GetItemAsObject(0)));
  }
}

}  // namespace

std::array<int, 2> ParseReportSize(const std::string& text) {
  const size_t x = text.find_first_of("xX");
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 5 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (x == std::string::npos || !digits(text.substr(0, x)) || !digits(text.substr(x + 1))) {
    throw InputError("--size: '" + text + "' is not WxH in pixels (e.g. 1920x1080)");
  }
  const int w = std::stoi(text.substr(0, x)), h = std::stoi(text.substr(x + 1));
  if (w < kMinWidth || h < kMinHeight || w > kMaxSide || h > kMaxSide) {
    throw InputError("--size: '" + text + "': expected " + std::to_string(kMinWidth) + "x" +
                     std::to_string(kMinHeight) + " to " + std::to_string(kMaxSide) + "x" +
                     std::to_string(kMaxSide) + " pixels");
  }
  if (static_cast<long>(w) * h > kMaxPixels) {
    throw InputError("--size: '" + text + "' is " +
                     std::to_string(static_cast<long>(w) * h / 1000000) +
                     " megapixels; at most 16.7 (4096x4096) are rendered (memory)");
  }
  return {w, h};
}

std::string GalleryPath(const std::string& output) {
  const fs::path p(output);
  return (p.parent_path() / (p.stem().string() + "-outliers" + p.extension().string())).string();
}

std::string LocalDate() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M", &tm);
  return buffer;
}

void AddReportOptions(CLI::App* report, ReportCommandOptions* o) {
  report->add_option("SESSION", o->session, "Session folder")->required();
  report->add_option("--result", o->result, "result.json to show (default: calibrate first)");
  report->add_flag("--force", o->force,
                   "Show a --result whose sample ids match the session's only in part");
  report->add_option("-o,--output", o->output, "PNG to write")->required();
  report->add_option("--size", o->size, "Page size WxH")->capture_default_str();
  report
      ->add_option("--outliers", o->outliers,
                   "Also write a gallery of the N worst samples beside the PNG (NAME-outliers.png)")
      ->capture_default_str();
  AddCalibrationOptions(report, &o->calibration);
}

int RunReportCommand(const ReportCommandOptions& o, std::ostream& out) {
  // Everything that can be checked before reading or computing anything.
  const std::array<int, 2> size = ParseReportSize(o.size);
  if (o.outliers < 0 || o.outliers > 100) {
    throw InputError("--outliers: expected 0 to 100, got " + std::to_string(o.outliers));
  }
  CheckCalibrationFlags(o.calibration);
  if (!o.result.empty() && !o.calibration.Empty()) {
    throw InputError(
        "--method, --window and the other calibration flags choose how to calibrate; with "
        "--result the file's calibration is shown");
  }
  const Session session = ReadSession(o.session, o.read);
  CheckOutputPath(o.output, o.session, "--output");
  const std::string gallery = GalleryPath(o.output);
  if (o.outliers > 0) CheckOutputPath(gallery, o.session, "--outliers");
  {
    std::error_code ec;
    const fs::path folder = fs::absolute(o.output, ec).parent_path();
    if (!fs::is_directory(folder, ec)) {
      throw InputError("--output: folder '" + folder.string() + "' does not exist");
    }
  }

  // The same code path and defaults as `calibrate`, or the file's calibration.
  const CalibrationResult result =
      o.result.empty()
          ? Calibrate(session, ApplyCalibrationFlags(o.calibration, session, CalibrationOptions()))
          : ReadResult(o.result, session, ArcFitOptions(), o.read, o.force);
  std::string error;
  auto window = OffscreenWindow::Create(size[0], size[1], &error);
  if (!window) throw std::runtime_error("cannot create the off-screen renderer: " + error);
  ReportInput input;
  input.session = &session;
  input.result = &result;
  input.date = LocalDate();
  input.source = o.result.empty() ? "calibrated for this report"
                                  : "shown from " + fs::path(o.result).filename().string();
  // Both images are rendered first and committed together: a failing gallery leaves the main
  // PNG untouched too.
  OutputSet outputs;
  std::string png;
  {
    const ReportPage page = BuildReportPage(input, window->render_window());
    if (!window->RenderPng(&png, &error)) throw InputError("--output: " + error);
    outputs.Add(o.output, std::move(png));
  }
  int used = 0, gallery_cells = 0;
  if (o.outliers > 0) {
    ClearRenderers(window->render_window());
    const GalleryPage page = BuildGalleryPage(input, o.outliers, window->render_window());
    if (!window->RenderPng(&png, &error)) throw InputError("--outliers: " + error);
    outputs.Add(gallery, std::move(png));
    for (const GalleryCell& c : page.cells)
      used += result.samples[c.sample].status == SampleStatus::kUsed;
    gallery_cells = static_cast<int>(page.cells.size());
  }
  outputs.Commit();
  out << "wrote " << o.output << " (" << size[0] << "x" << size[1] << ")\n";
  if (o.outliers > 0) {
    out << "wrote " << gallery << " (" << used << " used samples of largest ΔD, "
        << gallery_cells - used << " rejected)\n";
  }
  return 0;
}

}  // namespace spherecal
