#!/usr/bin/env bash
# test.d/cross.sh - run by toolchain/test.sh (and so by CI): cross-builds everything for the
# board (toolchain/cross-build.sh: sysroot cached, same -Werror as native, arm64 .deb) and
# runs the aarch64 tests under qemu-user through CTest (CMAKE_CROSSCOMPILING_EMULATOR, set by
# toolchain/aarch64-sysroot.cmake).
#
# Which tests: all but the labels `data` and `slow` (real images, 50-100x slower emulated; the
# native run has them), `render` (the simulator's scenes and renders: SmallHandCapture renders
# its capture again in every test, 200-225 s each emulated, SimScene up to 150 s,
# LiveRigVsCapture 70 s; the renderer is plain C++ and OpenCV that the native run tests, while
# the pipeline code that consumes renders is tested here through its own unit tests), `hil`
# and `sanitize`, less the tests named below. The point is what differs on aarch64: char
# signedness, NEON paths of OpenCV's universal intrinsics, alignment, long double. Measured
# times: docs/deployment.md.
set -euo pipefail
cd "$(dirname "$0")/../.."

./toolchain/cross-build.sh

VEINLIGHT_SYSROOT=$(./toolchain/make-sysroot.sh)
# Processes a test starts itself (an aarch64 binary) reach qemu through binfmt_misc, which takes
# the dynamic loader's root from this variable; CTest's own runs get -L from the emulator.
export QEMU_LD_PREFIX="$VEINLIGHT_SYSROOT"

labels_out='^(data|slow|render|hil|sanitize)$'
# Left out by name, for a measured reason (a test added here needs one): real-time speed -
# frames through the threads, a scan (the three Daemon tests: veinlightd's first skin scan), or
# veinlightd reaching READY within fixed wall-clock windows; under qemu they fail for slowness, not for aarch64 (FreeRunning and the daemon even
# run alone; ThreadsTest's scan at load 15, 0 of 1 scans in its 3 s; FreeRunning also failed
# natively on a loaded machine now and then). SimRigRestThreads waits for the live rig's
# background rest maps, a nice-10 thread that beside the other emulated tests got none of them
# in 60 s (2026-12-21; natively < 3 s; it runs under TSan and ASan instead). They share their
# binaries with tests that do run here, hence names rather than a label.
# Also left out: the damaged-file suites (2026-12-24: 193 s of emulated time for parsers whose
# code has nothing aarch64-specific; they run natively and under ASan), and the daemon started
# with a broken calib.yaml (READY took over its 30 s under qemu).
too_slow_emulated='^(FreeRunning\.ProjectorStaysDark|Daemon\.RunsOnTheSimulatedRig'
too_slow_emulated+='|ThreadsTest\.StillHandIsScanned|Daemon\.RescansAHandThatMoved'
too_slow_emulated+='|Daemon\.ACalibrationTheSkinScanFindsOff|SimRigRestThreads\.'
too_slow_emulated+='|Daemon\.ACalibrationFileOfAnotherShape|EveryFileTheDeviceReads/'
too_slow_emulated+='|EveryTextFileTheDeviceReads/|ProcessVeins\.EveryFileOfTheCaptureDamaged)'
start=$(date +%s)
ctest --test-dir build-aarch64 --output-on-failure -j "$(nproc)" \
  --label-exclude "$labels_out" --exclude-regex "$too_slow_emulated" --timeout 600
echo "cross.sh: emulated aarch64 tests took $(($(date +%s) - start)) s"
