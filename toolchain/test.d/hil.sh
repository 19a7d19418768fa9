#!/usr/bin/env bash
# hil.sh - the hil suite: the real camera, GPIO and display backends (and veinlightd on them)
# tested on real kernel drivers - vivid, vimc, gpio-sim and vkms - inside a throw-away qemu VM
# (tests/hil/run-in-vm.sh). toolchain/test.sh runs it after the host tests, on the build tree
# they built (build/).
#
# The first run downloads Debian's kernel packages and builds three modules into
# /var/cache/veinlight-hil (about 2 minutes); later runs boot in about 8 s (longer on a busy
# machine: the VM is emulated).
set -euo pipefail
cd "$(dirname "$0")/../.."

./toolchain/install-deps.sh --hil
# The hil binaries are part of the default build; make sure they are there and current.
cmake --build build -j "$(nproc)" --target hil_v4l2_test hil_libcamera_test hil_gpiod_test \
    hil_kms_test hil_daemon_test hil_alloc_test veinlightd veinlight

tests/hil/run-in-vm.sh --build-only
VEINLIGHT_HIL_TIMING=1 tests/hil/run-in-vm.sh \
    'ctest --test-dir build -L hil --output-on-failure --timeout 300'
