// tsao::vk::Context's per-frame recording: the checks of the caller's images, the passes'
// dispatches and barriers, and the timestamps (each pass is a shaders/vk/*.comp entry point).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "vulkan/context_impl.h"

namespace tsao::vk::detail {

Status ContextImpl::record(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                           const FrameImages& images) {
  if (Status st = checkRecord(cmd, settings, camera, images); !st) {
    return st;
  }
  const bool half = resolution_ == Resolution::Half;
  TsaoConstants k{};
  if (Status st = frameConstants(settings, camera, images, k); !st) {
    return st;
  }
  const int variant = pipelines_.find(foldedCode(k));
  collectTimes();
  const std::uint32_t slot = static_cast<std::uint32_t>(recorded_ % kFramesInFlight);
  slotFrame_[slot] = camera.frameIndex;
  slotSequence_[slot] = recorded_;
  slotPending_[slot] = true;
  const int cur = static_cast<int>(recorded_ % 2);  // this frame's CSZ and history; 1 - cur: the last's
  dispatches_ = 0;

  beginFrame(cmd, k, slot);
  Inputs full;
  const Inputs in = recordInputs(cmd, images, full);
  stamp(cmd, slot, kDownsampled);
  recordChain(cmd, settings, in, k.size.z, cur, slot);
  recordAoAndTemporal(cmd, settings, images, in, slot, cur, variant);
  const bool bent = settings.bentNormals;
  if (bent) {
    recordBent(cmd, images, in, cur);
  }
  stamp(cmd, slot, kTemporal);
  // 5. The blur into the output, or at half resolution into the half AO; then 6. the upsample.
  recordBlur(cmd, settings, half ? halfAo_.view : images.output.view,
             half ? VK_FORMAT_R16_SFLOAT : images.output.format, cur);
  stamp(cmd, slot, kBlurred);
  if (half) {
    computeBarrier(cmd);
    recordUpsample(cmd, images, full.depth, cur);
    if (bent) {
      recordBentUpsample(cmd, images, full.depth, cur);
    }
  }
  // Our writes visible to whatever comes next: the caller, the host (tap counter), our next frame.
  memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_HOST_READ_BIT);
  stamp(cmd, slot, kUpsampled);

  haveHistory_ = settings.temporal;  // without accumulation no history was written
  lastBent_ = bent;
  lastFrameIndex_ = camera.frameIndex;
  pixels_[slot] = static_cast<double>(pw_) * ph_;
  ++recorded_;
  lastCur_ = cur;
  lastFolded_ = variant >= 0;
  lastDispatches_ = dispatches_;
  return {};
}

Status ContextImpl::checkRecord(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                                const FrameImages& images) const {
  if (cmd == VK_NULL_HANDLE) {
    return Status::error(ErrorCode::InvalidArgument, "record: the command buffer is null");
  }
  if (width_ == 0) {
    return Status::error(ErrorCode::InvalidArgument, "record: call resize() before the first frame");
  }
  if (Status st = checkImages(images); !st) {
    return st;
  }
  if (settings.resolution != resolution_) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("record: setting 'resolution' = {} but the context was resized for {}: call resize(width, height, "
                    "Resolution::{}) first (it reallocates the internal images; record never allocates)",
                    getSetting(settings, "resolution"), resolution_ == Resolution::Half ? "half" : "full",
                    settings.resolution == Resolution::Half ? "Half" : "Full"));
  }
  if (settings.bentNormals && !info_.bentNormals) {
    return Status::error(ErrorCode::InvalidInput,
                         "setting 'bentNormals' = true needs a context created with ContextCreateInfo::bentNormals "
                         "(it allocates the bent normal's images; record never allocates)");
  }
  if (images.secondDepth.view != VK_NULL_HANDLE && !info_.secondLayer) {
    return Status::error(ErrorCode::InvalidInput,
                         "record: a second depth layer needs a context created with ContextCreateInfo::secondLayer (it "
                         "allocates the layer's images; record never allocates)");
  }
  if (settings.bentNormals && images.bentNormals.view == VK_NULL_HANDLE) {
    return Status::error(ErrorCode::InvalidInput,
                         "record: the bent normals image is missing: it is required with setting 'bentNormals' = true");
  }
  if (settings.blurHistory) {
    return Status::error(ErrorCode::InvalidInput,
                         "setting 'blurHistory' = true is not supported by the Vulkan backend "
                         "(measured worse, docs/log/DECISIONS.md); use false");
  }
  if (haveHistory_ && !camera.resetHistory && camera.frameIndex != lastFrameIndex_ + 1) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("frame index {} follows {}: it must grow by exactly one per frame (set resetHistory to start over)",
                    camera.frameIndex, lastFrameIndex_));
  }
  return {};
}

