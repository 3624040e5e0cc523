// `spherecal report` end to end with DISPLAY unset: calibration or result.json -> page -> PNG,
// checked on its pixels (size, not blank, the sphere where the camera says it is, the chart
// series in their colours), the gallery page, a reference image, and the input errors.
//
// The reference image tests/reference/report_480x270.png is rewritten by running this test with
// SPHERECAL_UPDATE_REFERENCE=1 (after looking at the new one).
#include "app/report_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "app/offscreen_window.h"
#include "app/render_cli.h"
#include "core/calibration.h"
#include "core/error.h"
#include "core/result_io.h"
#include "core/result_read.h"
#include "core/session_io.h"
#include "core/simulator.h"
#include "core/verify.h"
#include "views/report_page.h"
#include "views/style.h"
#include "views/test_util.h"
#include "views/verify_page.h"

namespace spherecal {
namespace {

namespace fs = std::filesystem;

struct Image {
  int width = 0, height = 0, components = 0;
  std::vector<unsigned char> pixels;  // Rows bottom to top (VTK's and OpenGL's order).

  std::array<int, 3> At(int x, int y) const {
    const size_t i = (static_cast<size_t>(y) * width + x) * components;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

Image ReadPng(const fs::path& path) {
  Image image;
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(path.c_str())) return image;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  int dims[3];
  data->GetDimensions(dims);
  image.width = dims[0];
  image.height = dims[1];
  image.components = data->GetNumberOfScalarComponents();
  const auto* p = static_cast<const unsigned char*>(data->GetScalarPointer());
  image.pixels.assign(p, p + static_cast<size_t>(image.width) * image.height * image.components);
  return image;
}

// Pixels of `image` inside the viewport of `renderer` within `tolerance` of `color` (each
// channel).
int CountColor(const Image& image, vtkRenderer* renderer, const Rgb& color, int tolerance) {
  double v[4];
  renderer->GetViewport(v);
  const auto want = ToBytes(color);
  int count = 0;
  for (int y = static_cast<int>(v[1] * image.height); y < static_cast<int>(v[3] * image.height);
       ++y) {
    for (int x = static_cast<int>(v[0] * image.width); x < static_cast<int>(v[2] * image.width);
         ++x) {
      const auto p = image.At(x, y);
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && std::abs(p[k] - want[k]) <= tolerance;
      count += near;
    }
  }
  return count;
}

class ReportCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    dir_ = new fs::path(fs::path(::testing::TempDir()) /
                        ("spherecal_report_test_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_ / "out");
    sim_ = new SimulatedSession(Simulate(SimulatorOptions()));
    WriteSession(sim_->session, *dir_ / "s1", true);
    // The same cell with one profile cut to 5 points: an arc fit that fails.
    SimulatedSession failed = *sim_;
    failed.session.samples[2].profile.resize(5);
    WriteSession(failed.session, *dir_ / "failed", true);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete sim_;
  }

  static ReportCommandOptions Options(const std::string& session, const std::string& output) {
    ReportCommandOptions o;
    o.session = (*dir_ / session).string();
    o.output = (*dir_ / "out" / output).string();
    return o;
  }

  static fs::path* dir_;
  static SimulatedSession* sim_;
};

fs::path* ReportCommandTest::dir_ = nullptr;
SimulatedSession* ReportCommandTest::sim_ = nullptr;

TEST_F(ReportCommandTest, WritesAPageOfTheRequestedSizeAndTheGallery) {
  ReportCommandOptions o = Options("s1", "report.png");
  o.size = "1280x720";
  o.outliers = 4;
  std::ostringstream out;
  ASSERT_EQ(RunReportCommand(o, out), 0);
  EXPECT_NE(out.str().find("wrote " + o.output + " (1280x720)"), std::string::npos) << out.str();
  const std::string gallery = (*dir_ / "out" / "report-outliers.png").string();
  EXPECT_NE(out.str().find("wrote " + gallery), std::string::npos) << out.str();

  const Image image = ReadPng(o.output);
  ASSERT_EQ(image.width, 1280);
  ASSERT_EQ(image.height, 720);
  // Not blank: mostly light (a printable page) but with a good share of drawn pixels.
  int drawn = 0, dark = 0;
  for (int y = 0; y < image.height; y += 2) {
    for (int x = 0; x < image.width; x += 2) {
      const auto p = image.At(x, y);
      drawn += p[0] < 235 || p[1] < 235 || p[2] < 235;
      dark += p[0] + p[1] + p[2] < 150;
    }
  }
  const int total = (image.width / 2) * (image.height / 2);
  EXPECT_GT(drawn, total / 10);
  EXPECT_LT(dark, total / 3) << "light background for printing";

  const Image g = ReadPng(gallery);
  EXPECT_EQ(g.width, 1280);
  EXPECT_EQ(g.height, 720);
}

// Renders the page of `result` into an off-screen window of w x h and writes it to `png`.
struct Rendered {
  std::unique_ptr<OffscreenWindow> window;
  std::unique_ptr<ReportPage> page;
  Image image;
};

Rendered Render(const Session& session, const CalibrationResult& result, int w, int h,
                const fs::path& png, const std::string& date = "2026-01-01 00:00") {
  Rendered r;
  std::string error;
  r.window = OffscreenWindow::Create(w, h, &error);
  EXPECT_NE(r.window, nullptr) << error;
  if (!r.window) return r;
  ReportInput input;
  input.session = &session;
  input.result = &result;
  input.date = date;
  input.source = "test";
  r.page = std::make_unique<ReportPage>(BuildReportPage(input, r.window->render_window()));
  EXPECT_TRUE(r.window->Screenshot(png.string(), &error)) << error;
  r.image = ReadPng(png);
  return r;
}

TEST_F(ReportCommandTest, SphereIsDrawnWhereTheCameraProjectsIt) {
  const CalibrationResult result = testing_util::TruthResult(*sim_);
  Rendered with = Render(sim_->session, result, 1280, 720, *dir_ / "out" / "with.png");
  ASSERT_NE(with.page, nullptr);
  with.page->scene.sphere->SetVisibility(false);
  std::string error;
  ASSERT_TRUE(with.window->Screenshot((*dir_ / "out" / "without.png").string(), &error)) << error;
  const Image without = ReadPng(*dir_ / "out" / "without.png");
  ASSERT_EQ(without.width, 1280);

  vtkRenderer* view = with.page->view3d;
  const Eigen::Vector3d c = result.solution.sphere_center;
  const double radius = result.solution.sphere_radius;
  auto pixel = [&](const Eigen::Vector3d& p) {
    view->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
    view->WorldToDisplay();
    double d[3];
    view->GetDisplayPoint(d);
    return std::array<int, 2>{static_cast<int>(std::lround(d[0])),
                              static_cast<int>(std::lround(d[1]))};
  };
  // Directions across the view (perpendicular to the line of sight).
  double dop[3], up[3];
  view->GetActiveCamera()->GetDirectionOfProjection(dop);
  view->GetActiveCamera()->GetViewUp(up);
  const Eigen::Vector3d f(dop[0], dop[1], dop[2]);
  const Eigen::Vector3d u = Eigen::Vector3d(up[0], up[1], up[2]).normalized();
  const Eigen::Vector3d r = f.cross(u).normalized();
  const auto centre = pixel(c);
  double v[4];
  view->GetViewport(v);
  EXPECT_GT(centre[0], v[0] * 1280 + 100);
  EXPECT_LT(centre[0], v[2] * 1280 - 100);
  EXPECT_GT(centre[1], v[1] * 720 + 60);
  EXPECT_LT(centre[1], v[3] * 720 - 60);
  // Inside the silhouette the sphere changes the picture, and its grey-blue shows; outside
  // (1.4 R from the centre) it changes nothing.
  double inside_change = 0, outside_change = 0;
  int bluish = 0, n = 0;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    const Eigen::Vector3d dir = std::cos(a) * r + std::sin(a) * u;
    for (auto [scale, sum] : {std::pair<double, double*>{0.55, &inside_change},
                              std::pair<double, double*>{1.4, &outside_change}}) {
      const auto p = pixel(c + scale * radius * dir);
      const auto a1 = with.image.At(p[0], p[1]);
      const auto a0 = without.At(p[0], p[1]);
      for (int ch = 0; ch < 3; ++ch) *sum += std::abs(a1[ch] - a0[ch]) / 72.0;
      if (scale < 1) {
        bluish += a1[2] >= a1[0];
        ++n;
      }
    }
  }
  EXPECT_GT(inside_change, 8.0) << "mean change per channel inside the sphere";
  EXPECT_LT(outside_change, 1.0) << "mean change per channel outside the sphere";
  EXPECT_GE(bluish, n * 3 / 4) << "the sphere is grey-blue";
}

TEST_F(ReportCommandTest, ChartSeriesAreDrawnInTheirColours) {
  CalibrationResult result =
      testing_util::TruthResult(*sim_, std::array<double, 2>{0.6, 0.92}, {"y03"});
  Rendered r = Render(sim_->session, result, 1280, 720, *dir_ / "out" / "charts.png");
  ASSERT_NE(r.page, nullptr);
  // The used samples' line and markers, the threshold, the rejected markers.
  EXPECT_GT(CountColor(r.image, r.page->delta_d_view, StatusColor(SampleStatus::kUsed), 40), 150);
  EXPECT_GT(CountColor(r.image, r.page->delta_d_view, okabe_ito::kVermillion, 40), 100);
  EXPECT_GT(
      CountColor(r.image, r.page->delta_d_view, StatusColor(SampleStatus::kOutsideWindow), 40), 40);
  EXPECT_GT(CountColor(r.image, r.page->delta_d_view, StatusColor(SampleStatus::kOperator), 40),
            10);
  EXPECT_GT(CountColor(r.image, r.page->ratio_view, StatusColor(SampleStatus::kUsed), 40), 100);
  // The window's shading (bluish green over white, 70/255).
  const double a = 70 / 255.0;
  const Rgb shade = {1 - a + a * okabe_ito::kBluishGreen[0], 1 - a + a * okabe_ito::kBluishGreen[1],
                     1 - a + a * okabe_ito::kBluishGreen[2]};
  EXPECT_GT(CountColor(r.image, r.page->ratio_view, shade, 6), 5000);
  EXPECT_EQ(CountColor(r.image, r.page->delta_d_view, shade, 3), 0);
}

// Issue 15: the verdict is the header's coloured word, and the panel's first heading.
TEST_F(ReportCommandTest, VerdictIsShownInItsColour) {
  CalibrationResult result = testing_util::TruthResult(*sim_, std::nullopt, {});
  result.verdict = Verdict();
  Rendered pass = Render(sim_->session, result, 1280, 720, *dir_ / "out" / "pass.png");
  ASSERT_NE(pass.page, nullptr);
  const Rgb green = VerdictColor(VerdictLevel::kPass), red = VerdictColor(VerdictLevel::kFail);
  EXPECT_GT(CountColor(pass.image, pass.page->title_bar, green, 30), 150);
  EXPECT_EQ(CountColor(pass.image, pass.page->title_bar, red, 30), 0);
  EXPECT_GT(CountColor(pass.image, pass.page->text_panel, green, 30), 80);
  result.verdict.Add(VerdictLevel::kFail, "the data give a sphere radius of 35.8 mm");
  Rendered fail = Render(sim_->session, result, 1280, 720, *dir_ / "out" / "fail.png");
  ASSERT_NE(fail.page, nullptr);
  EXPECT_GT(CountColor(fail.image, fail.page->title_bar, red, 30), 150);
  EXPECT_EQ(CountColor(fail.image, fail.page->title_bar, green, 30), 0);
  EXPECT_GT(CountColor(fail.image, fail.page->text_panel, red, 30), 200);
}

TEST_F(ReportCommandTest, RejectedAndFailedSamplesRender) {
  ReportCommandOptions o = Options("failed", "failed.png");
  o.size = "960x540";
  o.calibration.window = "paper";
  o.outliers = 3;
  std::ostringstream out;
  ASSERT_EQ(RunReportCommand(o, out), 0);
  EXPECT_EQ(ReadPng(o.output).width, 960);
  const Image g = ReadPng(*dir_ / "out" / "failed-outliers.png");
  EXPECT_EQ(g.width, 960);
  EXPECT_EQ(g.height, 540);
}

// `image` averaged over 2x2 blocks.
Image HalfSize(const Image& image) {
  Image half;
  half.width = image.width / 2;
  half.height = image.height / 2;
  half.components = 3;
  half.pixels.resize(static_cast<size_t>(half.width) * half.height * 3);
  for (int y = 0; y < half.height; ++y) {
    for (int x = 0; x < half.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int k = 0; k < 4; ++k) sum += image.At(2 * x + (k & 1), 2 * y + (k >> 1))[c];
        half.pixels[(static_cast<size_t>(y) * half.width + x) * 3 + c] =
            static_cast<unsigned char>((sum + 2) / 4);
      }
    }
  }
  return half;
}

