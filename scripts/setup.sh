#!/usr/bin/env bash
# Installs the Debian 12 packages that tsao's build, tests and demo need, when any is missing.
# Idempotent: when everything is present it returns at once without touching apt.
set -euo pipefail

packages=(
  g++ clang clang-format cmake ninja-build ccache pkg-config
  libembree-dev libtbb-dev libglm-dev libstb-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  glslc spirv-tools libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  libtinygltf-dev libopenexr-dev libgif-dev assimp-testmodels
  libglfw3-dev libimgui-dev xvfb xauth
  chromium fonts-liberation
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ $status == installed ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "tsao setup: installing ${missing[*]}" >&2
if [[ $(id -u) -ne 0 ]]; then
  echo "tsao setup: missing packages and not root; run as root or install: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
