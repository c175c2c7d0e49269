#include "info_command.h"

#include <fmt/format.h>

#include "cli_util.h"
#include "tsao/tsao.h"
#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan/vulkan_device.h"
#endif

namespace tsao::cli {
namespace {

int printInfo(int chosen) {
#ifdef TSAO_HAS_VULKAN
  std::vector<harness::VulkanDeviceInfo> devices;
  if (Status st = harness::listVulkanDevices(devices); !st) {
    return fail(st.message());
  }
  if (chosen >= static_cast<int>(devices.size())) {
    return fail(fmt::format("--device {}: only {} Vulkan device(s) found", chosen, devices.size()));
  }
  int used = chosen;
  for (int i = 0; used < 0 && i < static_cast<int>(devices.size()); ++i) {
    used = devices[static_cast<std::size_t>(i)].suitable ? i : -1;
  }
  fmt::print("Vulkan devices:\n");
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const auto& d = devices[i];
    fmt::print("  {} {} {:<40} {:<15} Vulkan {}.{}  {}\n", static_cast<int>(i) == used ? "*" : " ", i, d.name, d.type,
               VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion),
               d.suitable ? "usable" : "not usable: " + d.whyNot);
  }
  if (used < 0 || !devices[static_cast<std::size_t>(used)].suitable) {
    return fail("no usable Vulkan device (tsao needs Vulkan 1.2 and VK_KHR_push_descriptor)");
  }
  fmt::print("tsao --backend vulkan uses device {} ({}); choose another with --device N\n", used,
             devices[static_cast<std::size_t>(used)].name);
  return 0;
#else
  (void)chosen;
  return fail("this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
}

}  // namespace

void addInfoCommands(CLI::App& app, InfoCommands& c) {
  c.settings = app.add_subcommand("settings", "list every setting with its default and range");
  c.info = app.add_subcommand("info", "list the Vulkan devices and which one tsao would use");
  c.info->add_option("--device", c.device, "the device index to check");
}

int runInfoCommands(const InfoCommands& c) {
  if (c.settings->parsed()) {
    Settings defaults;
    for (const SettingInfo& info : settingsTable()) {
      std::string kind = info.isBool ? "bool" : info.isInt ? "int" : info.choices.empty() ? "float" : "choice";
      fmt::print("{:<28} {:<7} {:<11} {}\n", info.name, kind, getSetting(defaults, info.name), info.help);
    }
    return 0;
  }
  if (c.info->parsed()) {
    return printInfo(c.device);
  }
  return -1;
}

}  // namespace tsao::cli
