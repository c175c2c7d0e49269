// glTF 2.0 loading: geometry of every kind the spec allows, node trees, animations, cameras,
// and one clear error for each kind of broken file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "gltf_builder.h"
#include "harness/formats/gltf_document.h"
#include "harness/sources/frame_source.h"
#include "harness/sources/gltf_scene.h"

namespace {

namespace fs = std::filesystem;
using tsao::ErrorCode;
using tsao::Status;
using tsao::harness::GltfDocument;
using tsao::harness::GltfTrack;
using tsao::test::GltfBuilder;

fs::path tmpDir(const std::string& name) {
  fs::path p = fs::path(TSAO_TEST_TMP) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

Status parse(const GltfBuilder& b, GltfDocument& doc) {
  const std::string text = b.gltfText();
  return GltfDocument::parse(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "test.gltf", false, doc);
}

// The error of a file after `edit` changes its JSON.
Status errorOf(GltfBuilder b, const std::function<void(nlohmann::json&)>& edit) {
  edit(b.json());
  GltfDocument doc;
  return parse(b, doc);
}

GltfBuilder cubeFile() {
  GltfBuilder b;
  auto [pos, idx] = b.cube();
  b.node({{"mesh", b.mesh(pos, idx)}});
  return b;
}

TEST(Gltf, EveryTriangleModeAndIndexTypeGivesItsTriangles) {
  // Four vertices of a quad; each mode and index type must give two triangles.
  const std::vector<float> quad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  GltfBuilder b;
  const int pos = b.positions(quad);
  b.node({{"mesh", b.mesh(pos, b.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}), 4)}});
  b.node({{"mesh", b.mesh(pos, b.indices(std::vector<std::uint16_t>{0, 1, 3, 2}), 5)}});  // strip
  b.node({{"mesh", b.mesh(pos, b.indices(std::vector<std::uint32_t>{0, 1, 2, 3}), 6)}});  // fan
  b.node({{"mesh", b.mesh(pos, -1, 6)}});                                                 // no indices
  b.node({{"mesh", b.mesh(pos, -1, 1)}});                                                 // lines: skipped
  GltfDocument doc;
  ASSERT_TRUE(parse(b, doc)) << parse(b, doc).message();
  ASSERT_EQ(doc.meshes().size(), 5u);
  for (int m = 0; m < 4; ++m) {
    EXPECT_EQ(doc.meshes()[static_cast<std::size_t>(m)].triangles.size(), 2u) << "mesh " << m;
  }
  EXPECT_TRUE(doc.meshes()[4].triangles.empty());
  EXPECT_EQ(doc.triangleCount(), 8u);
  ASSERT_FALSE(doc.notes().empty());
  EXPECT_NE(doc.notes()[0].find("points or lines"), std::string::npos);
  // The strip keeps one winding: both triangles face +z, as the fan's do.
  for (int m : {1, 2}) {
    const auto& mesh = doc.meshes()[static_cast<std::size_t>(m)];
    for (const auto& t : mesh.triangles) {
      const glm::vec3 n =
          glm::cross(mesh.positions[t.y] - mesh.positions[t.x], mesh.positions[t.z] - mesh.positions[t.x]);
      EXPECT_GT(n.z, 0.0f) << "mesh " << m;
    }
  }
}

