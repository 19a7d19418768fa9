#!/usr/bin/env bash
# test.d/cross.sh - run by toolchain/test.sh (and so by CI): cross-builds everything for the
# board (toolchain/cross-build.sh: sysroot cached, same -Werror as native, arm64 .deb) and
# runs the aarch64 tests under qemu-user through CTest (CMAKE_CROSSCOMPILING_EMULATOR, set by
# toolchain/aarch64-sysroot.cmake).
#
# Which tests: all but the labels `data` and `slow` (real images, 50-100x slower emulated; the
# native run has them), `hil` and `sanitize`; the whole rest took 2.5 min emulated here. The
# point is what differs on aarch64: char signedness, NEON paths of OpenCV's universal
# intrinsics, alignment, long double. Measured times: docs/deployment.md.
set -euo pipefail
cd "$(dirname "$0")/../.."

./toolchain/cross-build.sh

VEINLIGHT_SYSROOT=$(./toolchain/make-sysroot.sh)
# Processes a test starts itself (an aarch64 binary) reach qemu through binfmt_misc, which takes
# the dynamic loader's root from this variable; CTest's own runs get -L from the emulator.
export QEMU_LD_PREFIX="$VEINLIGHT_SYSROOT"

labels_out='^(data|slow|hil|sanitize)$'
# Tests whose assertions need real-time speed (frames through the threads, or veinlightd
# reaching READY, within fixed wall-clock windows): under qemu they fail for slowness, not
# for aarch64, and the native run has them. Measured: each fails alone and unloaded under
# qemu. A test added here needs a reason; better, such tests get a label of their own.
too_slow_emulated='^(FreeRunning\.ProjectorStaysDark|Daemon\.RunsOnTheSimulatedRig)'
start=$(date +%s)
ctest --test-dir build-aarch64 --output-on-failure -j "$(nproc)" \
  --label-exclude "$labels_out" --exclude-regex "$too_slow_emulated" --timeout 600
echo "cross.sh: emulated aarch64 tests took $(($(date +%s) - start)) s"