void WritePng(const Image& image, const fs::path& path) {
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::copy(image.pixels.begin(), image.pixels.end(),
            static_cast<unsigned char*>(data->GetScalarPointer()));
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  writer->SetCompressionLevel(9);
  writer->Write();
}

// The whole page at 960x540 (fixed date, ground-truth result), halved to 480x270, against the
// stored reference: catches a page that renders but looks different (layout, colours, a missing
// view) while tolerating small rasterisation differences.
TEST_F(ReportCommandTest, MatchesTheReferenceImage) {
  const CalibrationResult result =
      testing_util::TruthResult(*sim_, std::array<double, 2>{0.6, 0.92}, {"z04"});
  const fs::path png = *dir_ / "out" / "reference_full.png";
  Rendered r = Render(sim_->session, result, 960, 540, png);
  ASSERT_EQ(r.image.width, 960);
  const Image half = HalfSize(r.image);
  const fs::path actual = *dir_ / "out" / "report_480x270.png";
  WritePng(half, actual);
  const char* source_dir = std::getenv("SPHERECAL_SOURCE_DIR");
  const fs::path reference = fs::path(source_dir ? source_dir : SPHERECAL_SOURCE_DIR) / "tests" /
                             "reference" / "report_480x270.png";
  const char* update = std::getenv("SPHERECAL_UPDATE_REFERENCE");
  if (update != nullptr && std::string(update) == "1") {
    fs::create_directories(reference.parent_path());
    fs::copy_file(actual, reference, fs::copy_options::overwrite_existing);
    GTEST_SKIP() << "wrote " << reference;
  }
  const Image ref = ReadPng(reference);
  ASSERT_EQ(ref.width, 480) << reference << " missing: run with SPHERECAL_UPDATE_REFERENCE=1";
  ASSERT_EQ(ref.height, 270);
  ASSERT_EQ(ref.components, 3);
  double sum = 0;
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    sum += std::abs(static_cast<int>(ref.pixels[i]) - static_cast<int>(half.pixels[i]));
  }
  const double mean = sum / ref.pixels.size();
  RecordProperty("mean_abs_diff", std::to_string(mean));
  EXPECT_LT(mean, 0.6) << "mean absolute difference per channel against " << reference
                       << "; this run's image is in " << ::testing::TempDir();
  if (mean >= 0.6)
    fs::copy_file(actual, fs::path(::testing::TempDir()) / "report_480x270_actual.png",
                  fs::copy_options::overwrite_existing);
}

