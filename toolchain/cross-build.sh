#!/usr/bin/env bash
# cross-build.sh - the one command that builds veinlight for the board (Debian 12 arm64) on a
# Debian 12 amd64 machine: installs the host's tools, builds the arm64 sysroot if it is
# missing or its package list changed (toolchain/make-sysroot.sh, cached in
# /var/cache/veinlight), cross-compiles every target with the same warnings-as-errors as the
# native build, and packages veinlight_<version>_arm64.deb.
#
#   toolchain/cross-build.sh            build-aarch64/ and build-aarch64/veinlight_*_arm64.deb
#   toolchain/cross-build.sh --clean    removes build-aarch64/ first (ccache still applies)
#
# Then: toolchain/test.d/cross.sh runs the aarch64 unit tests under qemu-user.
set -euo pipefail
cd "$(dirname "$0")/.."

clean=0
[ "${1:-}" = "--clean" ] && clean=1
jobs=$(nproc)
# ccache across checkouts: CI builds in a fresh clone in another folder, and with -g ccache
# hashes the working directory, so without these every CI run would recompile everything
# (~30 min here for aarch64). Relative paths in the debug info are the price; the package's
# binaries are stripped anyway.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
stage() { printf '\n==== cross-build: %s (%s)\n' "$1" "$(date +%T)"; }

stage "host packages"
./toolchain/install-deps.sh # cmake, ninja, ccache, pkg-config (and the native libraries)
./toolchain/install-cross-deps.sh

stage "sysroot"
VEINLIGHT_SYSROOT=$(./toolchain/make-sysroot.sh)
export VEINLIGHT_SYSROOT
echo "sysroot: $VEINLIGHT_SYSROOT"

stage "configure (aarch64 preset)"
[ "$clean" -eq 1 ] && rm -rf build-aarch64
cmake --preset aarch64 -DVEINLIGHT_SYSROOT="$VEINLIGHT_SYSROOT"

stage "build"
cmake --build --preset aarch64 -j "$jobs"

stage "package"
(cd build-aarch64 && cpack -G DEB)
deb=$(ls build-aarch64/veinlight_*_arm64.deb)
file build-aarch64/daemon/veinlightd
# The package must be for the board, whatever the host: fail loudly if it is not.
[ "$(dpkg-deb --field "$deb" Architecture)" = "arm64" ] || { echo "cross-build: $deb is not arm64" >&2; exit 1; }
file build-aarch64/daemon/veinlightd | grep -q 'ARM aarch64' || { echo "cross-build: veinlightd is not an aarch64 binary" >&2; exit 1; }
echo "cross-build: $deb"
dpkg-deb --field "$deb" Package Version Architecture Depends