TEST(Gltf, StridedSparseAndQuantizedAccessorsReadTheRightValues) {
  GltfBuilder b;
  // Interleaved: position then a pad float, stride 16.
  const std::vector<float> interleaved = {0, 0, 0, 9, 2, 0, 0, 9, 0, 2, 0, 9};
  const int view = b.view(interleaved.data(), interleaved.size() * 4, 16);
  const int pos = b.accessor(view, 5126, 3, "VEC3");
  // Sparse: replaces vertex 2's position with (0, 0, 5).
  const std::vector<std::uint8_t> sparseIndex = {2};
  const std::vector<float> sparseValue = {0, 0, 5};
  const int iv = b.view(sparseIndex.data(), 1);
  const int vv = b.view(sparseValue.data(), 12);
  b.json()["accessors"][pos]["sparse"] = {
      {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5121}}}, {"values", {{"bufferView", vv}}}};
  b.node({{"mesh", b.mesh(pos)}});
  // Normalized unsigned shorts (KHR_mesh_quantization): 65535 is 1.0.
  const std::vector<std::uint16_t> q = {0, 0, 0, 65535, 0, 0, 0, 65535, 0, 0};
  const int qpos = b.accessor(b.view(q.data(), 9 * 2), 5123, 3, "VEC3");
  b.json()["accessors"][qpos]["normalized"] = true;
  b.node({{"mesh", b.mesh(qpos)}});
  b.json()["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.json()["extensionsRequired"] = {"KHR_mesh_quantization"};
  GltfDocument doc;
  ASSERT_TRUE(parse(b, doc)) << parse(b, doc).message();
  const auto& p = doc.meshes()[0].positions;
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1], glm::vec3(2, 0, 0));
  EXPECT_EQ(p[2], glm::vec3(0, 0, 5));
  const auto& qp = doc.meshes()[1].positions;
  EXPECT_EQ(qp[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(qp[2], glm::vec3(0, 1, 0));
}

TEST(Gltf, NodeTreesTransformsAndInstancingPlaceEveryCopy) {
  GltfBuilder b;
  auto [pos, idx] = b.cube();
  const int mesh = b.mesh(pos, idx);
  // A parent moved by +10 x (matrix) with two children sharing the mesh (TRS): one 2x scaled,
  // one at +5 z; and a third node with two GPU instances.
  const int a = b.node({{"mesh", mesh}, {"scale", {2, 2, 2}}}, false);
  const int c = b.node({{"mesh", mesh}, {"translation", {0, 0, 5}}}, false);
  b.node({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"children", {a, c}}});
  const std::vector<float> t = {0, 100, 0, 0, 200, 0};
  const int ta = b.floats(t, "VEC3", 3);
  b.node({{"mesh", mesh}, {"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", ta}}}}}}}});
  GltfDocument doc;
  ASSERT_TRUE(parse(b, doc)) << parse(b, doc).message();
  auto shared = std::make_shared<GltfDocument>(doc);
  tsao::harness::Scene scene;
  nlohmann::json info;
  ASSERT_TRUE(tsao::harness::buildGltfScene(shared, {}, scene, info));
  EXPECT_EQ(info["triangles"], 4 * 12);
  const auto [lo, hi] = tsao::harness::sceneBounds(scene);
  EXPECT_EQ(lo, glm::vec3(0, 0, 0));
  EXPECT_EQ(hi, glm::vec3(12, 201, 6));  // scaled child reaches x 12; instances y 201; the +5 z child z 6
  // Scale from a shot multiplies everything.
  tsao::harness::GltfSceneOptions o;
  o.scale = 0.5f;
  ASSERT_TRUE(tsao::harness::buildGltfScene(shared, o, scene, info));
  EXPECT_EQ(tsao::harness::sceneBounds(scene).second, glm::vec3(6, 100.5f, 3));
}

TEST(Gltf, AnimationSamplersInterpolateAsTheSpecSays) {
  GltfTrack linear;
  linear.times = {0, 1, 2};
  linear.values = {{0, 0, 0, 0}, {10, 0, 0, 0}, {10, 20, 0, 0}};
  EXPECT_EQ(linear.sample(0.5), glm::vec4(5, 0, 0, 0));
  EXPECT_EQ(linear.sample(1.5), glm::vec4(10, 10, 0, 0));
  EXPECT_EQ(linear.sample(-1.0), glm::vec4(0, 0, 0, 0));   // clamped before the first key
  EXPECT_EQ(linear.sample(9.0), glm::vec4(10, 20, 0, 0));  // and after the last
  GltfTrack step = linear;
  step.interpolation = GltfTrack::Interpolation::Step;
  EXPECT_EQ(step.sample(0.99), glm::vec4(0, 0, 0, 0));
  EXPECT_EQ(step.sample(1.0), glm::vec4(10, 0, 0, 0));
  // Cubic with zero tangents: the Hermite blend 3s^2 - 2s^3 (0.5 at the middle, 0.104 at 0.2).
  GltfTrack cubic;
  cubic.interpolation = GltfTrack::Interpolation::CubicSpline;
  cubic.times = {0, 1};
  cubic.values = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}};
  EXPECT_NEAR(cubic.sample(0.5).x, 0.5f, 1e-6f);
  EXPECT_NEAR(cubic.sample(0.2).x, 3 * 0.04f - 2 * 0.008f, 1e-6f);
  // Rotation: slerp between identity and 90 degrees about y gives 45 degrees at the middle.
  GltfTrack rot;
  rot.rotation = true;
  rot.times = {0, 1};
  const float s = std::sqrt(0.5f);
  rot.values = {{0, 0, 0, 1}, {0, s, 0, s}};
  const glm::vec4 q = rot.sample(0.5);
  EXPECT_NEAR(2.0f * std::acos(q.w), glm::radians(45.0f), 1e-5f);
}

