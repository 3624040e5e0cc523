// Headless rendering with DISPLAY unset: EGL context, FBO, VTK, PNG. The pixel checks catch the
// GLEW trap (app/glew_shim.cc): without the shim VTK's GL state cache is never initialised and
// translucency and wide lines come out wrong while nothing reports an error.
#include "app/offscreen_window.h"

#include <GL/glew.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>

namespace spherecal {
namespace {

namespace fs = std::filesystem;
using Rgb = std::array<int, 3>;

constexpr int kWidth = 320;  // Not square, so a swapped width and height shows.
constexpr int kHeight = 240;
constexpr double kHalfHeight = 2.0;  // World units from the centre to the top edge.
constexpr double kPixelsPerUnit = kHeight / (2 * kHalfHeight);

struct Image {
  int width = 0;
  int height = 0;
  int components = 0;
  std::vector<unsigned char> pixels;  // Rows bottom to top, as VTK stores them.

  Rgb At(int x, int y) const {
    const size_t i = (static_cast<size_t>(y) * width + x) * components;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
  // Pixel at world (wx, wy) in the parallel view set up by MakeRenderer.
  Rgb AtWorld(double wx, double wy) const {
    return At(width / 2 + static_cast<int>(wx * kPixelsPerUnit),
              height / 2 + static_cast<int>(wy * kPixelsPerUnit));
  }
};

Image ReadPng(const std::string& path) {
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

::testing::AssertionResult Near(const Rgb& actual, const Rgb& expected, int tolerance) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(actual[c] - expected[c]) > tolerance) {
      return ::testing::AssertionFailure()
             << "got (" << actual[0] << "," << actual[1] << "," << actual[2] << "), want ("
             << expected[0] << "," << expected[1] << "," << expected[2] << ") +-" << tolerance;
    }
  }
  return ::testing::AssertionSuccess();
}

// Black background, parallel projection looking down -z, a 4-units-high view.
vtkSmartPointer<vtkRenderer> MakeRenderer() {
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(0, 0, 0);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetPosition(0, 0, 10);
  camera->SetFocalPoint(0, 0, 0);
  camera->SetViewUp(0, 1, 0);
  camera->SetParallelScale(kHalfHeight);
  camera->SetClippingRange(1, 20);
  return renderer;
}

// Flat colour (ambient only) so that expected pixel values are exact.
void AddSphere(vtkRenderer* renderer, double z, double radius, const Rgb& rgb, double opacity) {
  vtkNew<vtkSphereSource> source;
  source->SetCenter(0, 0, z);
  source->SetRadius(radius);
  source->SetThetaResolution(64);
  source->SetPhiResolution(64);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  vtkProperty* p = actor->GetProperty();
  p->SetColor(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
  p->SetAmbient(1.0);
  p->SetDiffuse(0.0);
  p->SetSpecular(0.0);
  p->SetOpacity(opacity);
  renderer->AddActor(actor);
}

class OffscreenWindowTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Prove that no X server (or Wayland compositor) is involved.
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
  }

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("spherecal_offscreen_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<OffscreenWindow> MakeWindow(int width = kWidth, int height = kHeight) {
    std::string error;
    auto window = OffscreenWindow::Create(width, height, &error);
    EXPECT_NE(window, nullptr) << error;
    return window;
  }

  // Screenshot to dir_/name and read it back.
  Image Shoot(OffscreenWindow* window, const std::string& name) {
    std::string error;
    const std::string path = (dir_ / name).string();
    EXPECT_TRUE(window->Screenshot(path, &error)) << error;
    return ReadPng(path);
  }

  fs::path dir_;
};

TEST_F(OffscreenWindowTest, TranslucentInFrontBlendsOverOpaque) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  auto renderer = MakeRenderer();
  AddSphere(renderer, /*z=*/0.0, /*radius=*/1.0, {255, 0, 0}, /*opacity=*/1.0);
  AddSphere(renderer, /*z=*/2.0, /*radius=*/1.5, {0, 0, 255}, /*opacity=*/0.5);
  window->render_window()->AddRenderer(renderer);

  const Image image = Shoot(window.get(), "translucent_front.png");
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  ASSERT_EQ(image.components, 3);
  EXPECT_TRUE(Near(image.AtWorld(0, 0), {128, 0, 128}, 4)) << "blue over red at the centre";
  EXPECT_TRUE(Near(image.AtWorld(1.25, 0), {0, 0, 191}, 4)) << "two blue layers over background";
  EXPECT_TRUE(Near(image.AtWorld(0, -1.25), {0, 0, 191}, 4)) << "two blue layers over background";
  EXPECT_TRUE(Near(image.At(0, 0), {0, 0, 0}, 0)) << "background corner";
  EXPECT_TRUE(Near(image.At(kWidth - 1, kHeight - 1), {0, 0, 0}, 0)) << "background corner";

  // Keep one picture for a person to look at (/tmp/egl_test.png unless TEST_TMPDIR is set).
  std::string error;
  EXPECT_TRUE(window->Screenshot(::testing::TempDir() + "egl_test.png", &error)) << error;
}

