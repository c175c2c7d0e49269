#include "viewer/renderer.h"

#include "shared/dispatch.h"
#include "viewer/raster_pipelines.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>

#include <fmt/format.h>
#include <glm/gtc/matrix_inverse.hpp>

namespace tsao::viewer {
namespace {

constexpr VkFormat kAoFormat = VK_FORMAT_R16_SFLOAT;
constexpr VkFormat kTermsFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kBentFormat = VK_FORMAT_R16G16_SNORM;  // tsao's bent normal output (tsao/vulkan.h)
constexpr VkFormat kPictureFormat = VK_FORMAT_R8G8B8A8_UNORM;
// Frame start, after the G-buffer, after the second layer (at once without one), after A, after
// B, end.
constexpr std::uint32_t kStamps = 6;

// One mesh flattened for drawing: three vertices a triangle, each with the triangle's normal.
std::vector<float> flatVertices(const harness::Mesh& mesh) {
  std::vector<float> v;
  v.reserve(mesh.triangles.size() * 18);
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::vec3 a = mesh.positions[t.x];
    const glm::vec3 b = mesh.positions[t.y];
    const glm::vec3 c = mesh.positions[t.z];
    glm::vec3 n = glm::cross(b - a, c - a);
    const float len = glm::length(n);
    n = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
    for (const glm::vec3& p : {a, b, c}) {
      v.insert(v.end(), {p.x, p.y, p.z, n.x, n.y, n.z});
    }
  }
  return v;
}

}  // namespace

const std::vector<std::string_view>& viewModeNames() {
  static const std::vector<std::string_view> names = {"shaded",
                                                      "ao",
                                                      "raw-ao",
                                                      "depth-similarity",
                                                      "velocity-similarity",
                                                      "samples-similarity",
                                                      "similarity",
                                                      "moving-bit",
                                                      "mip-level",
                                                      "normals",
                                                      "motion",
                                                      "moving-mask",
                                                      "bent-normals"};
  return names;
}

bool parseViewMode(std::string_view name, ViewMode& out) {
  const auto& names = viewModeNames();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    return false;
  }
  out = static_cast<ViewMode>(it - names.begin());
  return true;
}

std::string viewUnavailable(ViewMode mode, const Settings& a) {
  if (mode == ViewMode::BentNormals && !slicedEstimator(a.estimator)) {
    return fmt::format(
        "the bent-normals view shows configuration A's bent normals, which only the horizon "
        "estimators estimate: A has estimator {}; set it to gtao or bitmask",
        getSetting(a, "estimator"));
  }
  return {};
}

bool viewNeedsDebugImages(ViewMode m) {
  return m == ViewMode::RawAo || m == ViewMode::DepthSimilarity || m == ViewMode::VelocitySimilarity ||
         m == ViewMode::SamplesSimilarity || m == ViewMode::Similarity || m == ViewMode::MipLevel;
}

struct Renderer::Impl {
  harness::VulkanDevice& dev;
  RendererOptions options;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t width = 0;
  std::uint32_t height = 0;

  // Size-independent objects.
  RasterPipelines raster;  // the G-buffer's render pass and pipeline, the composite's
  VkQueryPool queries = VK_NULL_HANDLE;
  PFN_vkCmdPushDescriptorSetKHR pushDescriptors = nullptr;
  double timestampMs = 0;  // milliseconds per timestamp tick
  vk::Context* ctxA = nullptr;
  vk::Context* ctxB = nullptr;

  // The scene: one vertex buffer per object (0: the static mesh, i + 1: mover i).
  struct Object {
    harness::DeviceBuffer vertices;
    std::uint32_t vertexCount = 0;
  };
  std::vector<Object> objects;
  std::vector<harness::DeviceBuffer> objectData;  // per slot, host-visible ObjectData per object

  // Size-dependent objects.
  harness::DeviceImage depth, motion, normals, mask, aoA, aoB, terms, bent, picture;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  harness::DeviceImage second;  // the second depth layer (RendererOptions::layerSeparation)
  VkFramebuffer layerFramebuffer = VK_NULL_HANDLE;
  VkImageView rawAoView = VK_NULL_HANDLE;  // views of tsao A's internal images (debug views)
  VkImageView cszView = VK_NULL_HANDLE;
  std::vector<bool> slotRecorded;
  std::vector<bool> slotHadB;
  bool historyReset = true;
  // The resolution each tsao context was resized for (its settings' resolution; record resizes
  // when a frame's settings change it).
  Resolution resolutionA = Resolution::Full;
  Resolution resolutionB = Resolution::Full;

