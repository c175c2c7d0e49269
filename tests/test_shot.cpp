// Shot files: strict parsing (unknown keys, wrong types, impossible values), camera paths and
// cuts, props and movers, and the checks a filmed scene gets (nothing in view, camera inside
// geometry).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gltf_builder.h"
#include "harness/formats/shot.h"
#include "harness/sources/frame_source.h"

namespace {

namespace fs = std::filesystem;
using tsao::Status;
using tsao::harness::Shot;

fs::path writeFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(TSAO_TEST_TMP) / "shots" / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

TEST(Shot, AFullShotParses) {
  Shot shot;
  const Status st = tsao::harness::parseShot(R"({
    "comment": "every key",
    "frames": 48, "fps": 24, "scale": 0.003, "radius": 0.5, "near": 0.1, "far": 50,
    "camera": {"keys": [{"frame": 0, "eye": [0, 1.6, 4], "target": [0, 1, 0], "fov": 50},
                        {"frame": 24, "eye": [2, 1.6, 4], "target": [0, 1, 0], "cut": true}]},
    "cuts": [40], "animations": false,
    "movers": [{"node": "Crate", "path": {"type": "circle", "center": [0, 0, 0], "degrees_per_second": 45}}],
    "props": [{"name": "ball", "shape": "sphere", "size": 0.3,
               "path": {"type": "line", "from": [-1, 0.3, 0], "to": [1, 0.3, 0], "speed": 2}},
              {"shape": "box", "size": [0.5, 1, 0.5], "roll": false,
               "path": {"type": "keys", "keys": [{"frame": 0, "position": [0, 0.5, 0]}, {"frame": 10, "position": [1, 0.5, 0]}]}}]
  })",
                                             "shot.json", shot);
  ASSERT_TRUE(st) << st.message();
  EXPECT_EQ(*shot.frames, 48);
  EXPECT_EQ(*shot.fps, 24.0);
  EXPECT_FLOAT_EQ(*shot.scale, 0.003f);
  EXPECT_FLOAT_EQ(*shot.radius, 0.5f);
  ASSERT_TRUE(std::holds_alternative<std::vector<tsao::harness::ShotCameraKey>>(shot.camera));
  const auto& keys = std::get<std::vector<tsao::harness::ShotCameraKey>>(shot.camera);
  EXPECT_EQ(keys.size(), 2u);
  EXPECT_TRUE(keys[1].cut);
  EXPECT_FLOAT_EQ(keys[0].fovDegrees, 50.0f);
  EXPECT_FLOAT_EQ(keys[1].fovDegrees, 60.0f);  // the default
  EXPECT_FALSE(shot.animations);
  ASSERT_EQ(shot.props.size(), 2u);
  EXPECT_FALSE(shot.props[1].sphere);
  EXPECT_EQ(shot.props[1].size, glm::vec3(0.5f, 1.0f, 0.5f));
  EXPECT_EQ(shot.movers[0].node, "Crate");
}