TEST_F(OffscreenWindowTest, OpaqueInFrontHidesTranslucentBehind) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  auto renderer = MakeRenderer();
  AddSphere(renderer, /*z=*/2.0, /*radius=*/1.0, {255, 0, 0}, /*opacity=*/1.0);
  AddSphere(renderer, /*z=*/0.0, /*radius=*/1.5, {0, 0, 255}, /*opacity=*/0.5);
  window->render_window()->AddRenderer(renderer);

  const Image image = Shoot(window.get(), "opaque_front.png");
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  EXPECT_TRUE(Near(image.AtWorld(0, 0), {255, 0, 0}, 1)) << "nothing of the blue sphere behind";
  EXPECT_TRUE(Near(image.AtWorld(0.5, 0.5), {255, 0, 0}, 1)) << "nothing of the blue sphere";
  EXPECT_TRUE(Near(image.AtWorld(1.25, 0), {0, 0, 191}, 4)) << "two blue layers over background";
}

TEST_F(OffscreenWindowTest, ImageIsExactlyTheWindowSizeAndNotBlank) {
  constexpr int kW = 203, kH = 117;  // Odd sizes: no rounding to a multiple of 4 or 8.
  auto window = MakeWindow(kW, kH);
  ASSERT_NE(window, nullptr);
  auto renderer = MakeRenderer();
  AddSphere(renderer, 0.0, 1.0, {255, 0, 0}, 1.0);
  window->render_window()->AddRenderer(renderer);

  const Image image = Shoot(window.get(), "size.png");
  ASSERT_EQ(image.width, kW);
  ASSERT_EQ(image.height, kH);
  int lit = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) lit += image.At(x, y)[0] > 200;
  }
  // A disc of radius kH/4 pixels: pi/16 of kH^2.
  const double expected = 3.14159 * (kH / 4.0) * (kH / 4.0);
  EXPECT_NEAR(lit, expected, 0.1 * expected);
}

TEST_F(OffscreenWindowTest, WideLineIsAboutFourPixelsWide) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  auto renderer = MakeRenderer();
  vtkNew<vtkLineSource> line;
  line->SetPoint1(-1.5, 0, 0);
  line->SetPoint2(1.5, 0, 0);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(line->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1, 1, 1);
  actor->GetProperty()->LightingOff();
  actor->GetProperty()->SetLineWidth(4);
  renderer->AddActor(actor);
  window->render_window()->AddRenderer(renderer);

  const Image image = Shoot(window.get(), "line.png");
  ASSERT_EQ(image.width, kWidth);
  for (int x : {kWidth / 4, kWidth / 2, 3 * kWidth / 4}) {
    int covered = 0;
    for (int y = 0; y < kHeight; ++y) covered += image.At(x, y)[0] > 127;
    EXPECT_GE(covered, 3) << "column " << x;
    EXPECT_LE(covered, 5) << "column " << x;
  }
}

TEST_F(OffscreenWindowTest, RenderingTwiceGivesIdenticalPixels) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  auto renderer = MakeRenderer();
  AddSphere(renderer, 0.0, 1.0, {255, 0, 0}, 1.0);
  AddSphere(renderer, 2.0, 1.5, {0, 0, 255}, 0.5);
  window->render_window()->AddRenderer(renderer);

  const Image first = Shoot(window.get(), "first.png");
  ASSERT_TRUE(window->Render());
  const Image second = Shoot(window.get(), "second.png");
  ASSERT_EQ(first.width, kWidth);
  ASSERT_EQ(second.width, kWidth);
  EXPECT_TRUE(first.pixels == second.pixels);
}

TEST_F(OffscreenWindowTest, TwoWindowsLiveSideBySide) {
  // Each window has its own context; destroying one must not break the other (shared display).
  auto a = MakeWindow();
  auto b = MakeWindow(64, 48);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  auto renderer_a = MakeRenderer();
  AddSphere(renderer_a, 0.0, 1.0, {255, 0, 0}, 1.0);
  a->render_window()->AddRenderer(renderer_a);
  auto renderer_b = MakeRenderer();
  AddSphere(renderer_b, 0.0, 1.0, {0, 255, 0}, 1.0);
  b->render_window()->AddRenderer(renderer_b);
  EXPECT_TRUE(Near(Shoot(b.get(), "b.png").AtWorld(0, 0), {0, 255, 0}, 1));
  b.reset();
  EXPECT_TRUE(Near(Shoot(a.get(), "a.png").AtWorld(0, 0), {255, 0, 0}, 1));
}