Status ContextImpl::frameConstants(const Settings& settings, const FrameCamera& camera, const FrameImages& images,
                                   TsaoConstants& k) const {
  FrameShape shape;
  layout_.fill(shape);
  shape.normalsGiven = images.normals.view != VK_NULL_HANDLE;
  shape.maskGiven = images.movingMask.view != VK_NULL_HANDLE;
  shape.layerGiven = images.secondDepth.view != VK_NULL_HANDLE;
  // Both histories hold the same frames: switching bent normals on starts the history over.
  shape.historyValid = haveHistory_ && !camera.resetHistory && (lastBent_ || !settings.bentNormals);
  return deriveConstants(settings, layout_.pipelineCamera(camera), shape, k);
}

void ContextImpl::beginFrame(VkCommandBuffer cmd, const TsaoConstants& k, std::uint32_t slot) {
  if (needsInit_) {
    initLayouts(cmd);
    needsInit_ = false;
  }
  if (queries_ != VK_NULL_HANDLE) {
    fn_.vkCmdResetQueryPool(cmd, queries_, slot * kTimestampsPerFrame, kTimestampsPerFrame);
  }
  // Everything earlier (the caller's writes to the inputs, our previous frame) before we start.
  memoryBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_MEMORY_READ_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  fn_.vkCmdUpdateBuffer(cmd, constants_.buffer, 0, sizeof k, &k);
  if (!noiseUploaded_) {  // once: the table never changes
    fn_.vkCmdUpdateBuffer(cmd, constants_.buffer, sizeof(TsaoConstants), kNoiseBytes, shader::tsao_blueNoiseTable);
    noiseUploaded_ = true;
  }
  fn_.vkCmdFillBuffer(cmd, taps_.buffer, slot * kTapSlotBytes, kTapSlotBytes, 0);
  memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  stamp(cmd, slot, kStart);
}

Inputs ContextImpl::recordInputs(VkCommandBuffer cmd, const FrameImages& images, Inputs& full) {
  const bool half = resolution_ == Resolution::Half;
  const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
  const Resource depth =
      sampled(images.depth.view, images.depth.layout != VK_IMAGE_LAYOUT_UNDEFINED ? images.depth.layout : ro);
  const Resource motion = sampled(images.motion.view, ro);
  const Resource mask =
      sampled(images.movingMask.view ? images.movingMask.view : dummyMask_.view, images.movingMask.view ? ro : gen);
  const Resource normals =
      sampled(images.normals.view ? images.normals.view : dummyColor_.view, images.normals.view ? ro : gen);
  const bool layer = images.secondDepth.view != VK_NULL_HANDLE;
  const Resource second =
      layer ? sampled(images.secondDepth.view,
                      images.secondDepth.layout != VK_IMAGE_LAYOUT_UNDEFINED ? images.secondDepth.layout : ro)
            : sampled(dummyR32_.view, gen);
  // 0. At half resolution, the inputs' kept children (downsample.comp): what the passes read.
  full = {depth, motion, mask, normals, second, layer};
  Inputs in = full;
  if (half) {
    dispatch(
        cmd, pipelines_.generic(Shader::Downsample), cw_, ch_,
        {depth, motion, mask, normals, storage(halfDepth_.view), storage(halfMotion_.view), storage(halfMask_.view),
         storage(halfNormals_.view), second, storage(layer ? halfSecond_.view : dummyR32_.view)},
        nullptr, 0);
    computeBarrier(cmd);
    in = {sampled(halfDepth_.view, gen),
          sampled(halfMotion_.view, gen),
          sampled(halfMask_.view, gen),
          sampled(halfNormals_.view, gen),
          layer ? sampled(halfSecond_.view, gen) : sampled(dummyR32_.view, gen),
          layer};
  }
  return in;
}

