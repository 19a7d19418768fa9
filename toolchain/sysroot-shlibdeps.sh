#!/usr/bin/env bash
# sysroot-shlibdeps.sh - stands in for dpkg-shlibdeps when CPack packages the cross-built
# (arm64) binaries. The real one looks the libraries up in the host's dpkg database, which
# has no arm64 packages, and CPack passes it --ignore-missing-info, so it would quietly write
# an incomplete Depends. This one reads every ELF file's NEEDED entries and maps each soname
# through the shlibs lines of the sysroot's packages (make-sysroot.sh keeps them in
# $VEINLIGHT_SYSROOT/.veinlight-shlibs); a soname no package provides is an error.
#
# CPack calls it as dpkg-shlibdeps: `--version`, `--help`, then [-l DIR]... [--ignore-missing-info] -O FILE...
# and reads "shlibs:Depends=..." from its standard output.
set -euo pipefail

case "${1:-}" in
  --version) echo "Debian dpkg-shlibdeps version 1.21.22 (veinlight sysroot stand-in)."; exit 0 ;;
  --help) echo "usage: sysroot-shlibdeps.sh [-lDIR]... [--ignore-missing-info] -O ELF..."; exit 0 ;;
esac

sysroot=${VEINLIGHT_SYSROOT:?VEINLIGHT_SYSROOT is not set}
shlibs="$sysroot/.veinlight-shlibs"
[ -s "$shlibs" ] || { echo "sysroot-shlibdeps: $shlibs missing or empty (rebuild: toolchain/make-sysroot.sh --force)" >&2; exit 1; }

files=()
for arg in "$@"; do
  case "$arg" in
    -O | --ignore-missing-info | -l*) ;;
    -*) echo "sysroot-shlibdeps: unsupported option $arg" >&2; exit 2 ;;
    *) files+=("$arg") ;;
  esac
done
[ ${#files[@]} -gt 0 ] || { echo "sysroot-shlibdeps: no ELF file given" >&2; exit 2; }

mapfile -t sonames < <(for f in "${files[@]}"; do
  LC_ALL=C readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]$/\1/p'
done | sort -u)

deps=()
for soname in "${sonames[@]}"; do
  # shlibs keys: libfoo.so.1 -> "libfoo 1", libfoo-1.2.so -> "libfoo-1.2"... per deb-shlibs(5).
  if [[ $soname =~ ^(.+)\.so\.(.+)$ ]]; then
    name=${BASH_REMATCH[1]} version=${BASH_REMATCH[2]}
  elif [[ $soname =~ ^(.+)-([0-9][^-]*)\.so$ ]]; then
    name=${BASH_REMATCH[1]} version=${BASH_REMATCH[2]}
  else
    echo "sysroot-shlibdeps: cannot parse soname $soname" >&2; exit 1
  fi
  # Untyped lines only ("udeb: ..." lines are for the installer).
  dep=$(awk -v n="$name" -v v="$version" \
    '$1 !~ /:$/ && $1 == n && $2 == v { $1 = ""; $2 = ""; sub(/^ +/, ""); print; exit }' "$shlibs")
  [ -n "$dep" ] || { echo "sysroot-shlibdeps: no package in $sysroot provides $soname (needed by ${files[*]})" >&2; exit 1; }
  deps+=("$dep")
done

depends=$(printf '%s\n' "${deps[@]}" | sort -u | paste -sd, | sed 's/,/, /g')
echo "shlibs:Depends=$depends"
