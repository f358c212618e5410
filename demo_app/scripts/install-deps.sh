#!/usr/bin/env bash
# Installs what the demo needs to build and to render without a GPU on Debian/Ubuntu:
# Xvfb (a virtual X server), Mesa's Vulkan drivers (lavapipe, the CPU renderer), the Vulkan
# loader and the X11 libraries winit opens at run time. Idempotent: does nothing when all is there.
set -euo pipefail

packages=(
    xvfb xauth
    mesa-vulkan-drivers libvulkan1
    libx11-6 libx11-xcb1 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0
)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: everything is installed"
    exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
    sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