void ContextImpl::recordChain(VkCommandBuffer cmd, const Settings& settings, const Inputs& in, std::int32_t levels,
                              int cur, std::uint32_t slot) {
  // 1 and 2. CSZ over the chain (the frame and its guard band) and its levels, the second
  // layer's with them, in one dispatch (chain.comp); with the moving bit ORed over the
  // children, level 0 there and the levels below one dispatch each.
  const bool orMoving = settings.movingBitMips == MovingBitMips::Or;
  const std::int32_t push[2] = {orMoving ? 1 : levels, in.layer ? 1 : 0};
  dispatch(cmd, pipelines_.generic(Shader::Chain), cw_, ch_,
           {in.depth, in.motion, in.mask, storage(csz_[cur].view), in.second,
            storage(in.layer ? layer_.view : dummyR32_.view)},
           push, sizeof push);
  computeBarrier(cmd);
  stamp(cmd, slot, kCsz);
  if (orMoving) {
    recordMips(cmd, csz_[cur].view, levels);
    if (in.layer) {
      recordMips(cmd, layer_.view, levels);
    }
  }
  stamp(cmd, slot, kMips);
}

void ContextImpl::recordMips(VkCommandBuffer cmd, VkImageView atlas, std::int32_t levels) {
  for (std::int32_t l = 1; l < levels; ++l) {
    dispatch(cmd, pipelines_.generic(Shader::Mip), std::max(1u, cw_ >> l), std::max(1u, ch_ >> l), {storage(atlas)}, &l,
             sizeof l);
    computeBarrier(cmd);
  }
}

void ContextImpl::recordUpsample(VkCommandBuffer cmd, const FrameImages& images, const Resource& depth, int cur) {
  const VkFormat f = images.output.format;
  const Shader up = f == VK_FORMAT_R8_UNORM     ? Shader::UpsampleR8
                    : f == VK_FORMAT_R16_SFLOAT ? Shader::UpsampleR16F
                                                : Shader::UpsampleR32F;
  // One invocation a 2x2 block of the output (upsample.comp).
  dispatch(cmd, pipelines_.generic(up), (static_cast<std::uint32_t>(layout_.rect.width) + 1) / 2,
           (static_cast<std::uint32_t>(layout_.rect.height) + 1) / 2,
           {depth, storage(halfAo_.view), storage(csz_[cur].view), storage(images.output.view)}, nullptr, 0);
}

