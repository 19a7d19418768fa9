#!/usr/bin/env bash
# demo.sh - builds veinlightd and runs it on the simulated rig (config/demo.toml) on a fresh
# Debian 12 machine. Projector frames appear in demo-out/frames/, logs in demo-out/log/.
#
#   ./toolchain/demo.sh              runs until Ctrl-C
#   ./toolchain/demo.sh 20           runs 20 seconds, then stops it with SIGTERM
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/install-deps.sh
cmake --preset default
cmake --build --preset default -j "$(nproc)" --target veinlightd veinlight
echo "demo: veinlightd --config config/demo.toml (frames in demo-out/frames, log in demo-out/log)"
if [ -n "${1:-}" ]; then
    ./build/daemon/veinlightd --config config/demo.toml &
    pid=$!
    sleep "$1"
    kill -TERM "$pid"
    wait "$pid"
    ./build/daemon/veinlight status --state-dir demo-out/state
else
    exec ./build/daemon/veinlightd --config config/demo.toml
fi
