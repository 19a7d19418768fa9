#!/usr/bin/env bash
# test.sh - the whole test suite on a fresh Debian 12 machine: installs the packages, builds,
# runs every test. This is the README's test command, and what .ci/run runs.
#
#   ./toolchain/test.sh            everything (unit, integration, data, slow, sanitizers, ...)
#   ./toolchain/test.sh --quick    the default build's tests only (no sanitizer builds)
#
# Build trees: build/ (RelWithDebInfo), build-asan/, build-tsan/ (the runtime tests only).
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
[ "${1:-}" = "--quick" ] && quick=1
jobs=$(nproc)
# ccache hits across clones: paths relative to the checkout, and the build directory (which
# -g embeds) not hashed. CI builds a fresh clone each time.
export CCACHE_BASEDIR="$PWD"
export CCACHE_NOHASHDIR=1
stage() { printf '\n==== %s (%s)\n' "$1" "$(date +%T)"; }

stage "packages"
./toolchain/install-deps.sh

stage "build (RelWithDebInfo)"
cmake --preset default
cmake --build --preset default -j "$jobs"

stage "tests: unit, integration, data, slow"
ctest --test-dir build --output-on-failure -j "$jobs" --label-exclude 'hil' --timeout 600

if [ "$quick" -eq 1 ]; then
    exit 0
fi

# The rings and threads under the sanitizers. Only the runtime tests (and, under ASan, the
# segmentation's unit tests, the damaged-file suite and the renderer's tests) are rebuilt (the
# allocation-counting test replaces operator new and cannot run under ASan).
# The segmentation's unit tests too: its kernels index pixels by hand (~15 s under ASan).
# The damaged-file suite feeds every reader cut and overwritten files (~25 s under ASan).
# The projector renderer and the 2D overlay's band rasterise by hand too, and so does the
# tracker's Lucas-Kanade (the hand followed off its scan, and from the scan's own pair once the
# skin arrives late; ~19 s and ~9 s under ASan, beside a CI run).
stage "ASan + UBSan: runtime, segmentation, damaged-file, renderer and tracker tests"
cmake --preset asan
cmake --build --preset asan -j "$jobs" --target runtime_test segmentation_test damaged_file_test \
    vein_projection_test stereo_overlay_test
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
for t in runtime/runtime_test segmentation/segmentation_test io/damaged_file_test \
    stereo/vein_projection_test; do
    "./build-asan/tests/$t"
done
./build-asan/tests/stereo/stereo_overlay_test \
    --gtest_filter='StereoOverlay.AHandMovedOffItsScanIsFollowedIn3dByTheTracker:StereoOverlay.ASkinThatArrivesAfterTheHandMovedIsFollowedFromItsScansPair'
unset ASAN_OPTIONS UBSAN_OPTIONS

stage "TSan: runtime tests"
cmake --preset tsan
cmake --build --preset tsan -j "$jobs" --target runtime_test
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ./build-tsan/tests/runtime/runtime_test

for extra in toolchain/test.d/*.sh; do
    [ -e "$extra" ] || continue
    stage "$(basename "$extra" .sh)"
    bash "$extra"
done

stage "all tests passed"