void ContextImpl::recordAoAndTemporal(VkCommandBuffer cmd, const Settings& settings, const FrameImages& images,
                                      const Inputs& in, std::uint32_t slot, int cur, int variant) {
  const int prev = 1 - cur;
  const std::uint32_t writeDebug = images.terms.view != VK_NULL_HANDLE ? 1u : 0u;
  const std::uint32_t push[2] = {slot, writeDebug};
  const Resource& normals = in.normals;
  const bool accumulate = settings.temporal && settings.temporalFilter == TemporalFilter::Accumulate;
  // The bent moments' image, or a stand-in the passes do not write (bent normals off).
  const Resource bentRaw = storage(settings.bentNormals ? bentRaw_.view : dummyColor_.view);
  // The second depth layer's chain, or a stand-in the taps do not read (no layer this frame).
  const Resource layer = storage(in.layer ? layer_.view : dummyR32_.view);
  // 3 alone (ao.comp without the fused step): the young tiles' vote reads the motion, the
  // previous history and the previous CSZ.
  const auto aoPass = [&] {
    dispatch(cmd, pipelines_.forFrame(Shader::Ao, variant), pw_, ph_,
             {storage(csz_[cur].view), normals, storage(rawAo_.view), storageBuffer(taps_.buffer), bentRaw, layer,
              in.motion, storage(history_[prev].view), storage(csz_[prev].view)},
             push, sizeof push);
  };
  if (accumulate) {
    // 3, then 4 in its own dispatch: the accumulating filter's clamp reads the raw AO around
    // each pixel (temporal.comp).
    aoPass();
    computeBarrier(cmd);
    stamp(cmd, slot, kAo);
    dispatch(cmd, pipelines_.forFrame(Shader::Temporal, variant), pw_, ph_,
             {storage(rawAo_.view), storage(csz_[cur].view), in.motion, storage(history_[prev].view),
              storage(csz_[prev].view), storage(history_[cur].view),
              storage(images.terms.view ? images.terms.view : dummyColor_.view), bentRaw},
             &writeDebug, sizeof writeDebug);
  } else if (settings.temporal) {
    dispatch(cmd, pipelines_.forFrame(Shader::AoTemporal, variant), pw_, ph_,
             {storage(csz_[cur].view), normals, storage(rawAo_.view), storageBuffer(taps_.buffer), in.motion,
              storage(history_[prev].view), storage(csz_[prev].view), storage(history_[cur].view),
              storage(images.terms.view ? images.terms.view : dummyColor_.view), bentRaw, layer},
             push, sizeof push);
  } else {
    aoPass();
  }
  computeBarrier(cmd);
  if (!accumulate) {
    stamp(cmd, slot, kAo);  // the article's temporal step has no time of its own: it is part of the AO dispatch
  }
}

void ContextImpl::recordBent(VkCommandBuffer cmd, const FrameImages& images, const Inputs& in, int cur) {
  dispatch(cmd, pipelines_.generic(Shader::Bent), pw_, ph_,
           {storage(bentRaw_.view), storage(csz_[cur].view), in.motion, storage(csz_[1 - cur].view),
            storage(bentHistory_[1 - cur].view), storage(bentHistory_[cur].view), storage(images.bentNormals.view)},
           nullptr, 0);
}

void ContextImpl::recordBentUpsample(VkCommandBuffer cmd, const FrameImages& images, const Resource& depth, int cur) {
  dispatch(cmd, pipelines_.generic(Shader::BentUpsample), static_cast<std::uint32_t>(layout_.rect.width),
           static_cast<std::uint32_t>(layout_.rect.height),
           {depth, storage(bentHistory_[cur].view), storage(csz_[cur].view), storage(images.bentNormals.view)}, nullptr,
           0);
}

