#include "viewer/viewer.h"

#include <chrono>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "harness/io/file_bytes.h"
#include "harness/io/image_io.h"
#include "harness/run/configurations.h"

namespace tsao::viewer {
namespace {}  // namespace

Status ViewState::set(std::string_view name, std::string_view value, bool ofB) {
  if (ofB && !b) {
    return Status::error(ErrorCode::InvalidArgument, "no configuration B to set (give --compare)");
  }
  Settings& target = ofB ? *b : a;
  Settings changed = target;
  if (Status st = setSetting(changed, name, value); !st) {
    return st;
  }
  if (Status st = changed.validate(); !st) {
    return st;
  }
  target = changed;
  return {};
}

struct FrameLoop::Impl {
  std::unique_ptr<harness::VulkanDevice> device;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<harness::FrameSource> source;
  VkCommandPool pool = VK_NULL_HANDLE;
  struct Slot {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    harness::DeviceBuffer readback;
    int frame = -1;  // the frame in flight in this slot, -1: none
    bool copied = false;
  };
  std::vector<Slot> slots;

  ~Impl() {
    if (!device) {
      return;
    }
    VkDevice d = device->device();
    vkDeviceWaitIdle(d);
    for (Slot& s : slots) {
      if (s.fence) vkDestroyFence(d, s.fence, nullptr);
      device->destroyBuffer(s.readback);
    }
    if (pool) vkDestroyCommandPool(d, pool, nullptr);
    renderer.reset();
  }

  // The slot's host copy of the picture at the renderer's size (it may have been resized).
  Status allocateReadback(Slot& s) {
    const VkDeviceSize bytes = VkDeviceSize{renderer->width()} * renderer->height() * 4;
    if (s.readback.size == bytes) {
      return {};
    }
    device->destroyBuffer(s.readback);
    return device->createBuffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, s.readback);
  }

  // Waits for the slot's frame and hands out its picture and times.
  Status collect(Slot& s, int index, const Done& done) {
    if (s.frame < 0) {
      return {};
    }
    VkDevice d = device->device();
    if (VkResult r = vkWaitForFences(d, 1, &s.fence, VK_TRUE, UINT64_MAX); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkWaitForFences"));
    }
    FrameTimes times;
    if (Status st = renderer->readTimes(index, times); !st) {
      return st;
    }
    if (done) {
      std::vector<std::uint8_t> rgba;
      if (s.copied) {
        const auto* p = static_cast<const std::uint8_t*>(s.readback.mapped);
        rgba.assign(p, p + s.readback.size);
      }
      done(s.frame, rgba, times);
    }
    s.frame = -1;
    return {};
  }
};

FrameLoop::FrameLoop() : impl_(std::make_unique<Impl>()) {}
FrameLoop::~FrameLoop() = default;

Status FrameLoop::create(const ViewOptions& o, const std::vector<std::string>& instanceExtensions, bool swapchain,
                         std::unique_ptr<FrameLoop>& out) {
  std::unique_ptr<FrameLoop> loop(new FrameLoop());
  Impl& m = *loop->impl_;
  harness::VulkanDeviceOptions dopt;
  dopt.validation = o.validation;
  dopt.deviceIndex = o.deviceIndex;
  dopt.graphics = true;
  dopt.instanceExtensions = instanceExtensions;
  dopt.swapchain = swapchain;
  if (Status st = harness::VulkanDevice::create(dopt, m.device); !st) {
    return st;
  }
  if (Status st = Renderer::create(*m.device, o.renderer, m.renderer); !st) {
    return st;
  }
  if (Status st = loop->openScene(o.source); !st) {
    return st;
  }
  if (Status st = m.renderer->resize(static_cast<std::uint32_t>(o.width), static_cast<std::uint32_t>(o.height)); !st) {
    return st;
  }
  VkDevice d = m.device->device();
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = m.device->queueFamily();
  if (VkResult r = vkCreateCommandPool(d, &pci, nullptr, &m.pool); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateCommandPool"));
  }
  m.slots.resize(static_cast<std::size_t>(o.renderer.framesInFlight));
  for (Impl::Slot& s : m.slots) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = m.pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    if (VkResult r = vkAllocateCommandBuffers(d, &ai, &s.cmd); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkAllocateCommandBuffers"));
    }
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (VkResult r = vkCreateFence(d, &fi, nullptr, &s.fence); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateFence"));
    }
  }
  out = std::move(loop);
  return {};
}