TEST_F(OffscreenWindowTest, ScreenshotLeavesNoTemporaryFiles) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  window->render_window()->AddRenderer(MakeRenderer());
  std::string error;
  ASSERT_TRUE(window->Screenshot((dir_ / "shot.png").string(), &error)) << error;
  ASSERT_TRUE(window->Screenshot((dir_ / "shot.png").string(), &error)) << error;  // Overwrite.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    names.push_back(entry.path().filename());
  }
  EXPECT_EQ(names, std::vector<std::string>{"shot.png"});
}

TEST_F(OffscreenWindowTest, ScreenshotIntoMissingDirectoryFails) {
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  window->render_window()->AddRenderer(MakeRenderer());
  std::string error;
  const fs::path path = dir_ / "no_such_dir" / "shot.png";
  EXPECT_FALSE(window->Screenshot(path.string(), &error));
  EXPECT_NE(error.find("no_such_dir"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(path.parent_path()));
}

TEST_F(OffscreenWindowTest, SurfacelessAndDevicePlatformsGiveTheSamePixels) {
  // The device platform is what an NVIDIA machine uses; Mesa also offers a software device.
  std::vector<std::vector<unsigned char>> pictures;
  for (auto platform : {EglContext::Platform::kSurfaceless, EglContext::Platform::kDevice}) {
    std::string error;
    auto window = OffscreenWindow::Create(kWidth, kHeight, &error, platform);
    if (window == nullptr) GTEST_SKIP() << "platform unavailable here: " << error;
    auto renderer = MakeRenderer();
    AddSphere(renderer, 0.0, 1.0, {255, 0, 0}, 1.0);
    AddSphere(renderer, 2.0, 1.5, {0, 0, 255}, 0.5);
    window->render_window()->AddRenderer(renderer);
    const Image image = Shoot(window.get(), window->context().platform_name() + ".png");
    EXPECT_TRUE(Near(image.AtWorld(0, 0), {128, 0, 128}, 4)) << window->context().platform_name();
    pictures.push_back(image.pixels);
  }
  EXPECT_TRUE(pictures[0] == pictures[1]);
}

TEST_F(OffscreenWindowTest, GlewInitSucceedsWithoutX) {
  // With the context current, glewInit (the executable's shim, app/glew_shim.cc) must report
  // success although there is no GLX display: VTK stops its context set-up on any other result.
  auto window = MakeWindow();
  ASSERT_NE(window, nullptr);
  EXPECT_EQ(glewInit(), static_cast<GLenum>(GLEW_OK));
}

TEST_F(OffscreenWindowTest, InvalidSizeIsAnError) {
  std::string error;
  EXPECT_EQ(OffscreenWindow::Create(0, 100, &error), nullptr);
  EXPECT_FALSE(error.empty());
}

TEST_F(OffscreenWindowTest, FullHdCreateRenderAndScreenshotTiming) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
  };
  const auto t0 = Clock::now();
  auto window = MakeWindow(1920, 1080);
  ASSERT_NE(window, nullptr);
  const auto t1 = Clock::now();
  auto renderer = MakeRenderer();
  AddSphere(renderer, 0.0, 1.0, {255, 0, 0}, 1.0);
  AddSphere(renderer, 2.0, 1.5, {0, 0, 255}, 0.5);
  window->render_window()->AddRenderer(renderer);
  ASSERT_TRUE(window->Render());
  const auto t2 = Clock::now();
  std::string error;
  ASSERT_TRUE(window->Screenshot((dir_ / "full_hd.png").string(), &error)) << error;
  const auto t3 = Clock::now();
  ASSERT_TRUE(window->Render());
  const auto t4 = Clock::now();
  const Image image = ReadPng((dir_ / "full_hd.png").string());
  EXPECT_EQ(image.width, 1920);
  EXPECT_EQ(image.height, 1080);
  std::printf(
      "[ timing   ] 1920x1080 on %s: context+FBO %.0f ms, first render %.0f ms, "
      "render+PNG %.0f ms, total %.0f ms; later render %.0f ms\n",
      window->context().platform_name().c_str(), ms(t1 - t0), ms(t2 - t1), ms(t3 - t2), ms(t3 - t0),
      ms(t4 - t3));
}

}  // namespace
}  // namespace spherecal