void ContextImpl::recordBlur(VkCommandBuffer cmd, const Settings& settings, VkImageView output, VkFormat outputFormat,
                             int cur) {
  const bool r8 = outputFormat == VK_FORMAT_R8_UNORM;
  const bool r16 = outputFormat == VK_FORMAT_R16_SFLOAT;
  const std::int32_t radius = settings.blur ? settings.blurRadius : 0;
  const VkImageView blurIn = settings.temporal ? history_[cur].view : rawAo_.view;
  // The history fix spaces a young pixel's taps up to historyFixStride apart, each between two
  // texels (shared/blur_taps.h): the fused blur's apron must reach one texel further.
  const bool fix = settings.temporal && settings.historyFixStride > 0.0f;
  const int apron =
      fix ? radius * std::max(settings.blurStride, static_cast<int>(std::ceil(settings.historyFixStride))) + 1
          : radius * settings.blurStride;
  const bool fused = info_.fusedBlur && settings.temporal && radius > 0 && apron <= kMaxFusedApron;
  // The blur reads the history's length with accumulation and either a strength scale or the
  // history fix.
  const bool byHistory = settings.temporal && (settings.blurHistoryScale > 0.0f || settings.historyFixStride > 0.0f);
  if (fused) {
    const Shader s2d = r8 ? Shader::Blur2dR8 : r16 ? Shader::Blur2dR16F : Shader::Blur2dR32F;
    dispatch(cmd, pipelines_.blur(s2d, byHistory, radius), pw_, ph_,
             {storage(blurIn), storage(csz_[cur].view), storage(output)}, &radius, sizeof radius);
  } else {
    // The x pass reads the history (AO, samples term, frame count) or, without accumulation,
    // the raw AO; both RGBA16F, the AO in .x.
    const Shader sx = settings.temporal ? Shader::BlurX : Shader::BlurXRaw;
    const std::int32_t xRadius = std::max(radius, 0);
    dispatch(cmd, pipelines_.blur(sx, byHistory, xRadius), pw_, ph_,
             {storage(blurIn), storage(csz_[cur].view), storage(blurTmp_.view), storage(history_[cur].view)}, &xRadius,
             sizeof xRadius);
    computeBarrier(cmd);
    const Shader sy = r8 ? Shader::BlurYR8 : r16 ? Shader::BlurYR16F : Shader::BlurYR32F;
    dispatch(cmd, pipelines_.blur(sy, byHistory, radius), pw_, ph_,
             {storage(blurTmp_.view), storage(csz_[cur].view), storage(output), storage(history_[cur].view)}, &radius,
             sizeof radius);
  }
}