TEST(Shot, MistakesAreErrorsThatNameTheKey) {
  // Each case: the text, and the key path its message must name.
  const std::pair<const char*, const char*> cases[] = {
      {"[1, 2]", "shot.json: the file: "},
      {"{\"frames\": 10,}", "shot.json: "},
      {"{\"frames\": 1e999}", "shot.json: "},  // out of double range (found by fuzz_shot)
      {R"({"frame": 10})", "shot.json: frame: "},
      {R"({"frames": "ten"})", "shot.json: frames: "},
      {R"({"frames": 0})", "shot.json: frames: "},
      {R"({"frames": 2.5})", "frames: "},
      {R"({"fps": -30})", "fps: "},
      {R"({"scale": 0})", "scale: "},
      {R"({"near": 1, "far": 0.5})", "far: "},
      {R"({"camera": {}})", "camera: "},
      {R"({"camera": {"keys": []}})", "camera.keys: "},
      {R"({"camera": {"keys": [{"frame": 0, "eye": [0, 0, 0], "target": [0, 0, 0]}]}})", "camera.keys[0]: "},
      {R"({"camera": {"keys": [{"frame": 0, "eye": [0, 0, 1], "target": [0, 0, 0], "fov": 200}]}})",
       "camera.keys[0].fov: "},
      {R"({"camera": {"keys": [{"frame": 5, "eye": [0, 0, 1], "target": [0, 0, 0]},
                               {"frame": 5, "eye": [0, 0, 2], "target": [0, 0, 0]}]}})",
       "camera.keys[1].frame: "},
      {R"({"camera": {"keys": [{"frame": 0, "eye": [0, 0], "target": [0, 0, 0]}]}})", "camera.keys[0].eye: "},
      {R"({"camera": {"keys": [{"frame": 0, "target": [0, 0, 0]}]}})", "camera.keys[0].eye: "},
      {R"({"camera": {"orbit": {"center": [0, 0, 0], "radius": -2}}})", "camera.orbit.radius: "},
      {R"({"frames": 10, "cuts": [12]})", "cuts: "},
      {R"({"cuts": [0]})", "cuts[0]: "},
      {R"({"props": [{"shape": "cone", "size": 1, "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})",
       "props[0].shape: "},
      {R"({"props": [{"shape": "sphere", "size": [1, 1, 1], "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})",
       "props[0].size: "},
      {R"({"props": [{"shape": "box", "size": -1, "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})",
       "props[0].size: "},
      {R"({"props": [{"shape": "box", "size": 1, "path": {"type": "zigzag"}}]})", "props[0].path.type: "},
      {R"({"props": [{"shape": "box", "size": 1, "path": {"type": "circle", "center": [0,0,0]}}]})",
       "props[0].path.radius: "},
      {R"({"props": [{"shape": "box", "size": 1, "path": {"type": "line", "from": [0,0,0], "to": [1,0,0], "speed": 0}}]})",
       "props[0].path.speed: "},
      {R"({"props": [{"shape": "box", "size": 1, "path": {"type": "line", "from": [0,0,0], "to": [1e9,0,0]}}]})",
       "props[0].path.to: "},
      {R"({"movers": [{"node": true, "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})", "movers[0].node: "},
      {R"({"animations": "yes"})", "animations: "},
  };
  for (const auto& [text, expect] : cases) {
    Shot shot;
    const Status st = tsao::harness::parseShot(text, "shot.json", shot);
    EXPECT_EQ(st.code(), tsao::ErrorCode::MalformedData) << text << "\n  -> " << st.message();
    EXPECT_NE(st.message().find(expect), std::string::npos) << text << "\n  -> " << st.message();
  }
}

TEST(Shot, PathsMoveAsDocumented) {
  tsao::harness::ShotPath line;
  line.from = {0, 0, 0};
  line.to = {2, 0, 0};
  line.speed = 1.0f;
  // Back and forth: at 1 m/s the far end at 2 s, back at the start at 4 s.
  EXPECT_NEAR(line.transform(1.0, 30, 0)[3].x, 1.0f, 1e-6f);
  EXPECT_NEAR(line.transform(3.0, 30, 0)[3].x, 1.0f, 1e-6f);
  EXPECT_NEAR(line.transform(4.0, 30, 0)[3].x, 0.0f, 1e-5f);
  // A rolling ball of radius 0.5 has turned by distance / radius = 2 rad after 1 m.
  const glm::mat4 rolled = line.transform(1.0, 30, 0.5f);
  const float angle = std::atan2(rolled[0][1], rolled[0][0]);  // about z: cross(up, +x) = -z
  EXPECT_NEAR(std::abs(angle), 2.0f, 1e-4f);
  tsao::harness::ShotPath circle;
  circle.kind = tsao::harness::ShotPath::Kind::Circle;
  circle.center = {1, 0, 1};
  circle.radius = 2.0f;
  circle.degreesPerSecond = 90.0f;
  const glm::vec3 at = glm::vec3(circle.transform(1.0, 30, 0)[3]);  // a quarter turn from +x
  EXPECT_NEAR(at.x, 1.0f, 1e-5f);
  EXPECT_NEAR(at.z, 3.0f, 1e-5f);
  tsao::harness::ShotPath keys;
  keys.kind = tsao::harness::ShotPath::Kind::Keys;
  keys.keys = {{0, {0, 0, 0}}, {10, {10, 0, 0}}};
  EXPECT_NEAR(keys.transform(5.0 / 30.0, 30, 0)[3].x, 5.0f, 1e-4f);
  EXPECT_NEAR(keys.transform(2.0, 30, 0)[3].x, 10.0f, 1e-6f);  // held after the last key
}

