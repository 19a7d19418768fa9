#!/usr/bin/env bash
# eval-hands.sh - the accuracy figures of the closing notes and the README on simulated hands,
# in one command: renders the hands that are not there yet (veinlight simulate, with their
# Gray codes, so that their skin can be scanned), then scores
#   2D: segmentation_eval sim with the skin scan's shading divided out (SHADING=1), as the
#       device segments once the skin is scanned, and on the frame alone (the 2D fallback);
#   3D: stereo_eval HAND --skin scan per hand, averaged over the hands with veins.
# Needs a build (cmake --build --preset default). Renders take ~3 s a hand, the 2D scoring
# ~1.5 s and the 3D ~2.5 s a hand on one core.
#
#   ./toolchain/eval-hands.sh DIR [FIRST LAST] [-- stereo_eval args...]
#
#   DIR          where the hands are kept (DIR/hand_S), reused between runs
#   FIRST LAST   seeds, default 11 40 (the 30 hands never tuned on); 41 60 is the later set
#   -- ARGS      passed to every stereo_eval (e.g. --set faintBranchContrast=0.05)
#
# Environment: BUILD (default build), ONLY=2d|3d to run one half.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-$root/build}"
[ $# -ge 1 ] || { sed -n '2,17p' "$0"; exit 2; }
dir="$1"
shift
first=11
last=40
if [ $# -ge 2 ] && [ "$1" != "--" ]; then
    first="$1"
    last="$2"
    shift 2
fi
[ "${1:-}" = "--" ] && shift
for tool in daemon/veinlight tests/segmentation/segmentation_eval tests/stereo/stereo_eval; do
    [ -x "$build/$tool" ] || { echo "eval-hands: $build/$tool is missing: build first" >&2; exit 2; }
done

# The split holds only the seeds asked for (DIR may hold others).
split="$(mktemp -d)"
trap 'rm -rf "$split"' EXIT
mkdir -p "$dir"
for s in $(seq "$first" "$last"); do
    hand="$dir/hand_$s"
    if [ ! -d "$hand/gray" ]; then
        rm -rf "$hand.tmp"
        "$build/daemon/veinlight" simulate --kind hand --seed "$s" --out "$hand.tmp" >/dev/null
        rm -rf "$hand"
        mv "$hand.tmp" "$hand"
    fi
    ln -s "$(cd "$hand" && pwd)" "$split/hand_$s"
done
echo "hands $first-$last in $dir"

only="${ONLY:-}"
if [ "$only" != 3d ]; then
    echo "== 2D, with the skin scan's shading divided out (the device once the skin is scanned)"
    SHADING=1 "$build/tests/segmentation/segmentation_eval" sim --split "$split" --quiet |
        grep '^sim'
    echo "== 2D, the frame alone (the 2D fallback)"
    "$build/tests/segmentation/segmentation_eval" sim --split "$split" --quiet | grep '^sim'
fi
if [ "$only" != 2d ]; then
    echo "== 3D, stereo_eval --skin scan $*"
    # A hand with no vein reconstructed counts in the completeness only. "pooled": the share
    # within 1 mm over all the hands' reconstructed samples together (a hand with few veins
    # weighs less than in the mean over hands).
    for s in $(seq "$first" "$last"); do
        "$build/tests/stereo/stereo_eval" "$split/hand_$s" --skin scan "$@" 2>&1 |
            grep -E '^(veins|accuracy|radius|projector):' | tr '\n' ' '
        echo
    done | awk '
        match($0, /within 1 mm [0-9.]+; completeness [0-9.]+/) {
            split(substr($0, RSTART, RLENGTH), f, /[ ;]+/)
            complete += f[6]; hands++
            if ($0 ~ /^veins: 0,/) next
            within += f[4]; n++
            if (match($0, /^veins: [0-9]+, [0-9]+ samples/)) {
                split(substr($0, RSTART, RLENGTH), v, /[ ,]+/); pooled += f[4] * v[3]; samples += v[3]
            }
            # The radius and the depth below the skin: the median error of each hand, averaged.
            if (match($0, /radius: median error [0-9.]+/)) {
                split(substr($0, RSTART, RLENGTH), r, " "); radius += r[4]; nr++
                if (r[4] > 0.3) radiusOver++
            }
            if (match($0, /depth: median error [0-9.]+ mm \(bias [-+0-9.]+, [1-9]/)) {
                split(substr($0, RSTART, RLENGTH), d, " "); depth += d[4]; nd++
                if (d[4] > 0.5) depthOver++
            }
            if (match($0, /within 1 px of the footprint [0-9.]+/)) {
                split(substr($0, RSTART, RLENGTH), g, " "); projector += g[7]; np++
            }
        }
        END {
            if (hands == 0) { print "no hand scored"; exit 1 }
            printf "%d hands (%d with veins): within 1 mm %.3f (pooled %.3f), completeness %.3f, projector pixels within 1 px %.3f\n",
                   hands, n, n ? within / n : 0, samples ? pooled / samples : 0, complete / hands, np ? projector / np : 0
            printf "radius median error %.3f mm (%d of %d hands over 0.3), depth median error %.3f mm (%d of %d over 0.5)\n",
                   nr ? radius / nr : 0, radiusOver, nr, nd ? depth / nd : 0, depthOver, nd
        }'
fi
