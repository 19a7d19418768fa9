#!/usr/bin/env bash
# deb-install-test.sh PACKAGE.deb - installs a veinlight .deb into a fresh Debian 12 root of the
# package's architecture under chroot (arm64 runs under qemu-user through binfmt_misc) and
# checks what the service engineer relies on: the install succeeds with its declared
# dependencies, `veinlightd --check-config /etc/veinlight/veinlight.toml` passes, `file`
# names the right machine, the unit is enabled, the user, groups, directories, conffile and
# udev rules are there, the support bundle works, a reinstall (upgrade path) and a purge work.
#
# The root is a device-like Debian 12 (apt, systemd, udev, and the package's dependencies),
# built once with mmdebstrap and cached in /var/cache/veinlight/debroot-bookworm-ARCH; each run
# works on an overlay (or a copy) of it, so veinlight is never installed in the cached root. No systemd runs in the chroot: the maintainer scripts must
# cope, as they must in an image build.
set -euo pipefail
cd "$(dirname "$0")/.."

deb=$(realpath "${1:?usage: deb-install-test.sh PACKAGE.deb}")
arch=$(dpkg-deb --field "$deb" Architecture)
version=$(dpkg-deb --field "$deb" Version)
depends=$(dpkg-deb --field "$deb" Depends)
cache=${VEINLIGHT_CACHE:-/var/cache/veinlight}
say() { echo "deb-install-test[$arch]: $*"; }
fail() { echo "deb-install-test[$arch]: FAILED: $*" >&2; exit 1; }

# Dependency names without versions (first of any alternatives). The cached root gets them
# before the test, so that the package's own install fetches nothing and tests only the
# package (apt still checks the versioned Depends against what the root has).
mapfile -t dep_names < <(echo "$depends" | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/[[:space:]]//g' | grep -v '^$' | sort -u)
mirrors=(
  "deb http://deb.debian.org/debian bookworm main"
  "deb http://deb.debian.org/debian bookworm-updates main"
  "deb http://deb.debian.org/debian-security bookworm-security main"
)
base="$cache/debroot-bookworm-$arch"

if [ ! -f "$base/.veinlight-root-ok" ]; then
  say "building the Debian 12 $arch root ($base)"
  start=$(date +%s)
  rm -rf "$base" "$base.tmp"
  mkdir -p "$cache"
  # --skip=cleanup/apt/lists keeps the package lists for the top-ups below.
  mmdebstrap --mode=root --variant=apt --arch="$arch" \
    --aptopt='Apt::Install-Recommends "false"' \
    --include="$(IFS=,; echo "systemd,udev,${dep_names[*]}")" \
    --skip=cleanup/apt/lists --quiet \
    bookworm "$base.tmp" "${mirrors[@]}"
  printf '%s\n' "${dep_names[@]}" > "$base.tmp/.veinlight-satisfied"
  touch "$base.tmp/.veinlight-root-ok"
  mv "$base.tmp" "$base"
  say "root built in $(($(date +%s) - start)) s, $(du -sh "$base" 2>/dev/null | cut -f1)"
fi

# A dependency the cached root lacks (a new library, a new package version) is added to the
# cached root itself: building an arm64 root from scratch under qemu takes ~20 min here,
# adding a package a minute. veinlight itself never goes into the cached root.
# .veinlight-satisfied lists the names apt has already resolved in the cached root: a virtual
# package (libspdlog1.10-fmt9 is provided by libspdlog1.10) is never "installed" by name.
satisfied="$base/.veinlight-satisfied"
missing=()
for name in "${dep_names[@]}"; do
  grep -qx "$name" "$satisfied" 2>/dev/null && continue
  dpkg-query --admindir="$base/var/lib/dpkg" -W -f='${db:Status-Status}' "$name" 2>/dev/null | grep -qx installed ||
    missing+=("$name")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "adding ${missing[*]} to the cached root"
  mount -t proc proc "$base/proc"
  top_up() { chroot "$base" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive "$@"; }
  # Stale package lists (a point release since the root was built) are the likely failure.
  if ! top_up apt-get install -y --no-install-recommends "${missing[@]}"; then
    top_up apt-get update && top_up apt-get install -y --no-install-recommends "${missing[@]}" ||
      { umount "$base/proc"; fail "cannot add ${missing[*]} to $base"; }
  fi
  top_up apt-get clean
  printf '%s\n' "${missing[@]}" >> "$satisfied"
  umount "$base/proc"
fi

# A throw-away root over the cached one: overlayfs where the kernel has it, else a copy.
work=$(mktemp -d /tmp/veinlight-debtest.XXXXXX)
root="$work/root"
mkdir -p "$root"
mounts=()
cleanup() {
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
if mkdir -p "$work/upper" "$work/wd" &&
   mount -t overlay overlay -o "lowerdir=$base,upperdir=$work/upper,workdir=$work/wd" "$root" 2>/dev/null; then
  mounts+=("$root")
else
  cp -a "$base/." "$root/"
fi
mount -t proc proc "$root/proc" && mounts+=("$root/proc")
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LC_ALL=C.UTF-8 "$@"; }

cp "$deb" "$root/tmp/"
pkg="/tmp/$(basename "$deb")"

say "install $(basename "$deb") (Depends: $depends)"
start=$(date +%s)
# (Not --no-download: apt then refuses local .deb paths. The root has every dependency already,
# so nothing is fetched unless the package asks for something new - which then shows here.)
in_root apt-get install -y -o Dpkg::Options::=--force-confold "$pkg" ||
  fail "apt-get install $pkg"
say "installed in $(($(date +%s) - start)) s"

say "checks"
in_root dpkg-query --show --showformat='${db:Status-Status} ${Version}\n' veinlight | grep -qx "installed $version" ||
  fail "veinlight $version is not installed"
in_root veinlightd --check-config /etc/veinlight/veinlight.toml || fail "veinlightd --check-config"
in_root veinlightd --version
file -L "$root/usr/bin/veinlightd"
case "$arch" in
  arm64) file -L "$root/usr/bin/veinlightd" | grep -q 'ARM aarch64' || fail "veinlightd is not aarch64" ;;
  amd64) file -L "$root/usr/bin/veinlightd" | grep -q 'x86-64' || fail "veinlightd is not x86-64" ;;