Status ContextImpl::checkImages(const FrameImages& im) const {
  auto check = [&](const ImageRef& r, const char* what, bool required,
                   std::initializer_list<VkFormat> formats) -> Status {
    if (r.view == VK_NULL_HANDLE) {
      return required ? Status::error(ErrorCode::InvalidInput,
                                      fmt::format("record: the {} image is missing: it is required", what))
                      : Status{};
    }
    if (!oneOf(r.format, formats)) {
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("record: the {} image has format {}, which tsao does not accept for it "
                                       "(see tsao/vulkan.h)",
                                       what, static_cast<int>(r.format)));
    }
    // The debug terms are written at the pipeline's size: half the output's at half resolution.
    // The output and the bent normals have the output rect's size, the inputs the inputs'.
    const bool pipelineSized = &r == &im.terms;
    const bool outputSized = &r == &im.output || &r == &im.bentNormals;
    const auto rw = static_cast<std::uint32_t>(layout_.rect.width);
    const auto rh = static_cast<std::uint32_t>(layout_.rect.height);
    const std::uint32_t w = pipelineSized ? pw_ : (outputSized ? rw : width_);
    const std::uint32_t h = pipelineSized ? ph_ : (outputSized ? rh : height_);
    if (r.width != w || r.height != h) {
      const bool banded = rw != width_ || rh != height_;
      std::string why;
      if (pipelineSized && resolution_ == Resolution::Half) {
        why = fmt::format(" at half resolution, for which it must be {}x{}", w, h);
      } else if (banded) {
        why = fmt::format(" with a {}x{} output rect at ({}, {}), for which it must be {}x{}", rw, rh, layout_.rect.x,
                          layout_.rect.y, w, h);
      }
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("record: the {} image is {}x{} but the context was resized to {}x{}{}", what,
                                       r.width, r.height, width_, height_, why));
    }
    return {};
  };
  if (Status st = check(im.depth, "depth", true,
                        {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT,
                         VK_FORMAT_D16_UNORM, VK_FORMAT_R32_SFLOAT});
      !st) {
    return st;
  }
  const bool depthFormat = im.depth.format != VK_FORMAT_R32_SFLOAT;
  const VkImageLayout dl = im.depth.layout;
  if (!(dl == VK_IMAGE_LAYOUT_UNDEFINED || dl == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL ||
        (depthFormat &&
         (dl == VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL || dl == VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL)))) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("record: the depth image's layout {} is not one tsao reads it in "
                                     "(SHADER_READ_ONLY_OPTIMAL; for a depth format also "
                                     "DEPTH_STENCIL_READ_ONLY_OPTIMAL or DEPTH_READ_ONLY_OPTIMAL)",
                                     static_cast<int>(dl)));
  }
  for (auto [r, what] : {std::pair{&im.motion, "motion"},
                         {&im.movingMask, "moving mask"},
                         {&im.normals, "normals"},
                         {&im.output, "output"},
                         {&im.terms, "terms"},
                         {&im.bentNormals, "bent normals"}}) {
    if (r->layout != VK_IMAGE_LAYOUT_UNDEFINED) {
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("record: the {} image's layout is fixed (see tsao/vulkan.h): leave "
                                       "ImageRef::layout UNDEFINED",
                                       what));
    }
  }
  if (Status st = check(im.secondDepth, "second depth layer", false,
                        {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT,
                         VK_FORMAT_D16_UNORM, VK_FORMAT_R32_SFLOAT});
      !st) {
    return st;
  }
  const VkImageLayout sl = im.secondDepth.layout;
  if (im.secondDepth.view != VK_NULL_HANDLE &&
      !(sl == VK_IMAGE_LAYOUT_UNDEFINED || sl == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL ||
        (im.secondDepth.format != VK_FORMAT_R32_SFLOAT &&
         (sl == VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL || sl == VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL)))) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("record: the second depth layer image's layout {} is not one tsao reads it in "
                                     "(as the depth image's)",
                                     static_cast<int>(sl)));
  }
  if (Status st = check(im.motion, "motion", true, {VK_FORMAT_R16G16_SFLOAT, VK_FORMAT_R32G32_SFLOAT}); !st) {
    return st;
  }
  if (Status st = check(im.movingMask, "moving mask", false, {VK_FORMAT_R8_UINT}); !st) {
    return st;
  }
  if (Status st = check(im.normals, "normals", false,
                        {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_SNORM});
      !st) {
    return st;
  }
  if (Status st = check(im.output, "output", true, {VK_FORMAT_R8_UNORM, VK_FORMAT_R16_SFLOAT, VK_FORMAT_R32_SFLOAT});
      !st) {
    return st;
  }
  if (Status st = check(im.bentNormals, "bent normals", false, {VK_FORMAT_R16G16_SNORM}); !st) {
    return st;
  }
  return check(im.terms, "terms", false, {VK_FORMAT_R16G16B16A16_SFLOAT});
}

Resource ContextImpl::sampled(VkImageView v, VkImageLayout l) const {
  Resource r{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER};
  r.image = {sampler_, v, l};
  return r;
}

