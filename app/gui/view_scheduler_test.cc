// ViewScheduler with views that only count their renders (no GL): which view renders in which
// frame, on each path; and the frame path chosen from GL_RENDERER names.
#include "app/gui/view_scheduler.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace spherecal {
namespace {

// A view that needs `need` until it renders; a final render in `parts` parts (one a Step) when
// not whole.
class FakeView : public CachedView {
 public:
  FakeView(const char* name, IntBox box) : name_(name), box_(box) {}
  Quality need = Quality::kNone;
  int parts = 1;
  int parts_done = 0;
  std::vector<bool> wholes;  // Of each render.
  Quality Needed(bool force, bool, ViewClock::time_point) const override {
    return force ? Quality::kFinal : need;
  }
  bool Render(Quality, bool whole) override {
    wholes.push_back(whole);
    if (!whole && ++parts_done < parts) return false;
    parts_done = 0;
    need = Quality::kNone;
    return true;
  }
  const char* Work(Quality q) const override { return q == Quality::kDraft ? "draft" : name_; }
  IntBox box() const override { return box_; }
  ViewImage image() const override { return {}; }

 private:
  const char* name_;
  IntBox box_;
};

class ViewSchedulerTest : public ::testing::Test {
 protected:
  ViewSchedulerTest() {
    // As GuiViews lists them: the charts composed first, the 3D view (rank 0) last.
    scheduler_.Add(&a_, 1);
    scheduler_.Add(&b_, 2);
    scheduler_.Add(&view3d_, 0);
  }
  // A Step `ms` milliseconds after the first; what it did.
  std::string Step(int ms, bool force = false) {
    scheduler_.Step(force, false, false, t0_ + std::chrono::milliseconds(ms));
    return scheduler_.last_work();
  }
  FakeView a_{"a", {0, 0, 10, 10}}, b_{"b", {10, 0, 20, 10}}, view3d_{"final", {0, 10, 20, 30}};
  ViewScheduler scheduler_;
  const ViewClock::time_point t0_ = ViewClock::now();
};

TEST_F(ViewSchedulerTest, NothingOutOfDateOnlyBlits) {
  EXPECT_EQ(Step(0), "blit");
  EXPECT_TRUE(scheduler_.changed().empty());
  EXPECT_TRUE(scheduler_.Settled(false, t0_));
  EXPECT_EQ(scheduler_.blits(), 1);
  EXPECT_EQ(scheduler_.renders(), 0);
}

TEST_F(ViewSchedulerTest, OneViewAFrameTheLowestRankAmongEquals) {
  a_.need = b_.need = view3d_.need = Quality::kFinal;
  EXPECT_FALSE(scheduler_.Settled(false, t0_));
  EXPECT_EQ(Step(0), "final") << "rank 0 first among views out of date since the same frame";
  EXPECT_EQ(Step(10), "a");
  EXPECT_EQ(Step(20), "b");
  EXPECT_EQ(Step(30), "blit");
  EXPECT_EQ(scheduler_.renders(), 3);
}

TEST_F(ViewSchedulerTest, TheViewOutOfDateForTheLongestRendersFirst) {
  // The camera moves every frame: the 3D view is out of date again at each Step.
  view3d_.need = Quality::kDraft;
  b_.need = Quality::kFinal;
  EXPECT_EQ(Step(0), "draft") << "both out of date since this frame: the rank decides";
  view3d_.need = Quality::kDraft;
  EXPECT_EQ(Step(10), "b") << "b has waited since 0 ms, the 3D view since 10 ms";
  view3d_.need = Quality::kDraft;
  a_.need = Quality::kFinal;
  EXPECT_EQ(Step(20), "draft") << "the 3D view since 10 ms, a since 20 ms";
  EXPECT_EQ(Step(30), "a");
  EXPECT_EQ(Step(40), "blit");
}

TEST_F(ViewSchedulerTest, AFrameThatRebuiltRendersNoneButNotTwoInARow) {
  a_.need = Quality::kFinal;
  scheduler_.NoteRebuilt();
  EXPECT_EQ(Step(0), "blit") << "the rebuild's frame";
  scheduler_.NoteRebuilt();
  EXPECT_EQ(Step(10), "a") << "a rebuild every frame still reaches the views";
  scheduler_.NoteRebuilt();
  b_.need = Quality::kFinal;
  EXPECT_EQ(Step(20), "blit");
  EXPECT_EQ(Step(30), "b");
}

TEST_F(ViewSchedulerTest, ForcedRendersEveryViewWholeInTheOrderAdded) {
  scheduler_.NoteRebuilt();
  EXPECT_EQ(Step(0, true), "a+b+final");
  EXPECT_EQ(view3d_.wholes, std::vector<bool>{true});
  EXPECT_EQ(scheduler_.changed().size(), 3u);
  EXPECT_EQ(scheduler_.changed()[0], view3d_.box()) << "lowest rank first";
}

TEST_F(ViewSchedulerTest, StripsOfAFinalImageChangeTheScreenOnlyWithTheLast) {
  view3d_.need = Quality::kFinal;
  view3d_.parts = 3;
  EXPECT_EQ(Step(0), "final");
  EXPECT_TRUE(scheduler_.changed().empty()) << "a strip not shown yet";
  EXPECT_EQ(Step(10), "final");
  EXPECT_EQ(Step(20), "final");
  ASSERT_EQ(scheduler_.changed().size(), 1u);
  EXPECT_EQ(scheduler_.changed()[0], view3d_.box());
  EXPECT_EQ(view3d_.wholes, (std::vector<bool>{false, false, false}));
  EXPECT_EQ(Step(30), "blit");
}

TEST_F(ViewSchedulerTest, ANewLayoutChangesEveryBoxOnScreen) {
  scheduler_.Step(false, false, true, t0_);
  EXPECT_EQ(scheduler_.last_work(), "blit");
  EXPECT_EQ(scheduler_.changed(), (std::vector<IntBox>{view3d_.box(), a_.box(), b_.box()}));
}

TEST_F(ViewSchedulerTest, ThePlainPathRendersEveryOutOfDateViewWholeEachFrame) {
  scheduler_.SetPath(FramePath::kPlain);
  a_.need = view3d_.need = Quality::kFinal;
  view3d_.parts = 3;
  scheduler_.NoteRebuilt();
  EXPECT_EQ(Step(0), "a+final") << "no frame deferred, none left for later";
  EXPECT_EQ(view3d_.wholes, std::vector<bool>{true}) << "no strips";
  EXPECT_EQ(scheduler_.changed(), (std::vector<IntBox>{view3d_.box(), a_.box()}));
  EXPECT_EQ(Step(10), "blit");
  b_.need = Quality::kFinal;
  EXPECT_EQ(Step(20), "b");
}

TEST(FramePathTest, SoftwareRasterizersTakeTheProgressivePath) {
  for (const char* name :
       {"llvmpipe (LLVM 15.0.6, 256 bits)", "softpipe", "Mesa X11 swrast", "LLVMPIPE", ""}) {
    EXPECT_EQ(ChooseFramePath(name, nullptr), FramePath::kProgressive) << name;
  }
}

TEST(FramePathTest, AnyOtherRendererTakesThePlainPath) {
  for (const char* name : {"NVIDIA GeForce RTX 3060/PCIe/SSE2",
                           "AMD Radeon RX 6800 (navi21, LLVM 15.0.6, DRM 3.49, 6.1.0-13-amd64)",
                           "Mesa Intel(R) UHD Graphics 630 (CFL GT2)", "Apple M1"}) {
    EXPECT_EQ(ChooseFramePath(name, nullptr), FramePath::kPlain) << name;
  }
}

TEST(FramePathTest, TheOverrideDecidesWhenItNamesAPath) {
  EXPECT_EQ(ChooseFramePath("llvmpipe (LLVM 15.0.6, 256 bits)", "plain"), FramePath::kPlain);
  EXPECT_EQ(ChooseFramePath("NVIDIA GeForce RTX 3060/PCIe/SSE2", "progressive"),
            FramePath::kProgressive);
  EXPECT_EQ(ChooseFramePath("NVIDIA GeForce RTX 3060/PCIe/SSE2", "fast"), FramePath::kPlain)
      << "an unknown value is no override";
  EXPECT_EQ(ChooseFramePath("llvmpipe", ""), FramePath::kProgressive);
  EXPECT_STREQ(FramePathName(FramePath::kPlain), "plain");
  EXPECT_STREQ(FramePathName(FramePath::kProgressive), "progressive");
}

}  // namespace
}  // namespace spherecal
