// How an existing Vulkan application adds tsao: create the context once, record tsao into the
// frame's command buffer after the G-buffer pass, read (or use) the AO image, destroy.
//
// The "application" here is minimal: it owns an instance, a device with
// VK_KHR_push_descriptor, a compute queue, and a G-buffer that it fills from the CPU (a floor
// with a sphere on it) instead of rasterizing. Everything tsao needs is in the four numbered steps.
#include <tsao/vulkan.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

namespace {

#define CHECK(x)                                                                  \
  do {                                                                            \
    VkResult r_ = (x);                                                            \
    if (r_ != VK_SUCCESS) {                                                       \
      std::fprintf(stderr, "%s failed: VkResult %d\n", #x, static_cast<int>(r_)); \
      std::exit(1);                                                               \
    }                                                                             \
  } while (0)

struct App {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice gpu = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory{};
};

struct Texture {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

std::uint32_t memoryType(const App& app, std::uint32_t bits, VkMemoryPropertyFlags want) {
  for (std::uint32_t i = 0; i < app.memory.memoryTypeCount; ++i) {
    if ((bits & (1u << i)) && (app.memory.memoryTypes[i].propertyFlags & want) == want) {
      return i;
    }
  }
  std::fprintf(stderr, "no suitable memory type\n");
  std::exit(1);
}

App createApp() {
  App app;
  VkApplicationInfo ai{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  ai.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &ai;
  CHECK(vkCreateInstance(&ici, nullptr, &app.instance));
  std::uint32_t n = 1;
  VkResult r = vkEnumeratePhysicalDevices(app.instance, &n, &app.gpu);
  if ((r != VK_SUCCESS && r != VK_INCOMPLETE) || n == 0) {
    std::fprintf(stderr, "no Vulkan device (on Debian: apt-get install mesa-vulkan-drivers)\n");
    std::exit(1);
  }
  std::uint32_t families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(app.gpu, &families, nullptr);
  std::vector<VkQueueFamilyProperties> props(families);
  vkGetPhysicalDeviceQueueFamilyProperties(app.gpu, &families, props.data());
  while (app.family < families && !(props[app.family].queueFlags & VK_QUEUE_COMPUTE_BIT)) {
    ++app.family;
  }
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  q.queueFamilyIndex = app.family;
  q.queueCount = 1;
  q.pQueuePriorities = &priority;
  const char* extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};  // tsao needs this one
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &q;
  dci.enabledExtensionCount = 1;
  dci.ppEnabledExtensionNames = extensions;
  CHECK(vkCreateDevice(app.gpu, &dci, nullptr, &app.device));
  vkGetDeviceQueue(app.device, app.family, 0, &app.queue);
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = app.family;
  CHECK(vkCreateCommandPool(app.device, &pci, nullptr, &app.pool));
  vkGetPhysicalDeviceMemoryProperties(app.gpu, &app.memory);
  return app;
}

Texture createTexture(const App& app, std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage) {
  Texture t;
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {w, h, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage;
  CHECK(vkCreateImage(app.device, &ci, nullptr, &t.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(app.device, t.image, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = memoryType(app, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  CHECK(vkAllocateMemory(app.device, &mai, nullptr, &t.memory));
  CHECK(vkBindImageMemory(app.device, t.image, t.memory, 0));
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = t.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  CHECK(vkCreateImageView(app.device, &vi, nullptr, &t.view));
  return t;
}

void destroyTexture(const App& app, Texture& t) {
  vkDestroyImageView(app.device, t.view, nullptr);
  vkDestroyImage(app.device, t.image, nullptr);
  vkFreeMemory(app.device, t.memory, nullptr);
}

struct HostBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* data = nullptr;
};

HostBuffer createHostBuffer(const App& app, VkDeviceSize size) {
  HostBuffer b;
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = size;
  ci.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  CHECK(vkCreateBuffer(app.device, &ci, nullptr, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(app.device, b.buffer, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex =
      memoryType(app, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  CHECK(vkAllocateMemory(app.device, &mai, nullptr, &b.memory));
  CHECK(vkBindBufferMemory(app.device, b.buffer, b.memory, 0));
  CHECK(vkMapMemory(app.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.data));
  return b;
}

void barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
}

// The application's "G-buffer pass": hardware depth of a floor and a sphere seen from above.
std::vector<float> renderDepth(std::uint32_t w, std::uint32_t h, const glm::mat4& view, const glm::mat4& proj) {
  std::vector<float> depth(static_cast<std::size_t>(w) * h, 1.0f);
  const glm::mat4 invView = glm::inverse(view);
  const glm::vec3 eye(invView[3]);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      glm::vec2 ndc((x + 0.5f) / w * 2.0f - 1.0f, (y + 0.5f) / h * 2.0f - 1.0f);
      glm::vec3 dir = glm::mat3(invView) * glm::vec3(ndc.x / proj[0][0], ndc.y / proj[1][1], -1.0f);
      float t = dir.y < 0.0f ? -eye.y / dir.y : 1e9f;    // floor y = 0
      glm::vec3 oc = eye - glm::vec3(0.0f, 0.6f, 0.0f);  // sphere radius 0.6 on the floor
      float b = glm::dot(oc, dir);
      float c = glm::dot(oc, oc) - 0.36f;
      float a = glm::dot(dir, dir);
      float disc = b * b - a * c;
      if (disc > 0.0f) {
        t = std::min(t, (-b - std::sqrt(disc)) / a);
      }
      if (t < 1e8f) {  // t is the camera distance: the view-space direction has z = -1
        glm::vec4 clip = proj * glm::vec4(0.0f, 0.0f, -t, 1.0f);
        depth[static_cast<std::size_t>(y) * w + x] = clip.z / clip.w;
      }
    }
  }
  return depth;
}

// The application's own work before tsao: upload this frame's G-buffer (here: the same depth,
// no motion) and make the AO image writable.
void recordGBufferUpload(VkCommandBuffer cmd, const HostBuffer& staging, const Texture& depth, const Texture& motion,
                         const Texture& ao, const std::vector<float>& depthPixels, std::uint32_t w, std::uint32_t h) {
  std::memcpy(staging.data, depthPixels.data(), depthPixels.size() * sizeof(float));
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {w, h, 1};
  barrier(cmd, depth.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  vkCmdCopyBufferToImage(cmd, staging.buffer, depth.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  barrier(cmd, depth.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  barrier(cmd, motion.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  VkClearColorValue zero{};
  VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, motion.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &all);
  barrier(cmd, motion.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  barrier(cmd, ao.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL);
}

// The application's teardown: its images, its staging buffer, then the device and instance.
void destroyApp(App& app, std::initializer_list<Texture*> textures, HostBuffer& staging) {
  for (Texture* t : textures) {
    destroyTexture(app, *t);
  }
  vkDestroyBuffer(app.device, staging.buffer, nullptr);
  vkFreeMemory(app.device, staging.memory, nullptr);
  vkDestroyCommandPool(app.device, app.pool, nullptr);
  vkDestroyDevice(app.device, nullptr);
  vkDestroyInstance(app.instance, nullptr);
}

// The mean of a half-float image read back into `data`.
double meanOfHalfImage(const void* data, std::size_t pixels) {
  const auto* half = static_cast<const std::uint16_t*>(data);
  double sum = 0.0;
  for (std::size_t i = 0; i < pixels; ++i) {
    const std::uint16_t v = half[i];
    const int e = (v >> 10) & 31;
    const float m = static_cast<float>(v & 1023) / 1024.0f;
    sum += e == 0 ? std::ldexp(m, -14) : std::ldexp(1.0f + m, e - 15);
  }
  return sum / static_cast<double>(pixels);
}

}  // namespace

int main() {
  const std::uint32_t w = 320, h = 180;
  App app = createApp();

  // The application's images: depth and motion it renders, and an AO image for tsao to write.
  Texture depth =
      createTexture(app, w, h, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  Texture motion =
      createTexture(app, w, h, VK_FORMAT_R16G16_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  Texture ao =
      createTexture(app, w, h, VK_FORMAT_R16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  HostBuffer staging = createHostBuffer(app, static_cast<VkDeviceSize>(w) * h * 4);

  // 1. Create the context once: pipelines are built here, never per frame.
  tsao::vk::ContextCreateInfo info;
  info.instance = app.instance;
  info.physicalDevice = app.gpu;
  info.device = app.device;
  info.queueFamilyIndex = app.family;
  tsao::vk::Context* ctx = nullptr;
  if (tsao::Status st = tsao::vk::createContext(info, &ctx); !st) {
    std::fprintf(stderr, "tsao: %s\n", st.message().c_str());
    return 1;
  }
  // 2. Size its internal images (history, depth mips) to the frame; again on a resize.
  if (tsao::Status st = ctx->resize(w, h); !st) {
    std::fprintf(stderr, "tsao: %s\n", st.message().c_str());
    return 1;
  }

  tsao::Settings settings;  // documented defaults: 6 taps, temporal reprojection, blur
  // 3. Pipelines with the settings' code folded in (createContext already prepared the quality
  //    levels, the defaults among them; shown for settings of your own). Compiles: outside
  //    the frame loop, again when a setting changes. record() never compiles.
  if (tsao::Status st = ctx->prepare(settings); !st) {
    std::fprintf(stderr, "tsao: %s\n", st.message().c_str());
    return 1;
  }
  tsao::FrameCamera camera;
  camera.view = glm::lookAt(glm::vec3(0.0f, 2.0f, 3.0f), glm::vec3(0.0f, 0.3f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  camera.projection = glm::perspectiveRH_ZO(glm::radians(60.0f), float(w) / h, 0.1f, 50.0f);
  camera.projection[1][1] *= -1.0f;  // Vulkan: first row at NDC y = -1
  camera.prevView = camera.view;
  camera.prevProjection = camera.projection;
  const std::vector<float> depthPixels = renderDepth(w, h, camera.view, camera.projection);

  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = app.pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  CHECK(vkAllocateCommandBuffers(app.device, &cai, &cmd));

  double meanAo = 0.0;
  for (std::uint64_t frame = 0; frame < 8; ++frame) {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    CHECK(vkBeginCommandBuffer(cmd, &bi));
    recordGBufferUpload(cmd, staging, depth, motion, ao, depthPixels, w, h);

    // 4. Record tsao into the application's command buffer. It only records; barriers between
    //    its passes and around its inputs and output are its own.
    camera.frameIndex = frame;
    camera.resetHistory = frame == 0;
    tsao::vk::FrameImages images;
    images.depth = {depth.view, VK_FORMAT_R32_SFLOAT, w, h};
    images.motion = {motion.view, VK_FORMAT_R16G16_SFLOAT, w, h};
    images.output = {ao.view, VK_FORMAT_R16_SFLOAT, w, h};
    if (tsao::Status st = ctx->record(cmd, settings, camera, images); !st) {
      std::fprintf(stderr, "tsao: %s\n", st.message().c_str());
      return 1;
    }

    // The application reads the AO (a renderer would sample it in its lighting pass instead).
    barrier(cmd, ao.image, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {w, h, 1};
    vkCmdCopyImageToBuffer(cmd, ao.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &copy);
    CHECK(vkEndCommandBuffer(cmd));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    CHECK(vkQueueSubmit(app.queue, 1, &si, VK_NULL_HANDLE));
    CHECK(vkQueueWaitIdle(app.queue));

    tsao::vk::GpuFrameTimes times;
    const bool timed = ctx->latestTimes(times);  // an earlier frame's GPU times, never waiting
    meanAo = meanOfHalfImage(staging.data, static_cast<std::size_t>(w) * h);
    std::printf("frame %llu: mean AO %.3f", static_cast<unsigned long long>(frame), meanAo);
    if (timed) {
      std::printf(", GPU %.2f ms for frame %llu", times.passes.total,
                  static_cast<unsigned long long>(times.frameIndex));
    }
    std::printf("\n");
  }

  // 5. Destroy once the GPU is done with it.
  CHECK(vkDeviceWaitIdle(app.device));
  tsao::vk::destroyContext(ctx);
  destroyApp(app, {&depth, &motion, &ao}, staging);
  // A floor with a sphere is partly occluded: the mean must be clearly below 1 and above 0.
  return meanAo > 0.5 && meanAo < 0.999 ? 0 : 2;
}
