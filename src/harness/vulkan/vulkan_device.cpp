// The harness's Vulkan device: the instance (with validation), the physical device's choice,
// the logical device and its queue (its images, buffers and transfers: vulkan_resources.cpp).
#include "harness/vulkan/vulkan_device.h"

#include <cstring>

#include <fmt/format.h>

#include "harness/vulkan/vulkan_device_impl.h"

namespace tsao::harness {

std::string vkFail(VkResult r, std::string_view what) {
  return fmt::format("Vulkan: {} failed (VkResult {})", what, static_cast<int>(r));
}

namespace {

constexpr const char* kInstallHint =
    "no Vulkan device found. Install a driver; on Debian, Mesa's CPU implementation (lavapipe): "
    "apt-get install mesa-vulkan-drivers libvulkan1 (scripts/setup.sh does this)";

std::string typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other";
  }
}

bool hasExtension(VkPhysicalDevice pd, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> ext(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, ext.data());
  for (const auto& e : ext) {
    if (std::strcmp(e.extensionName, name) == 0) {
      return true;
    }
  }
  return false;
}

int computeFamily(VkPhysicalDevice pd, bool graphics = false) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> f(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, f.data());
  const VkQueueFlags want = VK_QUEUE_COMPUTE_BIT | (graphics ? VK_QUEUE_GRAPHICS_BIT : 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    if ((f[i].queueFlags & want) == want && f[i].timestampValidBits > 0) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

VulkanDeviceInfo describe(VkPhysicalDevice pd) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(pd, &p);
  VulkanDeviceInfo d;
  d.name = p.deviceName;
  d.type = typeName(p.deviceType);
  d.apiVersion = p.apiVersion;
  if (VK_API_VERSION_MAJOR(p.apiVersion) > 1 || VK_API_VERSION_MINOR(p.apiVersion) >= 2) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &driver;
    vkGetPhysicalDeviceProperties2(pd, &p2);
    d.driver = driver.driverInfo[0] != '\0' ? fmt::format("{} ({})", driver.driverName, driver.driverInfo)
                                            : std::string(driver.driverName);
  }
  d.suitable = true;
  if (VK_API_VERSION_MINOR(p.apiVersion) < 2 && VK_API_VERSION_MAJOR(p.apiVersion) == 1) {
    d.suitable = false;
    d.whyNot = "Vulkan 1.2 needed";
  } else if (!hasExtension(pd, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME)) {
    d.suitable = false;
    d.whyNot = "no VK_KHR_push_descriptor";
  } else if (computeFamily(pd) < 0) {
    d.suitable = false;
    d.whyNot = "no compute queue with timestamps";
  }
  return d;
}

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  static_cast<std::vector<std::string>*>(user)->push_back(data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

}  // namespace

VulkanDevice::VulkanDevice() : impl_(std::make_unique<Impl>()) {}

VulkanDevice::~VulkanDevice() {
  Impl& m = *impl_;
  if (m.device) {
    vkDeviceWaitIdle(m.device);
    m.release(m.up);
    m.release(m.down);
    if (m.pool) vkDestroyCommandPool(m.device, m.pool, nullptr);
    vkDestroyDevice(m.device, nullptr);
  }
  if (m.messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(m.instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(m.instance, m.messenger, nullptr);
  }
  if (m.instance) vkDestroyInstance(m.instance, nullptr);
}

Status listVulkanDevices(std::vector<VulkanDeviceInfo>& out) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "tsao";
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  VkInstance instance = VK_NULL_HANDLE;
  if (VkResult r = vkCreateInstance(&ci, nullptr, &instance); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, fmt::format("Vulkan: cannot create an instance (VkResult {}): {}",
                                                        static_cast<int>(r), kInstallHint));
  }
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(instance, &n, pds.data());
  out.clear();
  for (VkPhysicalDevice pd : pds) {
    out.push_back(describe(pd));
  }
  vkDestroyInstance(instance, nullptr);
  if (out.empty()) {
    return Status::error(ErrorCode::Device, std::string("Vulkan: ") + kInstallHint);
  }
  return {};
}

Status VulkanDevice::create(const VulkanDeviceOptions& o, std::unique_ptr<VulkanDevice>& out) {
  std::unique_ptr<VulkanDevice> d(new VulkanDevice());
  Impl& m = *d->impl_;
  for (auto step : {&Impl::createInstance, &Impl::choosePhysicalDevice, &Impl::createDevice}) {
    if (Status st = (m.*step)(o); !st) {
      return st;
    }
  }
  out = std::move(d);
  return {};
}