TEST(Gltf, AnimatedNodesBecomeMovingObjectsWithMotion) {
  GltfBuilder b;
  auto [pos, idx] = b.cube();
  const int mesh = b.mesh(pos, idx);
  b.node({{"mesh", mesh}, {"translation", {-5, 0, -5}}, {"scale", {10, 0.1, 10}}});  // floor, static
  const int box = b.node({{"mesh", mesh}, {"name", "box"}});
  const std::vector<float> times = {0, 1};
  const std::vector<float> xs = {-1, 0.1f, -1, 1, 0.1f, -1};
  b.json()["animations"] = {{{"channels", {{{"sampler", 0}, {"target", {{"node", box}, {"path", "translation"}}}}}},
                             {"samplers",
                              {{{"input", b.floats(times, "SCALAR", 1)},
                                {"output", b.floats(xs, "VEC3", 3)},
                                {"interpolation", "LINEAR"}}}}}};
  b.json()["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.05}}}}};
  b.node({{"camera", 0}, {"translation", {0, 2, 4}}, {"rotation", {-0.2588f, 0, 0, 0.9659f}}});  // 30 deg down
  const fs::path file = b.writeText(tmpDir("gltf_anim") / "anim.gltf");
  tsao::harness::SourceSpec spec;
  spec.sceneFile = file;
  std::unique_ptr<tsao::harness::FrameSource> source;
  ASSERT_TRUE(tsao::harness::openFrameSource(spec, source)) << tsao::harness::openFrameSource(spec, source).message();
  const nlohmann::json d = source->description();
  EXPECT_EQ(d["scene"]["moving_objects"], 1);  // the animated box
  EXPECT_EQ(d["shot"]["props"].size(), 1u);    // and the default ball
  EXPECT_EQ(d["shot"]["camera"]["kind"], "file camera");
  tsao::harness::GBuffer gb;
  ASSERT_TRUE(source->frame(0, 96, 54, gb));
  ASSERT_TRUE(source->frame(1, 96, 54, gb));
  // Pixels on the box move (at 2 m/s along x: about 1/15 m a frame), the floor's do not.
  std::size_t movingWithMotion = 0;
  std::size_t staticStill = 0;
  for (std::size_t i = 0; i < gb.depth.size(); ++i) {
    if (gb.object[i] == 1 && gb.moving[i] != 0 && std::abs(gb.motion[i].x) > 1e-3f) {
      ++movingWithMotion;
    }
    if (gb.viewDepth[i] > 0.0f && gb.object[i] == 0 && glm::length(gb.motion[i]) < 1e-6f) {
      ++staticStill;
    }
  }
  EXPECT_GT(movingWithMotion, 20u);
  EXPECT_GT(staticStill, 500u);
}

TEST(Gltf, BinaryAndExternalBuffersLoadTheSameGeometry) {
  const GltfBuilder b = cubeFile();
  const fs::path dir = tmpDir("gltf_forms");
  GltfDocument fromBin;
  ASSERT_TRUE(GltfDocument::load(b.writeWithBin(dir, "cube"), fromBin));
  const std::vector<std::uint8_t> glb = b.glb();
  std::ofstream(dir / "cube.glb", std::ios::binary)
      .write(reinterpret_cast<const char*>(glb.data()), static_cast<std::streamsize>(glb.size()));
  GltfDocument fromGlb;
  ASSERT_TRUE(GltfDocument::load(dir / "cube.glb", fromGlb)) << GltfDocument::load(dir / "cube.glb", fromGlb).message();
  ASSERT_EQ(fromBin.meshes().size(), 1u);
  EXPECT_EQ(fromBin.meshes()[0].positions, fromGlb.meshes()[0].positions);
  EXPECT_EQ(fromBin.meshes()[0].triangles, fromGlb.meshes()[0].triangles);
  EXPECT_EQ(fromGlb.triangleCount(), 12u);
}

TEST(Gltf, BrokenFilesFailWithOneMessageNamingTheProblem) {
  const GltfBuilder good = cubeFile();
  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> edit;
    const char* expect;  // names the element and what is wrong with it
    ErrorCode code = ErrorCode::MalformedData;
  };
  const Case cases[] = {
      {"index out of range", [](auto& j) { j["accessors"][0]["count"] = 4; },
       "is 4, out of range (the primitive has 4 vertices)"},
      {"indices of the wrong type", [](auto& j) { j["meshes"][0]["primitives"][0]["indices"] = 0; },
       "type is VEC3, expected SCALAR"},
      {"accessor index", [](auto& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7; },
       "accessor 7 does not exist"},
      {"wrong accessor type", [](auto& j) { j["accessors"][0]["type"] = "VEC2"; }, "type is VEC2, expected VEC3"},
      {"component type", [](auto& j) { j["accessors"][0]["componentType"] = 5130; }, "not a glTF 2.0 component type"},
      {"count beyond the view", [](auto& j) { j["accessors"][0]["count"] = 80; },
       "need 960 bytes, but buffer view 0 has 96"},
      {"view beyond the buffer", [](auto& j) { j["bufferViews"][1]["byteLength"] = 5000; }, "lies outside buffer 0"},
      {"missing buffer", [](auto& j) { j["bufferViews"][0]["buffer"] = 3; }, "names buffer 3, which does not exist"},
      {"missing mesh", [](auto& j) { j["nodes"][0]["mesh"] = 4; }, "names mesh 4, which does not exist"},
      {"cycle",
       [](auto& j) {
         j["nodes"].push_back({{"children", {2}}});
         j["nodes"].push_back({{"children", {1}}});
       },
       "is its own ancestor"},
      {"self child", [](auto& j) { j["nodes"][0]["children"] = {0}; }, "node 0 is its own child"},
      {"two parents",
       [](auto& j) {
         j["nodes"].push_back({{"children", {0}}});
         j["nodes"].push_back({{"children", {0}}});
       },
       "node 0 has two parents"},
      {"no scene",
       [](auto& j) {
         j["scenes"] = nlohmann::json::array();
         j.erase("scene");
       },
       "has no scene to draw"},
      {"no triangles", [](auto& j) { j["meshes"][0]["primitives"][0]["mode"] = 0; },
       "no triangles to draw (1 primitive"},
      {"absurd matrix", [](auto& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1e300}; },
       "node 0 matrix has a NaN, infinite or absurd element"},
      {"short rotation",
       [](auto& j) {
         j["nodes"][0]["rotation"] = {0, 0, 1};
       },
       "node 0 rotation has 3 numbers"},
      {"version 1", [](auto& j) { j["asset"]["version"] = "1.0"; }, "glTF version '1.0' is not 2.x"},
      {"draco", [](auto& j) { j["extensionsRequired"] = {"KHR_draco_mesh_compression"}; }, "KHR_draco_mesh_compression",
       ErrorCode::Unsupported},
      {"unknown required extension", [](auto& j) { j["extensionsRequired"] = {"EXT_nonsense"}; },
       "requires extension EXT_nonsense", ErrorCode::Unsupported},
      {"strip of 3 indices not multiple", [](auto& j) { j["accessors"][1]["count"] = 35; }, "35 indices for TRIANGLES"},
      {"bad animation target",
       [](auto& j) {
         j["animations"] = {{{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
                             {"samplers", {{{"input", 1}, {"output", 0}}}}}};
       },
       "animation 0 channel 0 input: key times decrease at key 3"},
  };
  for (const Case& c : cases) {
    const Status st = errorOf(good, c.edit);
    EXPECT_EQ(st.code(), c.code) << c.what << ": " << st.message();
    EXPECT_NE(st.message().find("test.gltf: "), std::string::npos) << c.what << ": " << st.message();
    EXPECT_NE(st.message().find(c.expect), std::string::npos) << c.what << ": " << st.message();
  }
}

