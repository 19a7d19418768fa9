#!/usr/bin/env bash
# sysroot-index-hook.sh ROOT - mmdebstrap extract hook of make-sysroot.sh. The extract
# variant unpacks only the packages' files, not their control data, so the sysroot has no
# dpkg database from which dpkg-shlibdeps could learn which package provides a library.
# While the downloaded .debs are still in the apt cache, this keeps what the cross package
# build needs (toolchain/sysroot-shlibdeps.sh):
#   ROOT/.veinlight-shlibs     every package's shlibs lines ("libfoo 1 libfoo1 (>= 1.2)")
#   ROOT/.veinlight-manifest   "package version" of every package in the sysroot
set -euo pipefail
root=$1
shopt -s nullglob
debs=("$root"/var/cache/apt/archives/*.deb)
[ ${#debs[@]} -gt 0 ] || { echo "sysroot-index-hook: no .deb in $root/var/cache/apt/archives" >&2; exit 1; }
: > "$root/.veinlight-shlibs"
: > "$root/.veinlight-manifest"
for deb in "${debs[@]}"; do
  dpkg-deb --showformat='${Package} ${Version}\n' --show "$deb" >> "$root/.veinlight-manifest"
  # Not every package has a shlibs file; tar's "not found" is expected then.
  dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./shlibs 2>/dev/null >> "$root/.veinlight-shlibs" || true
done
echo "sysroot-index-hook: ${#debs[@]} packages, $(grep -vc '^udeb:' "$root/.veinlight-shlibs") shlibs lines" >&2