TEST_F(ReportCommandTest, ShowsAResultJsonAsTheCalibrationLeftIt) {
  CalibrationOptions cal;
  cal.window = std::array<double, 2>{0.6, 0.92};
  cal.operator_rejected = {"x05"};
  const Session session = ReadSession(*dir_ / "failed");
  CalibrationResult calibrated;
  try {
    calibrated = Calibrate(session, cal);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "calibration unavailable: " << e.what();
  }
  const fs::path json = *dir_ / "out" / "result.json";
  std::ofstream(json) << ResultToJson(session, calibrated).dump(2);

  const CalibrationResult read = ReadResult(json, session);
  EXPECT_TRUE(
      read.solution.flange_from_sensor.isApprox(calibrated.solution.flange_from_sensor, 1e-12));
  EXPECT_LT((read.solution.sphere_center - calibrated.solution.sphere_center).norm(), 1e-9);
  EXPECT_EQ(read.used, calibrated.used);
  EXPECT_EQ(read.has_std, calibrated.has_std);
  ASSERT_EQ(read.samples.size(), calibrated.samples.size());
  for (size_t i = 0; i < read.samples.size(); ++i) {
    const SampleResult& a = read.samples[i];
    const SampleResult& b = calibrated.samples[i];
    EXPECT_EQ(a.status, b.status) << a.id;
    EXPECT_EQ(a.reason, b.reason) << a.id;
    EXPECT_EQ(a.group, b.group) << a.id;
    EXPECT_NEAR(a.delta_d, b.delta_d, 1e-6) << a.id;
    EXPECT_LT((a.center_base - b.center_base).norm(), 1e-6) << a.id;
  }
  ASSERT_EQ(read.groups.size(), calibrated.groups.size());
  for (size_t g = 0; g < read.groups.size(); ++g) {
    EXPECT_NEAR(read.groups[g].sigma, calibrated.groups[g].sigma, 1e-6);
  }

  ReportCommandOptions o = Options("failed", "from_result.png");
  o.size = "640x360";
  o.result = json.string();
  std::ostringstream out;
  ASSERT_EQ(RunReportCommand(o, out), 0);
  EXPECT_EQ(ReadPng(o.output).width, 640);
}