harness::VulkanDevice& FrameLoop::device() { return *impl_->device; }
Renderer& FrameLoop::renderer() { return *impl_->renderer; }
const harness::Scene& FrameLoop::scene() const { return *impl_->source->scene(); }
int FrameLoop::shotFrames() const {
  const int n = impl_->source->defaultFrameCount();
  return n > 0 ? n : 96;
}
int FrameLoop::framesInFlight() const { return static_cast<int>(impl_->slots.size()); }
const std::vector<std::string>& FrameLoop::validationMessages() const { return impl_->device->validationMessages(); }

Status FrameLoop::openScene(const harness::SourceSpec& spec) {
  if (!spec.captureDir.empty()) {
    return Status::error(ErrorCode::InvalidArgument,
                         "tsao view renders scenes: a capture has no geometry to rasterize (use tsao run --capture)");
  }
  std::unique_ptr<harness::FrameSource> source;
  if (Status st = harness::openFrameSource(spec, source); !st) {
    return st;
  }
  if (source->scene() == nullptr) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("{}: not a scene", source->name()));
  }
  if (Status st = impl_->renderer->setScene(*source->scene()); !st) {
    return st;
  }
  impl_->source = std::move(source);
  return {};
}

Status FrameLoop::renderFrame(int slotIndex, int frame, const harness::FrameState& frameState, const ViewState& state,
                              const Done& done, const std::function<void(VkCommandBuffer)>& extra, VkSemaphore wait,
                              VkSemaphore signal) {
  Impl& m = *impl_;
  if (slotIndex < 0 || slotIndex >= framesInFlight()) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("viewer: slot {} is out of range", slotIndex));
  }
  Impl::Slot& s = m.slots[static_cast<std::size_t>(slotIndex)];
  if (Status st = m.collect(s, slotIndex, done); !st) {
    return st;
  }
  if (Status st = m.allocateReadback(s); !st) {
    return st;
  }
  VkDevice d = m.device->device();
  vkResetFences(d, 1, &s.fence);
  vkResetCommandBuffer(s.cmd, 0);
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(s.cmd, &bi);
  FrameRequest rq;
  rq.slot = slotIndex;
  rq.state = frameState;
  rq.a = state.a;
  rq.b = state.b ? &*state.b : nullptr;
  rq.split = static_cast<int>(state.split * static_cast<float>(m.renderer->width()));
  rq.view = state.view;
  if (Status st = m.renderer->record(s.cmd, rq); !st) {
    vkEndCommandBuffer(s.cmd);
    return st;
  }
  s.copied = static_cast<bool>(done);
  if (s.copied) {
    const harness::DeviceImage& pic = m.renderer->picture();
    harness::recordCopyToHost(s.cmd, pic.image, pic.format, pic.width, pic.height, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                              s.readback.buffer);
  }
  if (extra) {
    extra(s.cmd);
  }
  if (VkResult r = vkEndCommandBuffer(s.cmd); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, harness::vkFail(r, "vkEndCommandBuffer"));
  }
  const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = wait != VK_NULL_HANDLE ? 1 : 0;
  si.pWaitSemaphores = &wait;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  si.signalSemaphoreCount = signal != VK_NULL_HANDLE ? 1 : 0;
  si.pSignalSemaphores = &signal;
  if (VkResult r = vkQueueSubmit(m.device->queue(), 1, &si, s.fence); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, harness::vkFail(r, "vkQueueSubmit"));
  }
  s.frame = frame;
  return {};
}

Status FrameLoop::waitSlot(int slot, const Done& done) {
  if (slot < 0 || slot >= framesInFlight()) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("viewer: slot {} is out of range", slot));
  }
  return impl_->collect(impl_->slots[static_cast<std::size_t>(slot)], slot, done);
}

Status FrameLoop::finish(const Done& done) {
  for (std::size_t i = 0; i < impl_->slots.size(); ++i) {
    if (Status st = impl_->collect(impl_->slots[i], static_cast<int>(i), done); !st) {
      return st;
    }
  }
  return {};
}

Status writePicture(const std::filesystem::path& path, const std::vector<std::uint8_t>& rgba, int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (rgba.size() != 4 * n) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("{}: the picture has {} bytes, not {} for {}x{}",
                                                                 path.string(), rgba.size(), 4 * n, width, height));
  }
  std::vector<std::uint8_t> rgb(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(&rgb[3 * i], &rgba[4 * i], 3);
  }
  const std::string png = harness::encodePng(rgb, width, height, 3);
  return harness::writeFileText(path, png);
}

Status writeViewSettings(const std::filesystem::path& path, const ViewState& state) {
  nlohmann::json j;
  j["a"] = harness::settingsJson(state.a);
  if (state.b) {
    j["b"] = harness::settingsJson(*state.b);
    j["split"] = state.split;
  }
  j["view"] = std::string(viewModeNames()[static_cast<std::size_t>(state.view)]);
  return harness::writeFileText(path, j.dump(2) + "\n");
}