esac
in_root id veinlight
for group in video render gpio; do
  in_root id -nG veinlight | tr ' ' '\n' | grep -qx "$group" || fail "veinlight is not in group $group"
done
for dir in /var/lib/veinlight /var/log/veinlight; do
  [ "$(in_root stat -c '%U:%G %a' "$dir")" = "veinlight:veinlight 750" ] || fail "$dir: $(in_root stat -c '%U:%G %a' "$dir")"
done
[ -L "$root/etc/systemd/system/multi-user.target.wants/veinlight.service" ] || fail "the unit is not enabled"
in_root systemctl is-enabled veinlight.service || fail "systemctl is-enabled"
in_root dpkg-query --show --showformat='${Conffiles}\n' veinlight | grep -q '/etc/veinlight/veinlight.toml' ||
  fail "/etc/veinlight/veinlight.toml is not a conffile"
[ -f "$root/lib/udev/rules.d/60-veinlight.rules" ] || fail "udev rules missing"
# In the installed root, so that every program the unit names must exist there.
verify=$(in_root systemd-analyze verify --man=no veinlight.service 2>&1) || true
[ -z "$verify" ] || fail "systemd-analyze verify veinlight.service: $verify"
in_root veinlight support-bundle --out /tmp/bundle.tar.gz || fail "veinlight support-bundle"
# (grep without -q reads all of tar's list: exiting early would SIGPIPE tar, a failure under
# pipefail.)
tar -tzf "$root/tmp/bundle.tar.gz" | grep '/versions.txt$' >/dev/null || fail "the support bundle has no versions.txt"

say "reinstall (the upgrade path of the maintainer scripts)"
in_root dpkg -i "$pkg" || fail "dpkg -i over the installed package"
in_root veinlightd --check-config /etc/veinlight/veinlight.toml >/dev/null || fail "--check-config after reinstall"

say "purge"
in_root dpkg --purge veinlight || fail "dpkg --purge"
[ ! -e "$root/var/lib/veinlight" ] || fail "/var/lib/veinlight left after purge"
[ ! -e "$root/etc/systemd/system/multi-user.target.wants/veinlight.service" ] || fail "unit still enabled after purge"
say "ok"
