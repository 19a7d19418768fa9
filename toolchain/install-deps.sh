#!/usr/bin/env bash
# Installs everything veinlight needs to build, test and run on Debian 12 (bookworm).
# Idempotent: packages already present are left alone; safe to run on every CI start.
#
#   ./toolchain/install-deps.sh          build, test and run
#   ./toolchain/install-deps.sh --hil    also what the hil suite needs (tests/hil): qemu to boot
#                                        the VM, a static busybox and cpio for its initramfs,
#                                        and libcamera's IPA modules for the vimc camera
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake ninja-build ccache pkg-config git file
  # libraries
  libopencv-dev libopencv-contrib-dev libeigen3-dev
  libspdlog-dev libfmt-dev libtomlplusplus-dev nlohmann-json3-dev
  libsystemd-dev libcamera-dev libgpiod-dev libdrm-dev zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # tools used by tests and the style check
  clang-format systemd
)

if [ "${1:-}" = "--hil" ]; then
  PACKAGES+=(qemu-system-x86 busybox-static cpio xz-utils libcamera-ipa)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
