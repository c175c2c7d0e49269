// Engine captures: EXR in and out, the round trip (a capture of a scene gives the same effect
// output, frame by frame, as the scene), engines' conventions converted exactly, and one clear
// error for each kind of broken capture.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "harness/io/exr_io.h"
#include "harness/io/file_bytes.h"
#include "harness/metrics/metrics.h"
#include "harness/sources/capture_source.h"
#include "harness/sources/scene_source.h"
#include "test_dirs.h"
#include "tsao/cpu.h"

namespace {

namespace fs = std::filesystem;
using tsao::ErrorCode;
using tsao::Status;
using namespace tsao::harness;

constexpr int kW = 48;
constexpr int kH = 27;

using tsao::test::freshDir;

std::unique_ptr<FrameSource> hall() {
  std::unique_ptr<FrameSource> s;
  SourceSpec spec;
  EXPECT_TRUE(openFrameSource(spec, s));
  return s;
}

// A capture of the hall, `frames` frames at kW x kH (with `band` pixels of guard band a side).
fs::path captureOfHall(const std::string& name, int frames, int band = 0, float layerSeparation = 0.0f) {
  const fs::path dir = freshDir(name);
  auto source = hall();
  CaptureWriteOptions o;
  o.width = kW;
  o.height = kH;
  o.band = band;
  o.layerSeparation = layerSeparation;
  o.frames = frames;
  o.out = dir;
  o.progress = false;
  EXPECT_TRUE(writeCapture(*source, o));
  return dir;
}

// The first error opening the capture, then reading frames 0..frames-1 (ok if none).
Status firstError(const fs::path& dir, int frames) {
  std::unique_ptr<FrameSource> s;
  if (Status st = openCaptureSource(dir, s); !st) {
    return st;
  }
  GBuffer gb;
  for (int f = 0; f < frames; ++f) {
    if (Status st = s->frame(f, kW, kH, gb); !st) {
      return st;
    }
  }
  return {};
}

void editExr(const fs::path& file, const std::function<void(ExrImage&)>& edit) {
  ExrImage im;
  ASSERT_TRUE(readExr(file, im));
  edit(im);
  std::vector<ExrChannel> channels;
  for (const auto& [name, v] : im.channels) {
    channels.push_back({name, v.data()});
  }
  ASSERT_TRUE(writeExr(file, im.width, im.height, channels));
}

void editJson(const fs::path& file, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j;
  {
    std::ifstream in(file);
    j = nlohmann::json::parse(in);
  }
  edit(j);
  std::ofstream(file) << j.dump(2);
}

TEST(Exr, FloatChannelsRoundTripExactlyAndCorruptFilesAreErrors) {
  const fs::path dir = freshDir("exr_io");
  fs::create_directories(dir);
  std::vector<float> a(7 * 5);
  std::vector<float> b(7 * 5);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = 0.1f * static_cast<float>(i) + 1e-7f;
    b[i] = -static_cast<float>(i) / 3.0f;
  }
  ASSERT_TRUE(writeExr(dir / "t.exr", 7, 5, {{"Z", a.data()}, {"motion.x", b.data()}}));
  ExrImage im;
  ASSERT_TRUE(readExr(dir / "t.exr", im));
  EXPECT_EQ(im.width, 7);
  EXPECT_EQ(im.height, 5);
  EXPECT_EQ(im.channels.at("Z"), a);
  EXPECT_EQ(im.channels.at("motion.x"), b);
  // Truncated, and not an EXR at all.
  const auto size = fs::file_size(dir / "t.exr");
  fs::resize_file(dir / "t.exr", size / 2);
  Status st = readExr(dir / "t.exr", im);
  EXPECT_EQ(st.code(), ErrorCode::MalformedData) << st.message();
  EXPECT_NE(st.message().find("t.exr: "), std::string::npos) << st.message();
  std::ofstream(dir / "text.exr") << "not an image";
  st = readExr(dir / "text.exr", im);
  EXPECT_EQ(st.code(), ErrorCode::MalformedData) << st.message();
  EXPECT_NE(st.message().find("text.exr: "), std::string::npos) << st.message();
  st = readExr(dir / "absent.exr", im);
  EXPECT_EQ(st.code(), ErrorCode::Io) << st.message();
  EXPECT_NE(st.message().find("absent.exr: "), std::string::npos) << st.message();
}

