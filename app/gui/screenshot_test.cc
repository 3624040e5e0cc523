// `spherecal gui SESSION --screenshot` with DISPLAY unset: one complete frame of the window
// through EGL, checked on its pixels at the places the layout file names (ImGui panels in their
// background colour, a 3D view that is not blank, charts drawn), and nothing written into the
// session.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/render_cli.h"
#include "core/calibration.h"
#include "core/session_io.h"
#include "core/simulator.h"
#include "views/style.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;  // Top row first.
  std::array<int, 3> At(int x, int y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * w + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Image ReadPng(const fs::path& path) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  int dims[3];
  data->GetDimensions(dims);
  Image img;
  img.w = dims[0];
  img.h = dims[1];
  img.rgb.resize(3 * static_cast<size_t>(img.w) * img.h);
  const int comps = data->GetNumberOfScalarComponents();
  for (int y = 0; y < img.h; ++y) {
    for (int x = 0; x < img.w; ++x) {
      const auto* p = static_cast<unsigned char*>(data->GetScalarPointer(x, img.h - 1 - y, 0));
      for (int c = 0; c < 3; ++c)
        img.rgb[3 * (static_cast<size_t>(y) * img.w + x) + c] = p[c % comps];
    }
  }
  return img;
}

struct RectStats {
  double fraction_of_color = 0;  // Pixels within 3 of `color`.
  double fraction_not_white = 0;
  size_t distinct = 0;
};

RectStats Stats(const Image& img, const nlohmann::json& r, const std::array<int, 3>& color) {
  RectStats s;
  const int x0 = static_cast<int>(r["x"].get<double>()),
            y0 = static_cast<int>(r["y"].get<double>());
  const int x1 = std::min(img.w, x0 + static_cast<int>(r["w"].get<double>()));
  const int y1 = std::min(img.h, y0 + static_cast<int>(r["h"].get<double>()));
  std::set<int> colors;
  size_t n = 0, match = 0, not_white = 0;
  for (int y = std::max(0, y0); y < y1; ++y) {
    for (int x = std::max(0, x0); x < x1; ++x) {
      const auto p = img.At(x, y);
      ++n;
      match += std::abs(p[0] - color[0]) <= 3 && std::abs(p[1] - color[1]) <= 3 &&
               std::abs(p[2] - color[2]) <= 3;
      not_white += p[0] < 245 || p[1] < 245 || p[2] < 245;
      colors.insert((p[0] << 16) | (p[1] << 8) | p[2]);
    }
  }
  s.fraction_of_color = n ? static_cast<double>(match) / n : 0;
  s.fraction_not_white = n ? static_cast<double>(not_white) / n : 0;
  s.distinct = colors.size();
  return s;
}

int RunSpherecal(std::vector<std::string> args, std::string* out_text = nullptr) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  const int rc = RunRenderCli(static_cast<int>(argv.size()), argv.data(), out, err);
  if (out_text) *out_text = out.str() + err.str();
  return rc;
}

class GuiScreenshotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    dir_ = fs::temp_directory_path() / ("spherecal_gui_shot_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    SimulatorOptions sim;
    sim.seed = 3;
    WriteSession(Simulate(sim).session, dir_ / "session", false);
  }
  void TearDown() override {
    if (!getenv("KEEP")) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(GuiScreenshotTest, RendersACompleteFrameWithoutDisplay) {
  const fs::path png = dir_ / "gui.png", layout = dir_ / "layout.json";
  std::string text;
  ASSERT_EQ(RunSpherecal({"spherecal", "gui", (dir_ / "session").string(), "--screenshot",
                          png.string(), "--size", "1280x800", "--select", "x04", "--window",
                          "0.6,0.92", "--layout-json", layout.string()},
                         &text),
            0)
      << text;
  const Image img = ReadPng(png);
  ASSERT_EQ(img.w, 1280);
  ASSERT_EQ(img.h, 800);
  std::ifstream in(layout);
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& w = j["widgets"];
  const auto bg = ToBytes(kPanelBackground);
  const std::array<int, 3> panel_bg = {bg[0], bg[1], bg[2]};
  for (const char* panel :
       {"panel.session", "panel.window", "panel.solve", "panel.samples", "panel.review"}) {
    ASSERT_TRUE(w.contains(panel)) << panel;
    EXPECT_GT(Stats(img, w[panel], panel_bg).fraction_of_color, 0.3) << panel;
  }
  const RectStats view = Stats(img, w["view.3d"], panel_bg);
  EXPECT_GT(view.fraction_not_white, 0.05) << "3D view blank";
  EXPECT_GT(view.distinct, 200u) << "3D view has too few colours to be a shaded scene";
  for (const char* chart : {"view.delta_d", "view.ratio", "view.profile"}) {
    EXPECT_GT(Stats(img, w[chart], panel_bg).fraction_not_white, 0.01) << chart;
  }
  EXPECT_EQ(j["values"]["selected"], "x04");
  EXPECT_EQ(j["values"]["review.selected"], "x04");
  // Issue 19 #9: framed in 3D, as N frames a sample in the window.
  EXPECT_EQ(j["values"]["view3d.framed"], "x04");
  EXPECT_GT(std::stoi(j["values"]["window.outside"].get<std::string>()), 0);
  EXPECT_FALSE(fs::exists(dir_ / "session" / "review.json")) << "a screenshot decides nothing";
}

// Issue 15: the verdict is a band in its colour above the Solve panel's options; a failed
// result does not look like a good one.
TEST_F(GuiScreenshotTest, VerdictBannerIsInTheVerdictsColour) {
  SimulatorOptions sim;
  sim.seed = 3;
  sim.radius_error = 0.03;  // A certified radius 3% off: the verdict fails.
  WriteSession(Simulate(sim).session, dir_ / "radius-off", false);
  for (const auto& [session, level] :
       {std::pair<std::string, VerdictLevel>{"session", VerdictLevel::kPass},
        {"radius-off", VerdictLevel::kFail}}) {
    const fs::path png = dir_ / (session + ".png"), layout = dir_ / (session + ".json");
    std::string text;
    ASSERT_EQ(RunSpherecal({"spherecal", "gui", (dir_ / session).string(), "--screenshot",
                            png.string(), "--size", "1280x800", "--layout-json", layout.string()},
                           &text),
              0)
        << text;
    std::ifstream in(layout);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["values"]["solve.verdict"], VerdictLevelName(level)) << session;
    ASSERT_TRUE(j["widgets"].contains("solve.verdict")) << session;
    const auto c = ToBytes(VerdictColor(level));
    const Image img = ReadPng(png);
    EXPECT_GT(Stats(img, j["widgets"]["solve.verdict"], {c[0], c[1], c[2]}).fraction_of_color, 0.5)
        << session;
  }
}

// Issue 19 #3: after a solve that cannot succeed (the paper method with a window that leaves
// one sample) the panels show the decisions as they are, not the last result's: the window's
// count of samples outside it, each sample's status, and a note that there is no result.
TEST_F(GuiScreenshotTest, AFailedSolveShowsTheDecisionsNotAStaleResult) {
  const fs::path png = dir_ / "failed.png", layout = dir_ / "failed.json";
  std::string text;
  ASSERT_EQ(RunSpherecal({"spherecal", "gui", (dir_ / "session").string(), "--screenshot",
                          png.string(), "--size", "1600x1000", "--method", "paper", "--window",
                          "0.30,0.305", "--layout-json", layout.string()},
                         &text),
            0)
      << text;
  std::ifstream in(layout);
  const nlohmann::json v = nlohmann::json::parse(in)["values"];
  EXPECT_NE(v["solve.error"].get<std::string>(), "");
  EXPECT_NE(v["samples.note"].get<std::string>().find("solve failed"), std::string::npos);
  // The truth: each sample's own arc r/R against the window.
  const Session session = ReadSession(dir_ / "session");
  const std::vector<ArcFit> arcs = FitArcs(session, ArcFitOptions());
  int outside = 0;
  for (size_t i = 0; i < arcs.size(); ++i) {
    const double q = arcs[i].radius / session.sphere_radius_mm;
    const bool out = !arcs[i].ok || q < 0.30 || q > 0.305;
    outside += arcs[i].ok && out;
    EXPECT_EQ(v["status." + session.samples[i].id], out ? "rejected" : "no result")
        << session.samples[i].id << " r/R " << q;
  }
  EXPECT_GT(outside, 20);
  EXPECT_EQ(v["window.outside"], std::to_string(outside));
}