TEST(Gltf, NanOrInfinitePositionsAreRefused) {
  GltfBuilder b;
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, std::nanf(""), 1, 0};
  b.node({{"mesh", b.mesh(b.positions(p))}});
  GltfDocument doc;
  const Status st = parse(b, doc);
  EXPECT_EQ(st.code(), ErrorCode::MalformedData) << st.message();
  EXPECT_NE(st.message().find("POSITION"), std::string::npos) << st.message();
}

TEST(Gltf, MissingFilesAndExternalBuffersFromMemoryAreErrors) {
  GltfDocument doc;
  Status st = GltfDocument::load("/nonexistent/scene.glb", doc);
  EXPECT_EQ(st.code(), ErrorCode::Io) << st.message();
  EXPECT_NE(st.message().find("/nonexistent/scene.glb: "), std::string::npos) << st.message();
  st = GltfDocument::load(TSAO_TEST_TMP, doc);
  EXPECT_EQ(st.code(), ErrorCode::Unsupported) << st.message();
  EXPECT_NE(st.message().find(TSAO_TEST_TMP), std::string::npos) << st.message();
  // A .gltf whose .bin is missing.
  const fs::path dir = tmpDir("gltf_missing_bin");
  const fs::path file = cubeFile().writeWithBin(dir, "cube");
  fs::remove(dir / "cube.bin");
  st = GltfDocument::load(file, doc);
  EXPECT_EQ(st.code(), ErrorCode::MalformedData) << st.message();
  EXPECT_NE(st.message().find(file.string()), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("cube.bin"), std::string::npos) << st.message();
  // Parsing from memory never reads files.
  std::ifstream in(dir / "cube.gltf");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  st = GltfDocument::parse(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "mem.gltf", false, doc);
  EXPECT_FALSE(st);
}

}  // namespace