TEST(Capture, ACaptureOfTheHallGivesTheSameEffectOutputFrameByFrame) {
  constexpr int kFrames = 70;  // through the hall's cut at frame 64
  const fs::path dir = captureOfHall("capture_roundtrip", kFrames);
  std::unique_ptr<FrameSource> captured;
  ASSERT_TRUE(openCaptureSource(dir, captured));
  EXPECT_FALSE(captured->hasScene());
  EXPECT_EQ(captured->defaultFrameCount(), kFrames);
  EXPECT_EQ(*captured->fixedSize(), glm::ivec2(kW, kH));
  auto direct = hall();
  // The effect with normals reconstructed from depth, and with the G-buffer's normals.
  tsao::CpuEffect fromScene[2];
  tsao::CpuEffect fromCapture[2];
  const tsao::Settings settings;
  GBuffer a;
  GBuffer b;
  int cuts = 0;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_TRUE(direct->frame(f, kW, kH, a));
    ASSERT_TRUE(captured->frame(f, kW, kH, b)) << captured->frame(f, kW, kH, b).message();
    ASSERT_EQ(a.camera.frameIndex, b.camera.frameIndex) << f;
    ASSERT_EQ(a.camera.resetHistory, b.camera.resetHistory) << f;
    cuts += f > 0 && b.camera.resetHistory ? 1 : 0;
    for (int normals = 0; normals < 2; ++normals) {
      ASSERT_TRUE(fromScene[normals].render(settings, a.inputs(normals == 1)));
      ASSERT_TRUE(fromCapture[normals].render(settings, b.inputs(normals == 1)));
      ASSERT_EQ(fromScene[normals].result().ao.pixels, fromCapture[normals].result().ao.pixels)
          << "frame " << f << (normals == 1 ? " with normals" : "");
    }
  }
  EXPECT_EQ(cuts, 1);
}

// A capture with a guard band holds the band's whole inputs: the effect handed them gives the
// scene's banded output bit for bit (at the full band, and at a narrower part of it), the
// output's G-buffer is the inner rect, and a band wider than the capture's is refused by name.
TEST(Capture, ACaptureWithAGuardBandGivesTheBandedEffectOutput) {
  constexpr int kFrames = 4;
  constexpr int kBand = 12;
  const fs::path dir = captureOfHall("capture_band", kFrames, kBand);
  std::unique_ptr<FrameSource> captured;
  ASSERT_TRUE(openCaptureSource(dir, captured));
  EXPECT_EQ(*captured->fixedSize(), glm::ivec2(kW, kH));
  const Status wider = captured->setGuardBand(kBand + 1);
  EXPECT_EQ(wider.code(), tsao::ErrorCode::Unsupported);
  EXPECT_NE(wider.message().find("guard band of 12 pixels"), std::string::npos) << wider.message();
  ASSERT_TRUE(captured->setGuardBand(kBand));
  auto direct = hall();
  ASSERT_TRUE(direct->setGuardBand(kBand));
  tsao::CpuEffect fromScene[2];
  tsao::CpuEffect fromCapture[2];
  const tsao::Settings settings;
  GBuffer a;
  GBuffer b;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_TRUE(direct->frame(f, kW, kH, a));
    ASSERT_TRUE(captured->frame(f, kW, kH, b)) << captured->frame(f, kW, kH, b).message();
    ASSERT_EQ(b.width, kW);
    ASSERT_EQ(b.bandWidth(), kBand);
    EXPECT_EQ(b.band.depth, a.band.depth) << "frame " << f;
    // The inner rect is the output's G-buffer: the band's depth there.
    for (int y = 0; y < kH; y += 7) {
      for (int x = 0; x < kW; x += 5) {
        ASSERT_EQ(b.depth[static_cast<std::size_t>(y) * kW + x],
                  a.band.depth[static_cast<std::size_t>(y + kBand) * (kW + 2 * kBand) + x + kBand]);
      }
    }
    for (int part = 0; part < 2; ++part) {
      const int band = part == 0 ? kBand : 5;
      ASSERT_TRUE(fromScene[part].render(settings, a.inputs(false, true, band)));
      ASSERT_TRUE(fromCapture[part].render(settings, b.inputs(false, true, band)));
      ASSERT_EQ(fromScene[part].result().ao.pixels, fromCapture[part].result().ao.pixels)
          << "frame " << f << " band " << band;
    }
  }
  // The manifest says so.
  std::string manifest;
  ASSERT_TRUE(tsao::harness::readFileText(dir / "capture.json", 1 << 20, manifest));
  EXPECT_NE(manifest.find("\"guard_band\": 12"), std::string::npos) << manifest;
}