TEST(Shot, KeyedCameraCutsPropsAndRadiusReachTheFrames) {
  const fs::path shot = writeFile("hall_shot.json", R"({
    "frames": 6, "radius": 0.75,
    "camera": {"keys": [{"frame": 0, "eye": [0, 1.6, 4], "target": [0, 1, 0]},
                        {"frame": 2, "eye": [2, 1.6, 4], "target": [0, 1, 0]},
                        {"frame": 4, "eye": [-3, 1.6, 0], "target": [0, 1, -4], "cut": true}]},
    "props": [{"shape": "box", "size": 0.6, "path": {"type": "line", "from": [-1, 0.3, 1], "to": [1, 0.3, 1]}}]
  })");
  tsao::harness::SourceSpec spec;
  spec.builtin = "hall";
  spec.shotFile = shot;
  std::unique_ptr<tsao::harness::FrameSource> source;
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, source)) << tsao::harness::openFrameSource(spec, source).message();
  EXPECT_EQ(source->defaultFrameCount(), 6);
  EXPECT_EQ(source->effectRadius().value_or(0.0f), 0.75f);
  tsao::harness::GBuffer gb;
  std::vector<bool> cuts;
  std::vector<glm::vec3> eyes;
  for (int f = 0; f < 6; ++f) {
    ASSERT_TRUE(source->frame(f, 64, 36, gb));
    cuts.push_back(gb.camera.resetHistory);
    eyes.emplace_back(glm::inverse(gb.camera.view)[3]);
  }
  EXPECT_EQ(cuts, (std::vector<bool>{true, false, false, false, true, false}));
  EXPECT_NEAR(eyes[1].x, 1.0f, 1e-5f);  // halfway between the first two keys
  EXPECT_NEAR(eyes[3].x, 2.0f, 1e-5f);  // held into the cut
  EXPECT_NEAR(eyes[4].x, -3.0f, 1e-5f);
  // The hall's own two movers, and the prop.
  EXPECT_EQ(gb.moverTransforms.size(), 3u);
}

TEST(Shot, ACameraThatSeesNothingOrSitsInsideGeometryIsAnError) {
  const fs::path away =
      writeFile("away.json", R"({"camera": {"keys": [{"frame": 0, "eye": [0, 100, 0], "target": [0, 200, 0]}]}})");
  tsao::harness::SourceSpec spec;
  spec.shotFile = away;
  std::unique_ptr<tsao::harness::FrameSource> source;
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, source));
  tsao::harness::GBuffer gb;
  Status st = source->frame(0, 32, 18, gb);
  EXPECT_EQ(st.code(), tsao::ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("frame 0: "), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("(0, 100, 0)"), std::string::npos) << st.message();  // names the camera
  // Inside a pillar of the hall (x = -4.5, z = -2.5).
  const fs::path inside = writeFile(
      "inside.json", R"({"camera": {"keys": [{"frame": 0, "eye": [-4.5, 1.5, -2.5], "target": [0, 1, 0]}]}})");
  spec.shotFile = inside;
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, source));
  st = source->frame(0, 32, 18, gb);
  EXPECT_EQ(st.code(), tsao::ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("frame 0: the camera at (-4.5, 1.5, -2.5)"), std::string::npos) << st.message();
}

TEST(Shot, MoversAndFileCamerasMustExist) {
  tsao::test::GltfBuilder b;
  auto [pos, idx] = b.cube();
  b.node({{"mesh", b.mesh(pos, idx)}, {"name", "Crate"}});
  const fs::path file = b.writeText(fs::path(TSAO_TEST_TMP) / "shots" / "crate.gltf");
  tsao::harness::SourceSpec spec;
  spec.sceneFile = file;
  std::unique_ptr<tsao::harness::FrameSource> source;
  spec.shotFile = writeFile(
      "mover.json", R"({"movers": [{"node": "Barrel", "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})");
  Status st = tsao::harness::openFrameSource(spec, source);
  EXPECT_EQ(st.code(), tsao::ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("mover.json: movers[0]: "), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("'Barrel'"), std::string::npos) << st.message();
  spec.shotFile = writeFile("filecam.json", R"({"camera": {"file_camera": 2}})");
  st = tsao::harness::openFrameSource(spec, source);
  EXPECT_EQ(st.code(), tsao::ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("camera.file_camera: "), std::string::npos) << st.message();
  // A named mover moves: its node becomes a moving object.
  spec.shotFile =
      writeFile("crate.json", R"({"camera": {"orbit": {"center": [0.5, 0.5, 0.5], "radius": 4, "height": 2}},
    "movers": [{"node": "Crate", "path": {"type": "line", "from": [0,0,0], "to": [1,0,0]}}]})");
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, source)) << tsao::harness::openFrameSource(spec, source).message();
  EXPECT_EQ(source->description()["scene"]["moving_objects"], 1);
  // No "props" key: the default ball rolls too; "props": [] means none.
  EXPECT_EQ(source->description()["shot"]["props"].size(), 1u);
  spec.shotFile = writeFile("noprops.json", R"({"props": []})");
  std::unique_ptr<tsao::harness::FrameSource> bare;
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, bare));
  EXPECT_TRUE(bare->description()["shot"]["props"].empty());
  tsao::harness::GBuffer gb;
  ASSERT_TRUE(source->frame(0, 48, 27, gb));
  ASSERT_TRUE(source->frame(3, 48, 27, gb));
  EXPECT_GT(std::count(gb.moving.begin(), gb.moving.end(), 1), 10);
}

}  // namespace