Status VulkanDevice::Impl::createInstance(const VulkanDeviceOptions& o) {
  Impl& m = *this;
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "tsao";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = onMessage;
  mci.pUserData = &m.messages;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  if (o.validation) {
    std::uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> props(n);
    vkEnumerateInstanceLayerProperties(&n, props.data());
    bool found = false;
    for (const auto& p : props) {
      found = found || std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0;
    }
    if (!found) {
      return Status::error(ErrorCode::Device,
                           "Vulkan: the validation layer VK_LAYER_KHRONOS_validation is not installed "
                           "(apt-get install vulkan-validationlayers; scripts/setup.sh does this)");
    }
    layers.push_back("VK_LAYER_KHRONOS_validation");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    features.pNext = &mci;
    ci.pNext = &features;
  }
  for (const std::string& e : o.instanceExtensions) {
    extensions.push_back(e.c_str());
  }
  ci.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  if (VkResult r = vkCreateInstance(&ci, nullptr, &m.instance); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, fmt::format("Vulkan: cannot create an instance (VkResult {}): {}",
                                                        static_cast<int>(r), kInstallHint));
  }
  if (o.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(m.instance, "vkCreateDebugUtilsMessengerEXT"));
    if (create == nullptr || create(m.instance, &mci, nullptr, &m.messenger) != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, "Vulkan: cannot create the debug messenger");
    }
  }
  return {};
}

Status VulkanDevice::Impl::choosePhysicalDevice(const VulkanDeviceOptions& o) {
  Impl& m = *this;
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(m.instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(m.instance, &n, pds.data());
  if (pds.empty()) {
    return Status::error(ErrorCode::Device, std::string("Vulkan: ") + kInstallHint);
  }
  if (o.deviceIndex >= 0) {
    if (o.deviceIndex >= static_cast<int>(pds.size())) {
      return Status::error(
          ErrorCode::Device,
          fmt::format("Vulkan: device {} does not exist ({} found; see `tsao info`)", o.deviceIndex, pds.size()));
    }
    VulkanDeviceInfo info = describe(pds[static_cast<std::size_t>(o.deviceIndex)]);
    if (!info.suitable) {
      return Status::error(ErrorCode::Device, fmt::format("Vulkan: device {} ({}) cannot run tsao: {}", o.deviceIndex,
                                                          info.name, info.whyNot));
    }
    m.physical = pds[static_cast<std::size_t>(o.deviceIndex)];
  } else {
    for (VkPhysicalDevice pd : pds) {
      if (describe(pd).suitable) {
        m.physical = pd;
        break;
      }
    }
    if (m.physical == VK_NULL_HANDLE) {
      return Status::error(ErrorCode::Device,
                           "Vulkan: no device supports what tsao needs (Vulkan 1.2, VK_KHR_push_descriptor); "
                           "see `tsao info`");
    }
  }
  m.name = describe(m.physical).name;
  const int queueFamily = computeFamily(m.physical, o.graphics);
  if (queueFamily < 0) {
    return Status::error(ErrorCode::Device,
                         fmt::format("Vulkan: {} has no queue family with graphics, compute and timestamps", m.name));
  }
  m.family = static_cast<std::uint32_t>(queueFamily);
  if (o.swapchain && !hasExtension(m.physical, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) {
    return Status::error(ErrorCode::Device,
                         fmt::format("Vulkan: {} cannot present to a window (no VK_KHR_swapchain)", m.name));
  }
  return {};
}

Status VulkanDevice::Impl::createDevice(const VulkanDeviceOptions& o) {
  Impl& m = *this;
  vkGetPhysicalDeviceMemoryProperties(m.physical, &m.memory);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  q.queueFamilyIndex = m.family;
  q.queueCount = 1;
  q.pQueuePriorities = &priority;
  std::vector<const char*> deviceExtensions = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
  if (o.swapchain) {
    deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  }
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &q;
  dci.enabledExtensionCount = static_cast<std::uint32_t>(deviceExtensions.size());
  dci.ppEnabledExtensionNames = deviceExtensions.data();
  if (VkResult r = vkCreateDevice(m.physical, &dci, nullptr, &m.device); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkCreateDevice"));
  }
  vkGetDeviceQueue(m.device, m.family, 0, &m.queue);
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT | VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pci.queueFamilyIndex = m.family;
  if (VkResult r = vkCreateCommandPool(m.device, &pci, nullptr, &m.pool); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkCreateCommandPool"));
  }
  return {};
}

VkInstance VulkanDevice::instance() const { return impl_->instance; }
VkPhysicalDevice VulkanDevice::physicalDevice() const { return impl_->physical; }
VkDevice VulkanDevice::device() const { return impl_->device; }
std::uint32_t VulkanDevice::queueFamily() const { return impl_->family; }
VkQueue VulkanDevice::queue() const { return impl_->queue; }
std::int64_t VulkanDevice::liveAllocations() const { return impl_->live; }

}  // namespace tsao::harness
