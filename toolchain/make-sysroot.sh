#!/usr/bin/env bash
# make-sysroot.sh - builds (or reuses) the Debian 12 arm64 sysroot that the aarch64
# cross-build compiles and links against, and that qemu-user runs the tests in.
#
#   toolchain/make-sysroot.sh            prints the sysroot's path; builds it only if missing
#                                        or if its package list / mirrors changed
#   toolchain/make-sysroot.sh --force    rebuilds it
#
# Location: $VEINLIGHT_SYSROOT, default /var/cache/veinlight/sysroot-bookworm-arm64.
#
# Why a folder and not multiarch: libopencv-dev:arm64 cannot be installed beside the amd64
# one (apt would remove 31 host packages; shared/research/libraries.md section 3).
# mmdebstrap --variant=extract only unpacks the packages into the folder: no maintainer script
# runs, nothing is emulated and the host's dpkg database is not touched. The price is two
# fix-ups that maintainer scripts or dpkg would otherwise have done (see below).
set -euo pipefail
cd "$(dirname "$0")/.."

SYSROOT=${VEINLIGHT_SYSROOT:-/var/cache/veinlight/sysroot-bookworm-arm64}
force=0
[ "${1:-}" = "--force" ] && force=1

# The -dev packages of every library CMakeLists.txt finds (keep in step with install-deps.sh),
# and the C/C++ runtime the cross compiler links against. GCC 12 matches the cross compiler.
PACKAGES=(
  libc6-dev libstdc++-12-dev
  libopencv-dev libopencv-contrib-dev libeigen3-dev
  libspdlog-dev libfmt-dev libtomlplusplus-dev nlohmann-json3-dev
  libsystemd-dev libcamera-dev libgpiod-dev libdrm-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
# The board runs Debian 12 with its point releases and security fixes, so the libraries we
# link against come from the same three suites.
MIRRORS=(
  "deb http://deb.debian.org/debian bookworm main"
  "deb http://deb.debian.org/debian bookworm-updates main"
  "deb http://deb.debian.org/debian-security bookworm-security main"
)

# The cache key: a change of this script's package list or mirrors rebuilds the sysroot.
# (New point-release versions on the mirror do not: `--force` picks those up.)
key=$(printf '%s\n' "v2" "${PACKAGES[@]}" "${MIRRORS[@]}" | sha256sum | cut -d' ' -f1)
stamp="$SYSROOT/.veinlight-sysroot-key"
if [ "$force" -eq 0 ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$key" ]; then
  echo "$SYSROOT"
  exit 0
fi

command -v mmdebstrap >/dev/null || { echo "make-sysroot: mmdebstrap missing (run toolchain/install-cross-deps.sh)" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || { echo "make-sysroot: needs root (mmdebstrap --mode=root)" >&2; exit 1; }

# Build into a fresh folder next to the final one and rename at the end, so that an
# interrupted build never leaves a half-filled sysroot that carries a valid stamp.
mkdir -p "$(dirname "$SYSROOT")"
tmp="$SYSROOT.tmp.$$"
rm -rf "$tmp"
trap 'rm -rf "$tmp"' EXIT
echo "make-sysroot: building $SYSROOT (${#PACKAGES[@]} packages and their dependencies)" >&2
start=$(date +%s)
mmdebstrap --mode=root --variant=extract --arch=arm64 \
  --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr \
  --aptopt='Apt::Install-Recommends "false"' \
  --include="$(IFS=,; echo "${PACKAGES[*]}")" \
  --extract-hook="$PWD/toolchain/sysroot-index-hook.sh \"\$1\"" \
  --quiet \
  bookworm "$tmp" "${MIRRORS[@]}" >&2

# Fix-up 1: packages ship symlinks with absolute targets (libz.so -> /lib/...), which inside
# a sysroot would point at the host's amd64 files (or nowhere). Make them relative.
fixed=0
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  rel=$(realpath -s -m --relative-to="$(dirname "$link")" "$tmp$target")
  ln -sfn "$rel" "$link"
  fixed=$((fixed + 1))
done < <(find "$tmp" -type l -lname '/*' -print0)
echo "make-sysroot: made $fixed absolute symlinks relative" >&2

# Fix-up 2: libblas.so.3 and liblapack.so.3 (needed by libopencv_core) are update-alternatives
# links that the packages' postinst scripts would create; extract runs no postinst.
libdir="$tmp/usr/lib/aarch64-linux-gnu"
for alt in blas/libblas.so.3 lapack/liblapack.so.3 blas/libblas.so lapack/liblapack.so; do
  name=$(basename "$alt")
  if [ -e "$libdir/$alt" ] && [ ! -e "$libdir/$name" ]; then
    ln -sfn "$alt" "$libdir/$name"
  fi
done
for needed in libblas.so.3 liblapack.so.3; do
  [ -e "$libdir/$needed" ] || { echo "make-sysroot: $libdir/$needed missing after the fix-ups" >&2; exit 1; }
done

echo "$key" > "$tmp/.veinlight-sysroot-key"
rm -rf "$SYSROOT"
mv "$tmp" "$SYSROOT"
trap - EXIT
echo "make-sysroot: done in $(($(date +%s) - start)) s, $(du -sh "$SYSROOT" | cut -f1)" >&2
echo "$SYSROOT"
