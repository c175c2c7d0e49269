// tsao view's window (GLFW, a swapchain, Dear ImGui) under a virtual X display: ctest runs this
// binary through xvfb-run. Lavapipe with the validation layer and synchronization validation:
// any message fails the test.
#include <gtest/gtest.h>

#include <filesystem>

#include <stb/stb_image.h>

#include "test_dirs.h"
#include "viewer/window.h"

namespace {

using namespace tsao;

viewer::ViewOptions options(const std::filesystem::path& out) {
  viewer::ViewOptions o;
  o.width = 320;
  o.height = 180;
  o.validation = true;
  o.quiet = true;
  o.out = out;
  return o;
}

using tsao::test::freshDir;

struct Picture {
  int w = 0;
  int h = 0;
  std::vector<float> grey;  // mean of R, G, B in [0, 1]
};

Picture load(const std::filesystem::path& png) {
  Picture p;
  int channels = 0;
  unsigned char* data = stbi_load(png.string().c_str(), &p.w, &p.h, &channels, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "cannot read " << png;
    return p;
  }
  p.grey.resize(static_cast<std::size_t>(p.w) * p.h);
  for (std::size_t i = 0; i < p.grey.size(); ++i) {
    p.grey[i] = (data[3 * i] + data[3 * i + 1] + data[3 * i + 2]) / (3.0f * 255.0f);
  }
  stbi_image_free(data);
  return p;
}

void steps(viewer::Window& w, int n) {
  for (int i = 0; i < n; ++i) {
    bool open = true;
    Status st = w.step(open);
    ASSERT_TRUE(st.ok()) << st.message();
    ASSERT_TRUE(open);
  }
}

void expectNoValidationMessages(viewer::Window& w) {
  for (const std::string& m : w.loop().validationMessages()) {
    ADD_FAILURE() << "validation: " << m;
  }
}

// Open, render 30 frames of the hall's shot, take a screenshot of the AO view, switch to SAO at
// intensity 0 through the panel's path, let the history forget, take another, close. The first is not blank; the second
// is brighter wherever the first was occluded (intensity 0 means no darkening) and nowhere darker.
TEST(Window, RendersAShotChangesASettingAndSavesScreenshots) {
  const std::filesystem::path out = freshDir("shot");
  std::unique_ptr<viewer::Window> w;
  Status st = viewer::Window::create(options(out), w);
  ASSERT_TRUE(st.ok()) << st.message();
  w->state().view = viewer::ViewMode::Ao;
  steps(*w, 30);
  EXPECT_EQ(w->framesRendered(), 30);
  EXPECT_GT(w->lastTimes().total, 0.0);  // GPU times reach the panel
  w->setPaused(true);                    // both screenshots of the same frame of the shot
  std::filesystem::path first;
  ASSERT_TRUE(w->screenshot(first).ok());
  // Intensity is SAO's (the default bitmask's visibility has none): SAO at intensity 0.
  ASSERT_TRUE(w->setSetting("estimator", "sao").ok());
  ASSERT_TRUE(w->setSetting("intensity", "0").ok());
  EXPECT_FALSE(w->setSetting("intensity", "-3").ok());
  // The history forgets the old darkening at the still camera's weight (0.9 a frame): after 60
  // frames 0.2% of it is left.
  steps(*w, 60);
  std::filesystem::path second;
  ASSERT_TRUE(w->screenshot(second).ok());
  EXPECT_TRUE(std::filesystem::exists(out / "screenshot_0001.json"));
  expectNoValidationMessages(*w);
  w.reset();

  const Picture a = load(first);
  const Picture b = load(second);
  ASSERT_EQ(a.w, 320);
  ASSERT_EQ(a.h, 180);
  ASSERT_EQ(b.grey.size(), a.grey.size());
  const auto [lo, hi] = std::minmax_element(a.grey.begin(), a.grey.end());
  EXPECT_GT(*hi - *lo, 0.3f) << "the first screenshot is blank";
  int occluded = 0;
  int brighter = 0;
  for (std::size_t i = 0; i < a.grey.size(); ++i) {
    EXPECT_GE(b.grey[i], a.grey[i] - 2.0f / 255.0f) << "pixel " << i << " darkened";
    if (a.grey[i] < 0.9f) {
      ++occluded;
      brighter += b.grey[i] > a.grey[i] + 0.05f ? 1 : 0;
    }
    EXPECT_GT(b.grey[i], 0.98f) << "pixel " << i << " is occluded at intensity 0";
  }
  EXPECT_GT(occluded, 500);
  EXPECT_EQ(brighter, occluded);
}

// The window resized in the middle of a run (the swapchain and the renderer recreated), and a
// scene switch and back: frames keep coming, nothing is left behind, no validation message.
TEST(Window, ResizeAndSceneSwitchLeaveNothingBehind) {
  std::unique_ptr<viewer::Window> w;
  Status st = viewer::Window::create(options(freshDir("resize")), w);
  ASSERT_TRUE(st.ok()) << st.message();
  steps(*w, 5);
  const std::size_t objects = w->loop().renderer().liveObjects();
  const std::int64_t allocations = w->loop().device().liveAllocations();
  const int recreations = w->swapchainRecreations();
  w->requestSize(400, 240);
  for (int i = 0; i < 100 && w->loop().renderer().width() != 400; ++i) {
    steps(*w, 1);
  }
  EXPECT_EQ(w->loop().renderer().width(), 400u);
  EXPECT_EQ(w->loop().renderer().height(), 240u);
  EXPECT_GT(w->swapchainRecreations(), recreations);
  steps(*w, 5);
  harness::SourceSpec corner;
  corner.builtin = "corner";
  ASSERT_TRUE(w->switchScene(corner).ok());
  steps(*w, 5);
  w->requestSize(320, 180);
  for (int i = 0; i < 100 && w->loop().renderer().width() != 320; ++i) {
    steps(*w, 1);
  }
  ASSERT_TRUE(w->switchScene(harness::SourceSpec{}).ok());
  w->setCameraMode(viewer::CameraMode::Fly);
  steps(*w, 5);
  EXPECT_EQ(w->loop().renderer().liveObjects(), objects);
  EXPECT_EQ(w->loop().device().liveAllocations(), allocations);
  expectNoValidationMessages(*w);
}

}  // namespace
