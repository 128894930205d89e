#!/usr/bin/env bash
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# Installs every Debian package the standalone build, the tests, the samples, the fuzzer (libFuzzer
# ships with Clang only) and the in-tree verification need. Idempotent; run as root on a fresh Debian bookworm machine.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libopencv-dev libeigen3-dev
  libgtest-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev
  python3-dev python3-numpy
  dpkg-dev
  doxygen texlive-binaries
  zlib1g-dev libpng-dev libjpeg-dev libtiff-dev libwebp-dev
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