namespace {

// Adds one frame's GPU times to `times` (sums; meanTimes divides them).
void addTimes(const FrameTimes& t, ViewTimes& times) {
  times.frames += 1;
  times.gbuffer += t.gbuffer;
  times.layer += t.layer;
  times.tsaoA += t.tsaoA;
  times.tsaoB += t.tsaoB;
  times.composite += t.composite;
  times.gpuTotal += t.total;
  if (t.havePasses) {
    times.passesA += t.passesA.passes;
  }
}

// The sums of the timed frames as means, the wall time per frame from `wallMs` over them.
void meanTimes(double wallMs, ViewTimes& times) {
  if (times.frames > 0) {
    const double n = times.frames;
    times.gbuffer /= n;
    times.layer /= n;
    times.tsaoA /= n;
    times.tsaoB /= n;
    times.composite /= n;
    times.gpuTotal /= n;
    times.passesA = times.passesA / n;
    times.wall = wallMs / n;
  }
}

// times.json: the device, the size and the means.
nlohmann::json timesJson(const ViewOptions& o, const std::string& deviceName, const ViewTimes& times) {
  return {{"device", deviceName},
          {"size", {o.width, o.height}},
          {"frames_timed", times.frames},
          {"ms_gbuffer", times.gbuffer},
          {"ms_layer", times.layer},
          {"ms_tsao_a", times.tsaoA},
          {"ms_tsao_b", times.tsaoB},
          {"ms_composite", times.composite},
          {"ms_gpu_total", times.gpuTotal},
          {"ms_wall", times.wall},
          {"fps_wall", times.wall > 0 ? 1000.0 / times.wall : 0.0},
          {"tsao_a_passes_ms",
           {{"csz", times.passesA.csz},
            {"mips", times.passesA.mips},
            {"ao", times.passesA.ao},
            {"blur", times.passesA.blur}}}};
}

}  // namespace

Status runHeadless(const ViewOptions& o, ViewTimes& times) {
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    return Status::error(ErrorCode::Io,
                         fmt::format("{}: cannot create the output folder: {}", o.out.string(), ec.message()));
  }
  std::unique_ptr<FrameLoop> loop;
  if (Status st = FrameLoop::create(o, {}, false, loop); !st) {
    return st;
  }
  const harness::Scene& scene = loop->scene();
  const int frames = o.frames > 0 ? o.frames : loop->shotFrames();
  ViewState state;
  state.a = o.a;
  state.b = o.b;
  state.view = o.view;
  state.split = o.split;
  // The first frames pay for pipeline compilation and first touches: left out of the means.
  const int warmUp = std::min(3, frames - 1);
  std::vector<std::uint8_t> last;
  Status writeError;
  times = ViewTimes{};
  auto done = [&](int frame, const std::vector<std::uint8_t>& rgba, const FrameTimes& t) {
    if (o.writeFrames && writeError) {
      writeError = writePicture(o.out / fmt::format("frame_{:04d}.png", frame), rgba, o.width, o.height);
    }
    if (frame == frames - 1) {
      last = rgba;
    }
    if (frame >= warmUp) {
      addTimes(t, times);
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto tWarm = t0;
  for (int f = 0; f < frames; ++f) {
    if (f == warmUp) {
      tWarm = std::chrono::steady_clock::now();
    }
    const harness::FrameState fs = harness::frameState(scene, f, o.width, o.height, o.renderer.convention);
    if (Status st = loop->renderFrame(f % loop->framesInFlight(), f, fs, state, done); !st) {
      return st.within(fmt::format("frame {}", f));
    }
    if (!o.quiet) {
      std::fprintf(stderr, "\rtsao view: frame %d/%d", f + 1, frames);
    }
  }
  if (Status st = loop->finish(done); !st) {
    return st;
  }
  const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tWarm).count();
  if (!o.quiet) {
    std::fprintf(stderr, "\n");
  }
  if (!writeError) {
    return writeError;
  }
  times.rendered = frames;
  if (!loop->validationMessages().empty()) {
    return Status::error(ErrorCode::Device,
                         fmt::format("{} validation message(s); the first: {}", loop->validationMessages().size(),
                                     loop->validationMessages().front()));
  }
  meanTimes(wall, times);
  if (Status st = writePicture(o.out / "view.png", last, o.width, o.height); !st) {
    return st;
  }
  if (Status st = writeViewSettings(o.out / "settings.json", state); !st) {
    return st;
  }
  return harness::writeFileText(o.out / "times.json", timesJson(o, loop->device().deviceName(), times).dump(2) + "\n");
}

}  // namespace tsao::viewer