// A capture with a second depth layer (and a band) holds it as channel Z2: the effect with the
// layer's settings gives the scene's output bit for bit, the band's and the output's layer
// included.
TEST(Capture, ACaptureWithASecondLayerGivesTheLayeredEffectOutput) {
  constexpr int kFrames = 3;
  const fs::path dir = captureOfHall("capture_layer", kFrames, 6, 0.02f);
  std::unique_ptr<FrameSource> captured;
  ASSERT_TRUE(openCaptureSource(dir, captured));
  ASSERT_TRUE(captured->setSecondLayer(0.02f));
  ASSERT_TRUE(captured->setGuardBand(6));
  auto direct = hall();
  ASSERT_TRUE(direct->setSecondLayer(0.02f));
  ASSERT_TRUE(direct->setGuardBand(6));
  tsao::Settings settings;
  settings.estimator = tsao::Estimator::Bitmask;
  settings.layerTaps = true;
  settings.layerThickness = true;
  tsao::CpuEffect fromScene;
  tsao::CpuEffect fromCapture;
  GBuffer a;
  GBuffer b;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_TRUE(direct->frame(f, kW, kH, a));
    ASSERT_TRUE(captured->frame(f, kW, kH, b)) << captured->frame(f, kW, kH, b).message();
    EXPECT_EQ(b.band.secondDepth, a.band.secondDepth) << "frame " << f;
    ASSERT_EQ(b.secondDepth.size(), b.depth.size());
    ASSERT_TRUE(fromScene.render(settings, a.inputs(false, true, -1, true)));
    ASSERT_TRUE(fromCapture.render(settings, b.inputs(false, true, -1, true)));
    ASSERT_EQ(fromScene.result().ao.pixels, fromCapture.result().ao.pixels) << "frame " << f;
  }
}

// Frame 1 of the hall, written as an engine with every other convention would write it:
// motion in pixels pointing from the previous frame to this one with +y up, row-major
// left-handed matrices whose projection puts the top row at NDC +1, world-space normals.
TEST(Capture, EngineConventionsConvertToTsaosExactly) {
  const fs::path dir = captureOfHall("capture_conventions", 2);
  auto source = hall();
  GBuffer f0;
  GBuffer f1;
  ASSERT_TRUE(source->frame(0, kW, kH, f0));
  ASSERT_TRUE(source->frame(1, kW, kH, f1));
  editJson(dir / "capture.json", [](nlohmann::json& j) {
    j["motion"] = {{"units", "pixels"}, {"points_to", "current"}, {"y", "up"}};
    j["matrices"] = {{"layout", "row-major"}, {"ndc_y_of_top_row", "+1"}};
    j["normals"] = "world";
  });
  const glm::mat4 flipZ = glm::scale(glm::mat4(1.0f), glm::vec3(1, 1, -1));
  const glm::mat4 flipY = glm::scale(glm::mat4(1.0f), glm::vec3(1, -1, 1));
  const GBuffer* frames[] = {&f0, &f1};
  for (int f = 0; f < 2; ++f) {
    const GBuffer& g = *frames[f];
    editJson(dir / fmt::format("frame_{:04d}.json", f), [&](nlohmann::json& j) {
      const glm::mat4 v = glm::transpose(flipZ * g.camera.view);
      const glm::mat4 p = glm::transpose(flipY * g.camera.projection * flipZ);
      for (int i = 0; i < 16; ++i) {
        j["view"][i] = v[i / 4][i % 4];
        j["projection"][i] = p[i / 4][i % 4];
      }
    });
    editExr(dir / fmt::format("frame_{:04d}.exr", f), [&](ExrImage& im) {
      const glm::mat3 toWorld = glm::transpose(glm::mat3(g.camera.view));
      for (std::size_t i = 0; i < g.motion.size(); ++i) {
        im.channels["motion.x"][i] = -g.motion[i].x * kW;
        im.channels["motion.y"][i] = g.motion[i].y * kH;
        const glm::vec3 n = toWorld * g.normals[i];
        im.channels["normal.x"][i] = n.x;
        im.channels["normal.y"][i] = n.y;
        im.channels["normal.z"][i] = n.z;
      }
    });
  }
  std::unique_ptr<FrameSource> captured;
  ASSERT_TRUE(openCaptureSource(dir, captured));
  GBuffer b;
  ASSERT_TRUE(captured->frame(0, kW, kH, b));
  ASSERT_TRUE(captured->frame(1, kW, kH, b)) << captured->frame(1, kW, kH, b).message();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      EXPECT_NEAR(b.camera.view[c][r], f1.camera.view[c][r], 1e-6f);
      EXPECT_NEAR(b.camera.projection[c][r], f1.camera.projection[c][r], 1e-6f);
      EXPECT_NEAR(b.camera.prevView[c][r], f1.camera.prevView[c][r], 1e-6f);
    }
  }
  double motionError = 0.0;
  double normalError = 0.0;
  for (std::size_t i = 0; i < b.motion.size(); ++i) {
    motionError = std::max(motionError, static_cast<double>(glm::length(b.motion[i] - f1.motion[i])));
    normalError = std::max(normalError, static_cast<double>(glm::length(b.normals[i] - f1.normals[i])));
  }
  EXPECT_LT(motionError, 1e-6);
  EXPECT_LT(normalError, 1e-5);
  // World positions and distances derived from depth agree with the scene's.
  for (std::size_t i = 0; i < b.viewDepth.size(); ++i) {
    if (f1.viewDepth[i] > 0.0f) {
      ASSERT_NEAR(b.viewDepth[i], f1.viewDepth[i], 1e-3f * f1.viewDepth[i]) << i;
      ASSERT_LT(glm::length(b.position[i] - f1.position[i]), 2e-3f * f1.viewDepth[i]) << i;
    } else {
      ASSERT_EQ(b.viewDepth[i], 0.0f) << i;
    }
  }
}