// Frames after the first reuse VTK's last image (a blit) when nothing in the views changed; the
// picture must be the one a fresh render gives, pixel for pixel.
TEST_F(GuiScreenshotTest, CachedViewImageEqualsAFreshRender) {
  const std::string session = (dir_ / "session").string();
  const fs::path cached = dir_ / "cached.png", fresh = dir_ / "fresh.png";
  const fs::path cached_layout = dir_ / "cached.json", fresh_layout = dir_ / "fresh.json";
  std::string text;
  ASSERT_EQ(RunSpherecal({"spherecal", "gui", session, "--screenshot", cached.string(), "--size",
                          "960x600", "--select", "y03", "--layout-json", cached_layout.string()},
                         &text),
            0)
      << text;
  ASSERT_EQ(RunSpherecal(
                {"spherecal", "gui", session, "--screenshot", fresh.string(), "--size", "960x600",
                 "--select", "y03", "--layout-json", fresh_layout.string(), "--always-render"},
                &text),
            0)
      << text;
  auto values = [](const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in)["values"];
  };
  const nlohmann::json c = values(cached_layout), f = values(fresh_layout);
  // The layout is written during the last frame, so it counts the frames before it: the first
  // build's frame renders no view (a blit), then one view a frame (the 3D draft and final
  // image, each chart twice), then the last frame only blits. --always-render: four frames
  // that render every view.
  EXPECT_EQ(c["perf.vtk_renders"], "8");
  EXPECT_EQ(c["perf.vtk_blits"], "1");
  EXPECT_EQ(f["perf.vtk_renders"], "3");
  EXPECT_EQ(f["perf.vtk_blits"], "0");
  const Image a = ReadPng(cached), b = ReadPng(fresh);
  ASSERT_EQ(a.w, b.w);
  ASSERT_EQ(a.h, b.h);
  std::ifstream in(cached_layout);
  const nlohmann::json w = nlohmann::json::parse(in)["widgets"];
  // The views (VTK, with ImGui's marks on top); the status bar shows the solve time, which
  // differs between the two runs.
  for (const char* view : {"view.3d", "view.profile", "view.delta_d", "view.ratio"}) {
    const auto& r = w[view];
    size_t differ = 0, n = 0;
    for (int y = static_cast<int>(r["y"].get<double>());
         y < static_cast<int>(r["y"].get<double>() + r["h"].get<double>()); ++y) {
      for (int x = static_cast<int>(r["x"].get<double>());
           x < static_cast<int>(r["x"].get<double>() + r["w"].get<double>()); ++x) {
        differ += a.At(x, y) != b.At(x, y);
        ++n;
      }
    }
    EXPECT_GT(n, 10000u) << view;
    EXPECT_EQ(differ, 0u) << view << ": the cached image differs from a fresh render";
  }
  // And it is a picture, not a blank: the 3D view has the scene's colours.
  EXPECT_GT(Stats(a, w["view.3d"], {255, 255, 255}).distinct, 200u);
}

TEST_F(GuiScreenshotTest, BadArgumentsAreInputErrors) {
  const std::string s = (dir_ / "session").string();
  EXPECT_EQ(RunSpherecal({"spherecal", "gui", s, "--screenshot", (dir_ / "a.png").string(),
                          "--select", "nope"}),
            kExitBadInput);
  EXPECT_EQ(RunSpherecal({"spherecal", "gui", s, "--screenshot", (dir_ / "a.png").string(),
                          "--size", "10x10"}),
            kExitBadInput);
  EXPECT_EQ(
      RunSpherecal({"spherecal", "gui", s, "--screenshot", (dir_ / "session" / "a.png").string()}),
      kExitBadInput)
      << "never writes into the session";
  EXPECT_EQ(RunSpherecal({"spherecal", "gui", (dir_ / "missing").string(), "--screenshot",
                          (dir_ / "a.png").string()}),
            kExitBadInput);
  EXPECT_FALSE(fs::exists(dir_ / "a.png"));
}

}  // namespace
}  // namespace spherecal