  explicit Impl(harness::VulkanDevice& d) : dev(d), device(d.device()) {}

  ~Impl() {
    if (device == VK_NULL_HANDLE) {
      return;
    }
    vkDeviceWaitIdle(device);
    destroySized();
    destroyScene();
    vk::destroyContext(ctxA);
    vk::destroyContext(ctxB);
    if (queries) vkDestroyQueryPool(device, queries, nullptr);
    raster.destroy(device);
  }

  bool reversed() const { return options.convention != harness::DepthConvention::Standard; }
  float farDepth() const { return reversed() ? 0.0f : 1.0f; }

  // --- creation ---------------------------------------------------------------------------

  Status create() {
    const VkFormatFeatureFlags depthFeatures =
        VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    if (!harness::isDepthFormat(options.depthFormat) || !dev.supportsFormat(options.depthFormat, depthFeatures)) {
      return Status::error(ErrorCode::Device,
                           fmt::format("depth format {}: {} cannot use it as a sampled depth attachment",
                                       static_cast<int>(options.depthFormat), dev.deviceName()));
    }
    if (options.framesInFlight < 1 || options.framesInFlight > 4) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("frames in flight {}: must be 1 to 4", options.framesInFlight));
    }
    pushDescriptors =
        reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(vkGetDeviceProcAddr(device, "vkCmdPushDescriptorSetKHR"));
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(dev.physicalDevice(), &props);
    timestampMs = static_cast<double>(props.limits.timestampPeriod) * 1e-6;
    if (Status st = raster.create(device, options.depthFormat, reversed()); !st) {
      return st;
    }
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = kStamps * static_cast<std::uint32_t>(options.framesInFlight);
    if (VkResult r = vkCreateQueryPool(device, &qi, nullptr, &queries); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateQueryPool"));
    }
    slotRecorded.assign(static_cast<std::size_t>(options.framesInFlight), false);
    slotHadB.assign(static_cast<std::size_t>(options.framesInFlight), false);
    vk::ContextCreateInfo info;
    info.instance = dev.instance();
    info.physicalDevice = dev.physicalDevice();
    info.device = device;
    info.queueFamilyIndex = dev.queueFamily();
    info.bentNormals = true;  // A's, for the bent-normals view and for settings that ask for them
    info.secondLayer = options.layerSeparation > 0.0f;
    if (Status st = vk::createContext(info, &ctxA); !st) {
      return st;
    }
    info.bentNormals = false;  // B's are never shown (record)
    return vk::createContext(info, &ctxB);
  }

  // --- the scene ----------------------------------------------------------------------------

  void destroyScene() {
    for (Object& o : objects) {
      dev.destroyBuffer(o.vertices);
    }
    objects.clear();
    for (harness::DeviceBuffer& b : objectData) {
      dev.destroyBuffer(b);
    }
    objectData.clear();
  }

  Status setScene(const harness::Scene& scene) {
    vkDeviceWaitIdle(device);
    destroyScene();
    std::vector<const harness::Mesh*> meshes = {&scene.staticMesh};
    for (const harness::MovingObject& m : scene.movers) {
      meshes.push_back(&m.mesh);
    }
    for (const harness::Mesh* mesh : meshes) {
      Object o;
      const std::vector<float> v = flatVertices(*mesh);
      o.vertexCount = static_cast<std::uint32_t>(v.size() / 6);
      if (!v.empty()) {
        if (Status st = dev.createBuffer(v.size() * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, false, o.vertices,
                                         v.data());
            !st) {
          return st;
        }
      }
      objects.push_back(o);
    }
    for (int s = 0; s < options.framesInFlight; ++s) {
      harness::DeviceBuffer b;
      if (Status st =
              dev.createBuffer(objects.size() * sizeof(ObjectData), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, b);
          !st) {
        return st;
      }
      objectData.push_back(b);
    }
    historyReset = true;
    return {};
  }

  // --- size-dependent objects ---------------------------------------------------------------

  void destroySized() {
    for (harness::DeviceImage* im : {&depth, &motion, &normals, &mask, &aoA, &aoB, &terms, &bent, &picture, &second}) {
      if (im->image) {
        dev.destroyImage(*im);
      }
    }
    if (framebuffer) vkDestroyFramebuffer(device, framebuffer, nullptr);
    if (layerFramebuffer) vkDestroyFramebuffer(device, layerFramebuffer, nullptr);
    layerFramebuffer = VK_NULL_HANDLE;
    if (rawAoView) vkDestroyImageView(device, rawAoView, nullptr);
    if (cszView) vkDestroyImageView(device, cszView, nullptr);
    framebuffer = VK_NULL_HANDLE;
    rawAoView = VK_NULL_HANDLE;
    cszView = VK_NULL_HANDLE;
  }

  Status view(VkImage image, VkFormat format, VkImageView& out) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    if (VkResult r = vkCreateImageView(device, &vi, nullptr, &out); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateImageView"));
    }
    return {};
  }

  Status resize(std::uint32_t w, std::uint32_t h) {
    if (w == 0 || h == 0) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("viewer size {}x{}: width and height must be positive", w, h));
    }
    vkDeviceWaitIdle(device);
    destroySized();
    const VkImageUsageFlags attach = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
    struct Spec {
      harness::DeviceImage* image;
      VkFormat format;
      VkImageUsageFlags usage;
      VkImageLayout layout;
    };
    const Spec specs[] = {
        {&depth, options.depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
         VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL},
        {&motion, kMotionFormat, attach, ro},
        {&normals, kNormalFormat, attach, ro},
        {&mask, kMaskFormat, attach, ro},
        {&aoA, kAoFormat, VK_IMAGE_USAGE_STORAGE_BIT, gen},
        {&aoB, kAoFormat, VK_IMAGE_USAGE_STORAGE_BIT, gen},
        {&terms, kTermsFormat, VK_IMAGE_USAGE_STORAGE_BIT, gen},
        {&bent, kBentFormat, VK_IMAGE_USAGE_STORAGE_BIT, gen},
        {&picture, kPictureFormat, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
    };
    // A's debug terms have its pipeline's size (tsao/vulkan.h); the G-buffer covers the guard
    // band too (RendererOptions::band), tsao's outputs and the picture the inner rect.
    const std::uint32_t shift = resolutionA == Resolution::Half ? 1 : 0;
    const auto band = static_cast<std::uint32_t>(options.band);
    const std::uint32_t gw = w + 2 * band;
    const std::uint32_t gh = h + 2 * band;
    for (const Spec& s : specs) {
      const bool gbuffer = s.image == &depth || s.image == &motion || s.image == &normals || s.image == &mask;
      const std::uint32_t iw = s.image == &terms ? (w + shift) >> shift : (gbuffer ? gw : w);
      const std::uint32_t ih = s.image == &terms ? (h + shift) >> shift : (gbuffer ? gh : h);
      if (Status st = dev.createImage(iw, ih, s.format, s.usage, s.layout, *s.image); !st) {
        return st;
      }
    }
    const VkImageView views[4] = {motion.view, normals.view, mask.view, depth.view};
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = raster.renderPass;
    fi.attachmentCount = 4;
    fi.pAttachments = views;
    fi.width = gw;
    fi.height = gh;
    fi.layers = 1;
    if (VkResult r = vkCreateFramebuffer(device, &fi, nullptr, &framebuffer); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateFramebuffer"));
    }
    if (options.layerSeparation > 0.0f) {  // the second depth layer's attachment and framebuffer
      if (Status st = dev.createImage(gw, gh, options.depthFormat,
                                      VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                      VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL, second);
          !st) {
        return st;
      }
      VkFramebufferCreateInfo li = fi;
      li.renderPass = raster.layerPass;
      li.attachmentCount = 1;
      li.pAttachments = &second.view;
      if (VkResult r = vkCreateFramebuffer(device, &li, nullptr, &layerFramebuffer); r != VK_SUCCESS) {
        return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateFramebuffer"));
      }
    }
    const OutputRect rect = guardBandRect(static_cast<int>(w), static_cast<int>(h), options.band);
    if (Status st = ctxA->resize(gw, gh, resolutionA, rect); !st) {
      return st;
    }
    if (Status st = ctxB->resize(gw, gh, resolutionB, rect); !st) {
      return st;
    }
    if (Status st = view(ctxA->rawAoImage(), VK_FORMAT_R16G16B16A16_SFLOAT, rawAoView); !st) {
      return st;
    }
    if (Status st = view(ctxA->cszImage(), VK_FORMAT_R32_SFLOAT, cszView); !st) {
      return st;
    }
    width = w;
    height = h;
    std::fill(slotRecorded.begin(), slotRecorded.end(), false);
    historyReset = true;
    return {};
  }

  // --- a frame ------------------------------------------------------------------------------

  vk::ImageRef ref(const harness::DeviceImage& im, VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED) const {
    vk::ImageRef r{im.view, im.format, im.width, im.height};
    r.layout = layout;
    return r;
  }

  void writeObjects(int slot, const harness::FrameState& s) {
    writeObjectData(static_cast<ObjectData*>(objectData[static_cast<std::size_t>(slot)].mapped), objects.size(), s);
  }

  // The frame's raster passes (raster_record.cpp): what they draw, and into what.
  RasterFrame rasterFrame(int slot) const {
    RasterFrame f;
    f.width = width + 2 * static_cast<std::uint32_t>(options.band);  // with the guard band
    f.height = height + 2 * static_cast<std::uint32_t>(options.band);
    f.objectData = objectData[static_cast<std::size_t>(slot)].buffer;
    for (const Object& o : objects) {
      f.objects.push_back({o.vertices.buffer, o.vertexCount});
    }
    f.farDepth = farDepth();
    f.pushDescriptors = pushDescriptors;
    return f;
  }

  void recordComposite(VkCommandBuffer cmd, const FrameRequest& rq) {
    // tsao's record() ends with a barrier that makes its output visible to every later stage;
    // its internal images (raw AO, CSZ) are read here too, so one more compute-to-compute
    // barrier covers those. The picture's previous reader was a transfer (copy or blit).
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    // The picture: from the transfer source layout the last frame left it in (its contents are
    // not needed: every texel is written) to GENERAL for the composite's stores.
    VkImageMemoryBarrier ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    ib.srcAccessMask = 0;
    ib.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    ib.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    ib.newLayout = VK_IMAGE_LAYOUT_GENERAL;
    ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    ib.image = picture.image;
    ib.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0, nullptr, 1, &ib);
    auto storage = [](VkImageView v) { return VkDescriptorImageInfo{VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL}; };
    auto sampled = [](VkImageView v, VkImageLayout l) { return VkDescriptorImageInfo{VK_NULL_HANDLE, v, l}; };
    const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    const std::array<VkDescriptorImageInfo, 11> infos = {
        storage(picture.view),
        storage(aoA.view),
        storage(rq.b != nullptr ? aoB.view : aoA.view),
        sampled(normals.view, ro),
        sampled(depth.view, VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL),
        storage(terms.view),
        storage(rawAoView),
        storage(cszView),
        sampled(mask.view, ro),
        sampled(motion.view, ro),
        storage(bent.view),
    };
    std::array<VkWriteDescriptorSet, 11> writes{};
    for (std::size_t i = 0; i < writes.size(); ++i) {
      writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[i].dstBinding = static_cast<std::uint32_t>(i);
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = infos[i].imageLayout == VK_IMAGE_LAYOUT_GENERAL ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE
                                                                                 : VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
      writes[i].pImageInfo = &infos[i];
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, raster.compositePipeline);
    pushDescriptors(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, raster.compositeLayout, 0,
                    static_cast<std::uint32_t>(writes.size()), writes.data());
    const bool halfA = resolutionA == Resolution::Half;
    const CompositePush push{static_cast<std::int32_t>(rq.view),
                             rq.b != nullptr ? rq.split : static_cast<std::int32_t>(width),
                             farDepth(),
                             static_cast<float>(rq.a.mipLevels),
                             halfA ? 1 : 0,
                             options.band,
                             halfA ? (options.band + 1) / 2 : options.band};  // ceil(band / 2): frameLayout
    vkCmdPushConstants(cmd, raster.compositeLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
    constexpr auto g = static_cast<std::uint32_t>(shader::TSAO_GROUP_SIZE);  // composite.comp's workgroup
    vkCmdDispatch(cmd, (width + g - 1) / g, (height + g - 1) / g, 1);
    // The picture goes to a transfer next (the swapchain blit, or a copy to the host).
    ib.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    ib.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    ib.oldLayout = VK_IMAGE_LAYOUT_GENERAL;
    ib.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &ib);
  }

  Status record(VkCommandBuffer cmd, const FrameRequest& rq) {
    if (width == 0 || objects.empty()) {
      return Status::error(ErrorCode::InvalidArgument, "viewer: record before resize() and setScene()");
    }
    if (rq.slot < 0 || rq.slot >= options.framesInFlight) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("viewer: slot {} is out of range [0, {})", rq.slot, options.framesInFlight));
    }
    // A change of resolution reallocates tsao's images (and A's debug images), as a quality
    // change does in an engine: before anything is recorded, waiting for the frames in flight.
    const Resolution wantB = rq.b != nullptr ? rq.b->resolution : resolutionB;
    if (rq.a.resolution != resolutionA || wantB != resolutionB) {
      resolutionA = rq.a.resolution;
      resolutionB = wantB;
      if (Status st = resize(width, height); !st) {
        return st;
      }
    }
    // Pipelines folded for the settings (a no-op unless a setting that chooses code changed;
    // then it compiles here, in the frame of the change, as an engine's settings menu would).
    if (Status st = ctxA->prepare(rq.a); !st) {
      return st.within("configuration A");
    }
    if (rq.b != nullptr) {
      if (Status st = ctxB->prepare(*rq.b); !st) {
        return st.within("configuration B");
      }
    }
    // With a guard band the G-buffer is rendered, and tsao handed, the wider view's projections.
    harness::FrameState state = rq.state;
    if (options.band > 0) {
      const OutputRect rect = guardBandRect(static_cast<int>(width), static_cast<int>(height), options.band);
      const int gw = static_cast<int>(width) + 2 * options.band;
      const int gh = static_cast<int>(height) + 2 * options.band;
      state.camera.projection = inputProjection(state.camera.projection, rect, gw, gh);
      state.camera.prevProjection = inputProjection(state.camera.prevProjection, rect, gw, gh);
    }
    writeObjects(rq.slot, state);
    const std::uint32_t q0 = static_cast<std::uint32_t>(rq.slot) * kStamps;
    vkCmdResetQueryPool(cmd, queries, q0, kStamps);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries, q0);
    const RasterFrame frame = rasterFrame(rq.slot);
    recordGBufferPass(cmd, raster, frame, framebuffer);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q0 + 1);
    const bool layer = options.layerSeparation > 0.0f;
    if (layer) {
      recordLayerPass(cmd, raster, frame, layerFramebuffer, depth.view, state.camera.projection,
                      options.layerSeparation);
    }
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q0 + 2);

    // A with bent normals where the view shows them; B never writes them (it has no image for
    // them, and its output is the same either way).
    if (std::string why = viewUnavailable(rq.view, rq.a); !why.empty()) {
      return Status::error(ErrorCode::InvalidSetting, why);
    }
    Settings a = rq.a;
    a.bentNormals = a.bentNormals || rq.view == ViewMode::BentNormals;
    std::optional<Settings> b;
    if (rq.b != nullptr) {
      b = *rq.b;
      b->bentNormals = false;
    }
    FrameCamera camera = state.camera;
    camera.resetHistory = camera.resetHistory || historyReset;
    vk::FrameImages images;
    images.depth = ref(depth, VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL);
    images.motion = ref(motion);
    images.movingMask = ref(mask);
    if (options.normals) {
      images.normals = ref(normals);
    }
    if (layer) {
      images.secondDepth = ref(second, VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL);
    }
    images.output = ref(aoA);
    if (viewNeedsDebugImages(rq.view)) {
      images.terms = ref(terms);
    }
    if (a.bentNormals) {
      images.bentNormals = ref(bent);
    }
    if (Status st = ctxA->record(cmd, a, camera, images); !st) {
      return st.within("configuration A");
    }
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q0 + 3);
    if (rq.b != nullptr) {
      images.output = ref(aoB);
      images.terms = vk::ImageRef{};
      images.bentNormals = vk::ImageRef{};
      if (Status st = ctxB->record(cmd, *b, camera, images); !st) {
        return st.within("configuration B");
      }
    }
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q0 + 4);
    recordComposite(cmd, rq);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q0 + 5);
    slotRecorded[static_cast<std::size_t>(rq.slot)] = true;
    slotHadB[static_cast<std::size_t>(rq.slot)] = rq.b != nullptr;
    historyReset = false;
    return {};
  }

  Status readTimes(int slot, FrameTimes& out) {
    out = FrameTimes{};
    if (slot < 0 || slot >= options.framesInFlight || !slotRecorded[static_cast<std::size_t>(slot)]) {
      return Status::error(ErrorCode::InvalidArgument, "viewer: no frame recorded in that slot");
    }
    std::array<std::uint64_t, kStamps> t{};
    VkResult r = vkGetQueryPoolResults(device, queries, static_cast<std::uint32_t>(slot) * kStamps, kStamps, sizeof t,
                                       t.data(), sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT);
    if (r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkGetQueryPoolResults"));
    }
    auto ms = [&](int a, int b) { return static_cast<double>(t[b] - t[a]) * timestampMs; };
    out.gbuffer = ms(0, 1);
    out.layer = options.layerSeparation > 0.0f ? ms(1, 2) : 0.0;  // without: two stamps in a row
    out.tsaoA = ms(2, 3);
    out.tsaoB = ms(3, 4);
    out.composite = ms(4, 5);
    out.total = ms(0, 5);
    out.havePasses = ctxA->latestTimes(out.passesA);
    return {};
  }

  std::size_t liveObjects() const {
    std::size_t n = 0;
    for (const void* h :
         {static_cast<const void*>(raster.renderPass), static_cast<const void*>(raster.drawSetLayout),
          static_cast<const void*>(raster.drawLayout), static_cast<const void*>(raster.drawPipeline),
          static_cast<const void*>(raster.compositeSetLayout), static_cast<const void*>(raster.compositeLayout),
          static_cast<const void*>(raster.compositePipeline), static_cast<const void*>(queries),
          static_cast<const void*>(framebuffer), static_cast<const void*>(rawAoView),
          static_cast<const void*>(cszView)}) {
      n += h != nullptr ? 1 : 0;
    }
    for (const harness::DeviceImage* im : {&depth, &motion, &normals, &mask, &aoA, &aoB, &terms, &bent, &picture}) {
      n += im->image != VK_NULL_HANDLE ? 3 : 0;  // image, memory, view
    }
    for (const Object& o : objects) {
      n += o.vertices.buffer != VK_NULL_HANDLE ? 2 : 0;
    }
    n += 2 * objectData.size();
    return n;
  }
};

