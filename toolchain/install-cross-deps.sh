#!/usr/bin/env bash
# Installs what the host needs to cross-build veinlight for the aarch64 board, run its tests
# under emulation and build/test the Debian packages. Idempotent, like install-deps.sh; only
# amd64 packages are installed: the arm64 libraries live in a separate sysroot folder
# (toolchain/make-sysroot.sh), because multiarch libopencv-dev:arm64 cannot be installed beside
# the amd64 one (shared/research/libraries.md section 3).
set -euo pipefail

PACKAGES=(
  # the cross compiler (GCC 12, as on the board)
  g++-aarch64-linux-gnu binutils-aarch64-linux-gnu
  # runs aarch64 test binaries (CTest's CMAKE_CROSSCOMPILING_EMULATOR) and arm64 chroots
  qemu-user-static binfmt-support
  # builds the sysroot and the install-test roots without touching the host's dpkg database
  mmdebstrap debian-archive-keyring arch-test
  # dpkg-shlibdeps for CPack's runtime dependencies, dpkg-deb for the package checks
  dpkg-dev fakeroot
  file
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-cross-deps: all ${#PACKAGES[@]} packages present"
else
  echo "install-cross-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# arm64 chroots (the .deb install test) need the kernel to hand aarch64 ELF files to qemu.
# Containers and fresh VMs often have binfmt_misc unmounted, and qemu-user-static's
# postinst then registers nothing; both steps are no-ops when already done.
if [ ! -e /proc/sys/fs/binfmt_misc/status ]; then
  $SUDO mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc 2>/dev/null ||
    echo "install-cross-deps: cannot mount binfmt_misc (arm64 chroots will not run; CTest does not need it)"
fi
if [ -e /proc/sys/fs/binfmt_misc/status ] && [ ! -e /proc/sys/fs/binfmt_misc/qemu-aarch64 ]; then
  $SUDO update-binfmts --enable qemu-aarch64 ||
    echo "install-cross-deps: could not register qemu-aarch64 with binfmt_misc"
fi
