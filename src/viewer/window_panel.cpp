// The window's Dear ImGui panel: the configurations' settings and presets, the GPU times and
// their plots, the scene and camera controls.
#include "viewer/window_impl.h"

#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "harness/run/configurations.h"

namespace tsao::viewer {

void Window::Impl::settingsPanel(bool ofB) {
  const Settings& s = ofB ? *state.b : state.a;
  for (const SettingInfo& info : settingsTable()) {
    const std::string name(info.name);
    const std::string label = name + (ofB ? "##b" : "##a");
    const std::string value = getSetting(s, info.name);
    std::string changed;
    // The second depth layer's uses: without its pass (--layer-separation) they would do nothing
    // here; greyed out then, and the tooltip says why.
    const bool noLayer =
        (name == "layerTaps" || name == "layerThickness") && !(options.renderer.layerSeparation > 0.0f);
    if (info.isBool) {
      bool b = value == "true";
      ImGui::BeginDisabled(noLayer);
      if (ImGui::Checkbox(label.c_str(), &b)) {
        changed = b ? "true" : "false";
      }
      ImGui::EndDisabled();
    } else if (!info.choices.empty()) {
      if (ImGui::BeginCombo(label.c_str(), value.c_str())) {
        for (std::string_view c : info.choices) {
          if (ImGui::Selectable(std::string(c).c_str(), c == value)) {
            changed = std::string(c);
          }
        }
        ImGui::EndCombo();
      }
    } else if (info.isInt) {
      int i = std::stoi(value);
      if (ImGui::InputInt(label.c_str(), &i)) {
        changed = std::to_string(i);
      }
    } else {
      float f = std::stof(value);
      if (ImGui::DragFloat(label.c_str(), &f, std::max(std::abs(f) * 0.01f, 0.001f), 0.0f, 0.0f, "%.4g")) {
        changed = fmt::format("{}", f);
      }
    }
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
      ImGui::SetTooltip("%s%s", std::string(info.help).c_str(),
                        noLayer ? " (no second depth layer is rendered: start tsao view with --layer-separation)" : "");
    }
    if (!changed.empty()) {
      Status st = state.set(info.name, changed, ofB);
      message = st ? std::string() : st.message();
    }
  }
}

void Window::Impl::presetCombo(const char* label, int& chosen, bool ofB) {
  const std::string shownText = chosen >= 0 ? std::string(presetNames[static_cast<std::size_t>(chosen)]) : "(custom)";
  if (ImGui::BeginCombo(label, shownText.c_str())) {
    for (std::size_t i = 0; i < presetNames.size(); ++i) {
      if (ImGui::Selectable(std::string(presetNames[i]).c_str(), static_cast<int>(i) == chosen)) {
        chosen = static_cast<int>(i);
        const Settings& p = harness::comparePresets()[i].settings;
        if (ofB) {
          state.b = p;
        } else {
          state.a = p;
        }
      }
    }
    ImGui::EndCombo();
  }
}

void Window::Impl::pushTimes(const FrameTimes& t) {
  last = t;
  const double values[kSeries] = {t.gbuffer + t.layer, t.tsaoA + t.tsaoB, t.composite, t.total};
  for (int i = 0; i < kSeries; ++i) {
    history[i].push_back(static_cast<float>(values[i]));
    if (history[i].size() > 200) {
      history[i].pop_front();
    }
  }
}

void Window::Impl::panel() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(440, std::min(560.0f, static_cast<float>(extent.height) - 16.0f)),
                           ImGuiCond_FirstUseEver);
  ImGui::Begin("tsao");
  ImGui::Text("%s  %ux%u  frame %d", loop->device().deviceName().c_str(), extent.width, extent.height, shotFrame);
  const auto& modes = viewModeNames();
  const std::string current(modes[static_cast<std::size_t>(state.view)]);
  if (ImGui::BeginCombo("view", current.c_str())) {
    for (std::size_t i = 0; i < modes.size(); ++i) {
      // Views A cannot show (bent normals under SAO) are greyed out.
      const bool unavailable = !viewUnavailable(static_cast<ViewMode>(i), state.a).empty();
      if (ImGui::Selectable(std::string(modes[i]).c_str(), static_cast<std::size_t>(state.view) == i,
                            unavailable ? ImGuiSelectableFlags_Disabled : 0)) {
        state.view = static_cast<ViewMode>(i);
      }
    }
    ImGui::EndCombo();
  }
  // A changed to an estimator that cannot show the view: the surface normals instead.
  if (!viewUnavailable(state.view, state.a).empty()) {
    state.view = ViewMode::Normals;
  }
  ImGui::Checkbox("paused (P)", &state.paused);
  ImGui::SameLine();
  if (ImGui::Button("step (N)")) {
    stepOnce = true;
  }
  ImGui::SameLine();
  bool flying = mode == CameraMode::Fly;
  if (ImGui::Checkbox("fly (Tab)", &flying)) {
    setMode(flying ? CameraMode::Fly : CameraMode::Shot);
  }
  if (ImGui::Button("screenshot (F12)")) {
    std::filesystem::path p;
    Status st = owner->screenshot(p);
    message = st ? "wrote " + p.string() : st.message();
  }
  // GPU times, and their last two hundred frames as a graph.
  ImGui::Text("GPU ms: g-buffer %.2f%s  tsao %.2f%s  composite %.2f  frame %.2f", last.gbuffer,
              last.layer > 0.0 ? fmt::format(" + layer {:.2f}", last.layer).c_str() : "", last.tsaoA,
              state.b ? fmt::format(" + B {:.2f}", last.tsaoB).c_str() : "", last.composite, last.total);
  if (last.havePasses) {
    const PassTimes& p = last.passesA.passes;
    ImGui::Text("tsao A: csz %.2f  mips %.2f  ao %.2f  blur %.2f", p.csz, p.mips, p.ao, p.blur);
  }
  const char* labels[kSeries] = {"g-buffer", "tsao", "composite", "frame"};
  for (int i = 0; i < kSeries; ++i) {
    const std::vector<float> values(history[i].begin(), history[i].end());
    const std::string overlay = fmt::format("{} {:.2f} ms", labels[i], values.empty() ? 0.0f : values.back());
    ImGui::PlotLines(fmt::format("##times{}", i).c_str(), values.data(), static_cast<int>(values.size()), 0,
                     overlay.c_str(), 0.0f, FLT_MAX, ImVec2(0, 32));
  }
  if (!message.empty()) {
    ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1.0f), "%s", message.c_str());
  }
  bool split = state.b.has_value();
  if (ImGui::Checkbox("A/B split", &split)) {
    state.b = split ? std::optional<Settings>(state.a) : std::nullopt;
  }
  if (state.b) {
    ImGui::SameLine();
    ImGui::SliderFloat("##split", &state.split, 0.05f, 0.95f);
  }
  if (ImGui::CollapsingHeader("A: settings", ImGuiTreeNodeFlags_DefaultOpen)) {
    presetCombo("preset##a", presetA, false);
    settingsPanel(false);
  }
  if (state.b && ImGui::CollapsingHeader("B: settings")) {
    presetCombo("preset##b", presetB, true);
    settingsPanel(true);
  }
  ImGui::End();
}

}  // namespace tsao::viewer