Renderer::Renderer() = default;
Renderer::~Renderer() = default;

Status Renderer::create(harness::VulkanDevice& device, const RendererOptions& options, std::unique_ptr<Renderer>& out) {
  std::unique_ptr<Renderer> r(new Renderer());
  r->impl_ = std::make_unique<Impl>(device);
  r->impl_->options = options;
  if (Status st = r->impl_->create(); !st) {
    return st;
  }
  out = std::move(r);
  return {};
}

Status Renderer::setScene(const harness::Scene& scene) { return impl_->setScene(scene); }
Status Renderer::resize(std::uint32_t w, std::uint32_t h) { return impl_->resize(w, h); }
std::uint32_t Renderer::width() const { return impl_->width; }
std::uint32_t Renderer::height() const { return impl_->height; }
Status Renderer::record(VkCommandBuffer cmd, const FrameRequest& request) { return impl_->record(cmd, request); }
Status Renderer::readTimes(int slot, FrameTimes& out) { return impl_->readTimes(slot, out); }
const harness::DeviceImage& Renderer::picture() const { return impl_->picture; }
const harness::DeviceImage& Renderer::depth() const { return impl_->depth; }
const harness::DeviceImage& Renderer::motion() const { return impl_->motion; }
const harness::DeviceImage& Renderer::normals() const { return impl_->normals; }
const harness::DeviceImage& Renderer::movingMask() const { return impl_->mask; }
const harness::DeviceImage& Renderer::aoA() const { return impl_->aoA; }
std::size_t Renderer::liveObjects() const { return impl_->liveObjects(); }

}  // namespace tsao::viewer
