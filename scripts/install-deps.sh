#!/usr/bin/env bash
# Installs the Debian 12 packages spherecal builds and tests with. Idempotent:
# when every package is already installed it returns in well under a second.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libvtk9-dev libceres-dev libopencv-dev libglfw3-dev libeigen3-dev libimgui-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  fonts-dejavu-core xvfb xauth xdotool imagemagick
  clang-14 libclang-rt-14-dev clang-format clang-tidy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