TEST_F(ReportCommandTest, BadResultJsonIsAnInputError) {
  const Session session = ReadSession(*dir_ / "s1");
  EXPECT_THROW(ResultFromJson(nlohmann::json::parse(R"({"format": "other"})"), session),
               InputError);
  const auto bad_matrix = nlohmann::json::parse(R"({"format": "spherecal-result/1",
      "hand_eye": {"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]},
      "sphere": {"center": [0,0,0], "radius": 10}, "samples": []})");
  try {
    ResultFromJson(bad_matrix, session, "r.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.json: hand_eye.matrix"), std::string::npos) << e.what();
  }
  const auto no_match = nlohmann::json::parse(R"({"format": "spherecal-result/1",
      "hand_eye": {"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
      "sphere": {"center": [0,0,0], "radius": 10},
      "samples": [{"id": "nope", "status": "used"}]})");
  EXPECT_THROW(ResultFromJson(no_match, session), InputError);
}

// Issue 20 #5, #7, #8: absurd values, numbers beyond a double, duplicate keys and another
// session's result are exit 2 naming the file, never a hang or an internal error; --force shows
// a partial match.
TEST_F(ReportCommandTest, HostileResultJsonIsRefusedAndNamed) {
  const Session session = ReadSession(*dir_ / "s1");
  const nlohmann::json good = ResultToJson(session, Calibrate(session, CalibrationOptions()));
  auto run = [&](const std::string& name, const std::string& text, bool force = false) {
    const fs::path path = *dir_ / "out" / name;
    std::ofstream(path) << text;
    ReportCommandOptions o = Options("s1", name + ".png");
    o.result = path.string();
    o.force = force;
    std::ostringstream out;
    try {
      return std::make_pair(RunReportCommand(o, out), std::string());
    } catch (const InputError& e) {
      return std::make_pair(2, std::string(e.what()));
    }
  };
  nlohmann::json far = good;
  far["hand_eye"]["matrix"][0][3] = 1e250;
  auto [rc, message] = run("far.json", far.dump());
  EXPECT_EQ(rc, 2);
  EXPECT_NE(message.find("far.json: hand_eye.matrix: translation out of range"), std::string::npos)
      << message;
  std::string huge = good.dump();
  huge.insert(huge.find('{') + 1, "\"x\": 1e400, ");
  std::tie(rc, message) = run("huge.json", huge);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(message.find("number 1e400 is out of range"), std::string::npos) << message;
  std::string twice = good.dump();
  twice.insert(twice.find('{') + 1, "\"format\": \"spherecal-result/1\", ");
  std::tie(rc, message) = run("twice.json", twice);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(message.find("given twice"), std::string::npos) << message;
  nlohmann::json other = good;
  other["samples"].erase(other["samples"].begin() + 1, other["samples"].end());
  std::tie(rc, message) = run("other.json", other.dump());
  EXPECT_EQ(rc, 2);
  EXPECT_NE(message.find("1 of 30 sample ids match"), std::string::npos) << message;
  EXPECT_NE(message.find("--force"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(*dir_ / "out" / "other.json.png"));
  std::tie(rc, message) = run("other.json", other.dump(), true);
  EXPECT_EQ(rc, 0) << message;
}

TEST_F(ReportCommandTest, InputErrors) {
  EXPECT_EQ(ParseReportSize("1920x1080"), (std::array<int, 2>{1920, 1080}));
  EXPECT_EQ(ParseReportSize("640X8192"), (std::array<int, 2>{640, 8192}));
  EXPECT_EQ(ParseReportSize("8192x360"), (std::array<int, 2>{8192, 360}));
  EXPECT_EQ(ParseReportSize("4096x4096"), (std::array<int, 2>{4096, 4096}));
  // Issue 20 #8: 8192x8192 took 3.9 GB.
  EXPECT_THROW(ParseReportSize("8192x8192"), InputError);
  EXPECT_THROW(ParseReportSize("4097x4096"), InputError);
  for (const char* bad :
       {"", "1920", "x1080", "1920x", "1920x1080x3", "-1920x1080", "1920x-5", "19.5x1080",
        "abcxdef", "100x100", "639x360", "640x359", "9000x1000", " 1920x1080"}) {
    EXPECT_THROW(ParseReportSize(bad), InputError) << "'" << bad << "'";
  }
  std::ostringstream out;
  ReportCommandOptions o = Options("s1", "x.png");
  o.size = "12x12";
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.outliers = -1;
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.calibration.window = "0.9";
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.calibration.method = "magic";
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  // Every calibrate flag reaches the report's calibration (calibration_flags.h).
  o = Options("s1", "x.png");
  o.calibration.reject = "no-such-sample";
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.calibration.method = "paper";
  o.calibration.estimate_radius = true;
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.result = "r.json";
  o.calibration.method = "paper";
  EXPECT_THROW(RunReportCommand(o, out), InputError) << "--method means nothing with --result";
  // Never into the session folder.
  o = Options("s1", "x.png");
  o.output = (*dir_ / "s1" / "report.png").string();
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  EXPECT_FALSE(fs::exists(*dir_ / "s1" / "report.png"));
  o = Options("s1", "x.png");
  o.output = (*dir_ / "s1" / "profiles" / ".." / "r.png").string();
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  o = Options("s1", "x.png");
  o.output = (*dir_ / "no such folder" / "r.png").string();
  EXPECT_THROW(RunReportCommand(o, out), InputError);
  EXPECT_EQ(GalleryPath("/a/b/report.png"), "/a/b/report-outliers.png");
  EXPECT_EQ(GalleryPath("report"), "report-outliers");
}

// verify --report: the level in its colour in the title bar, and the poses beyond 3 sigma as
// vermillion bars in the chart (a moved hand-eye), none for a still valid one.
TEST_F(ReportCommandTest, VerifyPageShowsTheLevelAndThePosesOffInColour) {
  const CalibrationResult cal = Calibrate(sim_->session, CalibrationOptions());
  const ReferenceHandEye ref =
      ReferenceFromJson(ResultToJson(sim_->session, cal), sim_->session, "old.json");
  SimulatorOptions o;
  o.preset = "verify";
  o.seed = 7;
  o.extra_orientations = 5;
  const SimulatedSession still = Simulate(o);
  o.move_mm = 0.5;
  o.move_deg = 0.1;
  const SimulatedSession moved = Simulate(o);
  int vermillion[2] = {0, 0}, level[2] = {0, 0};
  int k = 0;
  for (const SimulatedSession* s : {&still, &moved}) {
    const VerifyResult r = Verify(s->session, ref);
    ASSERT_EQ(r.level, k == 0 ? VerifyLevel::kStillValid : VerifyLevel::kMoved) << r.headline;
    const fs::path png = *dir_ / "out" / ("verify" + std::to_string(k) + ".png");
    std::ofstream(png, std::ios::binary) << RenderVerifyPng(s->session, r, "old.json (eiv)");
    const Image image = ReadPng(png);
    ASSERT_EQ(image.width, 1600);
    ASSERT_EQ(image.height, 1000);
    // The page's renderers, laid out again into a window of the same size, give the viewports.
    vtkNew<vtkRenderWindow> window;
    window->SetSize(1600, 1000);
    window->SetOffScreenRendering(1);
    VerifyPageInput input;
    input.session = &s->session;
    input.result = &r;
    const VerifyPage page = BuildVerifyPage(input, window);
    level[k] = CountColor(image, page.title_bar, VerifyLevelColor(r.level), 40);
    vermillion[k] = CountColor(image, page.chart_view, okabe_ito::kVermillion, 30);
    ++k;
  }
  EXPECT_GT(level[0], 200);         // "● STILL VALID" in the pass colour.
  EXPECT_GT(level[1], 200);         // "● MOVED" in the fail colour.
  EXPECT_LT(vermillion[0], 6000);   // Only the 3 sigma line and the legend.
  EXPECT_GT(vermillion[1], 40000);  // Bars beyond 3 sigma.
}

}  // namespace
}  // namespace spherecal