Resource ContextImpl::storage(VkImageView v) {
  Resource r{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
  r.image = {VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL};
  return r;
}

Resource ContextImpl::storageBuffer(VkBuffer b) {
  Resource r{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  r.buffer = {b, 0, VK_WHOLE_SIZE};
  return r;
}

void ContextImpl::dispatch(VkCommandBuffer cmd, const Pipeline& p, std::uint32_t w, std::uint32_t h,
                           std::initializer_list<Resource> resources, const void* push, std::uint32_t pushBytes) {
  ++dispatches_;
  std::array<VkWriteDescriptorSet, 12> writes{};  // the most a pass binds: ao_temporal's 12
  std::array<Resource, 12> res{};
  VkDescriptorBufferInfo constantsInfo{constants_.buffer, 0, kConstantsBytes};
  writes[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  writes[0].dstBinding = 0;
  writes[0].descriptorCount = 1;
  writes[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  writes[0].pBufferInfo = &constantsInfo;
  std::uint32_t n = 1;
  for (const Resource& r : resources) {
    res[n] = r;
    VkWriteDescriptorSet& wr = writes[n];
    wr = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    wr.dstBinding = n;
    wr.descriptorCount = 1;
    wr.descriptorType = r.type;
    if (r.type == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) {
      wr.pBufferInfo = &res[n].buffer;
    } else {
      wr.pImageInfo = &res[n].image;
    }
    ++n;
  }
  fn_.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
  fn_.vkCmdPushDescriptorSetKHR(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, n, writes.data());
  if (pushBytes > 0) {
    fn_.vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
  }
  fn_.vkCmdDispatch(cmd, (w + kGroup - 1) / kGroup, (h + kGroup - 1) / kGroup, 1);
}

void ContextImpl::memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags srcAccess,
                                VkPipelineStageFlags dst, VkAccessFlags dstAccess) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  fn_.vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &b, 0, nullptr, 0, nullptr);
}

void ContextImpl::computeBarrier(VkCommandBuffer cmd) {
  memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

void ContextImpl::initLayouts(VkCommandBuffer cmd) {
  std::vector<VkImageMemoryBarrier> barriers;
  for (Image* im : allImages_) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = 0;
    b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = im->image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    barriers.push_back(b);
  }
  fn_.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr,
                           0, nullptr, static_cast<std::uint32_t>(barriers.size()), barriers.data());
}

void ContextImpl::stamp(VkCommandBuffer cmd, std::uint32_t slot, std::uint32_t index) {
  if (queries_ != VK_NULL_HANDLE) {
    fn_.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries_, slot * kTimestampsPerFrame + index);
  }
}

void ContextImpl::collectTimes() {
  for (std::uint32_t s = 0; s < kFramesInFlight; ++s) {
    if (!slotPending_[s] || (recorded_ > 0 && s == (recorded_ - 1) % kFramesInFlight)) {
      continue;
    }
    std::array<std::uint64_t, kTimestampsPerFrame * 2> data{};
    if (queries_ != VK_NULL_HANDLE) {
      VkResult r = fn_.vkGetQueryPoolResults(dev(), queries_, s * kTimestampsPerFrame, kTimestampsPerFrame, sizeof data,
                                             data.data(), 2 * sizeof(std::uint64_t),
                                             VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
      if (r != VK_SUCCESS || data[2 * (kTimestampsPerFrame - 1) + 1] == 0) {
        continue;
      }
    }
    auto ms = [&](std::uint32_t a, std::uint32_t b) {
      return static_cast<double>(data[2 * b] - data[2 * a]) * timestampPeriodNs_ * 1e-6;
    };
    GpuFrameTimes t;
    t.frameIndex = slotFrame_[s];
    t.passes = {0.0,
                ms(kDownsampled, kCsz),
                ms(kCsz, kMips),
                ms(kMips, kAo),
                ms(kAo, kTemporal),
                ms(kTemporal, kBlurred),
                ms(kStart, kDownsampled) + ms(kBlurred, kUpsampled),
                ms(kStart, kUpsampled)};
    const auto* lanes = static_cast<const std::uint32_t*>(taps_.mapped) + s * kTapSlotBytes / sizeof(std::uint32_t);
    std::uint64_t taps = 0;
    for (int lane = 0; lane < shader::TSAO_TAP_LANES; ++lane) {
      taps += lanes[lane * shader::TSAO_TAP_STRIDE];
    }
    t.tapsPerPixel = static_cast<double>(taps) / pixels_[s];
    slotPending_[s] = false;
    if (!haveTimes_ || slotSequence_[s] >= latestSequence_) {
      latest_ = t;
      latestSequence_ = slotSequence_[s];
      haveTimes_ = true;
    }
  }
}

}  // namespace tsao::vk::detail