TEST(Capture, BrokenCapturesFailWithOneMessageNamingTheFile) {
  struct Case {
    const char* what;
    std::function<void(const fs::path&)> breakIt;
    ErrorCode code;
    const char* names;  // the file, and the element where there is one
  };
  const Case cases[] = {
      {"missing frame", [](const fs::path& d) { fs::remove(d / "frame_0002.exr"); }, ErrorCode::Io, "frame_0002.exr"},
      {"no manifest", [](const fs::path& d) { fs::remove(d / "capture.json"); }, ErrorCode::Io, "capture.json"},
      {"manifest key", [](const fs::path& d) { editJson(d / "capture.json", [](auto& j) { j["widht"] = 3; }); },
       ErrorCode::MalformedData, "capture.json: widht"},
      {"failed capture",
       [](const fs::path& d) {
         editJson(d / "capture.json", [](auto& j) {
           j["status"] = "failed";
           j["error"] = "disk full";
         });
       },
       ErrorCode::MalformedData, "capture.json: "},
      {"missing channel",
       [](const fs::path& d) { editExr(d / "frame_0001.exr", [](ExrImage& im) { im.channels.erase("motion.y"); }); },
       ErrorCode::MalformedData, "frame_0001.exr: no channel 'motion.y'"},
      {"misnamed channel",
       [](const fs::path& d) {
         editExr(d / "frame_0000.exr", [](ExrImage& im) {
           im.channels["depth"] = im.channels["Z"];
           im.channels.erase("Z");
         });
       },
       ErrorCode::MalformedData, "frame_0000.exr: no channel 'Z'"},
      {"nan depth",
       [](const fs::path& d) {
         editExr(d / "frame_0001.exr", [](ExrImage& im) { im.channels["Z"][kW + 3] = std::nanf(""); });
       },
       ErrorCode::MalformedData, "frame_0001.exr: channel Z, pixel (3, 1)"},
      {"depth out of range",
       [](const fs::path& d) { editExr(d / "frame_0003.exr", [](ExrImage& im) { im.channels["Z"][5] = 1.5f; }); },
       ErrorCode::MalformedData, "frame_0003.exr: channel Z, pixel (5, 0)"},
      {"infinite motion",
       [](const fs::path& d) {
         editExr(d / "frame_0002.exr", [](ExrImage& im) { im.channels["motion.x"][0] = INFINITY; });
       },
       ErrorCode::MalformedData, "frame_0002.exr: channels motion.x/motion.y, pixel (0, 0)"},
      {"absurd motion",
       [](const fs::path& d) {
         editExr(d / "frame_0002.exr", [](ExrImage& im) { im.channels["motion.y"][0] = 400.0f; });
       },
       ErrorCode::MalformedData, "frame_0002.exr: channels motion.x/motion.y, pixel (0, 0)"},
      {"frame of another size",
       [](const fs::path& d) {
         std::vector<float> z(10 * 10, 1.0f);
         ASSERT_TRUE(
             writeExr(d / "frame_0002.exr", 10, 10, {{"Z", z.data()}, {"motion.x", z.data()}, {"motion.y", z.data()}}));
       },
       ErrorCode::MalformedData, "frame_0002.exr: "},
      {"orthographic projection",
       [](const fs::path& d) {
         editJson(d / "frame_0001.json", [](auto& j) {
           j["projection"][11] = 0.0;
           j["projection"][15] = 1.0;
         });
       },
       ErrorCode::InvalidInput, "frame_0001.json: projection"},
      {"singular view",
       [](const fs::path& d) {
         editJson(d / "frame_0002.json", [](auto& j) { j["view"] = std::vector<double>(16, 0.0); });
       },
       ErrorCode::InvalidInput, "frame_0002.json: view"},
      {"short matrix", [](const fs::path& d) { editJson(d / "frame_0000.json", [](auto& j) {
                                                 j["view"] = {1, 2};
                                               }); },
       ErrorCode::MalformedData, "frame_0000.json: view"},
      {"frame index gap", [](const fs::path& d) { editJson(d / "frame_0002.json", [](auto& j) { j["frame"] = 7; }); },
       ErrorCode::MalformedData, "frame_0002.json: frame index 7"},
      {"reversed flag wrong",
       [](const fs::path& d) { editJson(d / "frame_0000.json", [](auto& j) { j["reversed_z"] = true; }); },
       ErrorCode::MalformedData, "frame_0000.json: reversed_z"},
      {"camera key", [](const fs::path& d) { editJson(d / "frame_0001.json", [](auto& j) { j["fov"] = 60; }); },
       ErrorCode::MalformedData, "frame_0001.json: fov"},
      {"truncated exr", [](const fs::path& d) { fs::resize_file(d / "frame_0001.exr", 100); }, ErrorCode::MalformedData,
       "frame_0001.exr: "},
      {"not json", [](const fs::path& d) { std::ofstream(d / "frame_0003.json") << "{ view: "; },
       ErrorCode::MalformedData, "frame_0003.json: "},
  };
  for (const Case& c : cases) {
    const fs::path dir = captureOfHall("capture_broken", 4);
    c.breakIt(dir);
    const Status st = firstError(dir, 4);
    EXPECT_EQ(st.code(), c.code) << c.what << ": " << st.message();
    EXPECT_NE(st.message().find(c.names), std::string::npos) << c.what << ": " << st.message();
  }
  const Status absent = firstError(fs::path(TSAO_TEST_TMP) / "no_such_capture", 0);
  EXPECT_EQ(absent.code(), ErrorCode::Io) << absent.message();
  EXPECT_NE(absent.message().find("no_such_capture"), std::string::npos) << absent.message();
}

