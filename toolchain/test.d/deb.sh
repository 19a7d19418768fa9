#!/usr/bin/env bash
# test.d/deb.sh - run by toolchain/test.sh after the native build (and after cross.sh, which
# sorts first): packages veinlight and install-tests each .deb in a fresh Debian 12 root
# (toolchain/deb-install-test.sh): amd64 from build/, arm64 from build-aarch64/ under
# qemu-user. Cached roots make a warm run take about a minute.
set -euo pipefail
cd "$(dirname "$0")/../.."

./toolchain/install-cross-deps.sh # mmdebstrap, qemu-user-static, binfmt

# test.sh has built build/ already (a no-op then); run alone, this brings the binaries and the
# CPack config (cmake/Packaging.cmake) up to date first.
cmake --build --preset default -j "$(nproc)" --target veinlightd veinlight
rm -f build/veinlight_*.deb
(cd build && cpack -G DEB)
./toolchain/deb-install-test.sh build/veinlight_*_amd64.deb

shopt -s nullglob
arm=(build-aarch64/veinlight_*_arm64.deb)
if [ ${#arm[@]} -eq 1 ]; then
  ./toolchain/deb-install-test.sh "${arm[0]}"
else
  echo "deb.sh: FAILED: no arm64 package in build-aarch64/ (toolchain/test.d/cross.sh makes it)" >&2
  exit 1
fi