// With a still camera on the disocclusion lab scene, the capture's motion-vector reprojection
// must find the same previous pixels as the exact scene motion on static surfaces.
TEST(Capture, MotionVectorsFollowSurfacesLikeTheExactMotion) {
  const fs::path dir = freshDir("capture_follow");
  SourceSpec spec;
  spec.builtin = "rolling-ball";
  std::unique_ptr<FrameSource> scene;
  ASSERT_TRUE(openFrameSource(spec, scene));
  CaptureWriteOptions o;
  o.width = kW;
  o.height = kH;
  o.frames = 3;
  o.out = dir;
  o.progress = false;
  ASSERT_TRUE(writeCapture(*scene, o));
  std::unique_ptr<FrameSource> captured;
  ASSERT_TRUE(openCaptureSource(dir, captured));
  MetricHistory exact(1.0f);
  MetricHistory byMotion(1.0f);
  GBuffer a;
  GBuffer b;
  tsao::Image ref;
  ref.resize(kW, kH);
  std::size_t agree = 0;
  std::size_t valid = 0;
  for (int f = 0; f < 3; ++f) {
    ASSERT_TRUE(scene->frame(f, kW, kH, a));
    ASSERT_TRUE(captured->frame(f, kW, kH, b));
    const std::vector<std::int32_t> pe = exact.push(metricFrameOf(a, ref, true)).previous;
    const std::vector<std::int32_t> pm = byMotion.push(metricFrameOf(b, ref, false)).previous;
    for (std::size_t i = 0; f > 0 && i < pe.size(); ++i) {
      if (pe[i] >= 0 && a.object[i] == 0) {
        ++valid;
        agree += pm[i] == pe[i] ? 1 : 0;
      }
    }
  }
  EXPECT_GT(valid, 1000u);
  EXPECT_EQ(agree, valid);
}

}  // namespace
