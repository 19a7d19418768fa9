#!/usr/bin/env bash
# run-in-vm.sh - runs a command inside a throw-away qemu VM that boots Debian's own kernel with
# virtual devices: vivid (two V4L2 capture devices), vimc (a media-controller camera that
# libcamera drives), gpio-sim (a GPIO chip whose lines are the LEDs and the trigger) and vkms
# (a KMS display with a writeback connector). The guest runs this machine's root file system
# (shared read-only over 9p, writable through a tmpfs overlay whose changes are thrown away),
# so binaries built here run there unchanged.
#
#   tests/hil/run-in-vm.sh [--build-only] [--] 'command'
#
# Prints the command's stdout/stderr and exits with its status; 124 = timeout, 125 = the VM or
# the harness failed (the console tail is printed). Inside the guest VEINLIGHT_HIL=1 is set;
# that is how the hil tests know they run on the virtual devices.
#
# Debian does not build vkms, gpio-sim or vimc, so the first run builds these three modules
# out of tree from linux-source against the matching headers (about 2 minutes, ~120 MB of
# packages downloaded) and packs them with Debian's own modules into a small initramfs. All of
# it is cached under $VEINLIGHT_HIL_CACHE/<kernel ABI>; later runs only boot (about 8 s).
#
# Knobs (environment):
#   VEINLIGHT_HIL_CACHE    cache folder                         (/var/cache/veinlight-hil)
#   VEINLIGHT_HIL_KVER     kernel ABI, e.g. 6.1.0-58-amd64      (what linux-image-amd64 names)
#   VEINLIGHT_HIL_MEM      guest RAM, MiB                       (1024)
#   VEINLIGHT_HIL_SMP      guest CPUs                           (2)
#   VEINLIGHT_HIL_TIMEOUT  seconds before the VM is killed      (900)
#   VEINLIGHT_HIL_RW       host folder mounted read-write at the same path (test reports)
#   VEINLIGHT_HIL_ENV      names of host variables passed into the guest
#   VEINLIGHT_HIL_VERBOSE=1  stream the guest console to stderr
#   VEINLIGHT_HIL_TIMING=1   print boot and run times to stderr
#
# The virtual devices, as the tests expect them (tests/hil/hil_env.h names them in C++):
#   vivid   2 instances (n_devs=2) of one platform device vivid.0, capture nodes only:
#           vivid-000-vid-cap single-planar, vivid-001-vid-cap multi-planar
#   vimc    platform device vimc.0; libcamera shows its 'Sensor B'
#   vkms    enable_writeback=1; connector Virtual-1 plus Writeback-1
#   gpio-sim chip labelled "veinlight-hil", 8 lines; line 0 is named NIR_LEDS, line 1
#            CAM_TRIGGER, the others unnamed
set -euo pipefail

CACHE=${VEINLIGHT_HIL_CACHE:-/var/cache/veinlight-hil}
MEM=${VEINLIGHT_HIL_MEM:-1024}
SMP=${VEINLIGHT_HIL_SMP:-2}
TIMEOUT=${VEINLIGHT_HIL_TIMEOUT:-900}
# Bump when the module build changes, so that caches rebuild. (The init is packed at each run.)
MODULES_VERSION=1

say() { echo "hil: $*" >&2; }
die() { say "ERROR: $*"; exit 125; }

apt_version() { apt-cache show "$1" 2>/dev/null | awk '/^Version:/{print $2; exit}'; }

kernel_abi() {
    if [[ -n ${VEINLIGHT_HIL_KVER:-} ]]; then echo "$VEINLIGHT_HIL_KVER"; return; fi
    local k
    k=$(apt-cache depends linux-image-amd64 2>/dev/null |
        sed -n 's/^ *Depends: linux-image-\([0-9].*-amd64\)$/\1/p' | head -1)
    if [[ -z $k ]]; then
        # No apt lists (a fresh container): take the newest cache, else update the lists.
        k=$(find "$CACHE" -mindepth 1 -maxdepth 1 -name '*-amd64' -printf '%f\n' 2>/dev/null |
            sort -V | tail -1)
    fi
    if [[ -z $k ]]; then
        apt-get update -qq >&2 || true
        k=$(apt-cache depends linux-image-amd64 2>/dev/null |
            sed -n 's/^ *Depends: linux-image-\([0-9].*-amd64\)$/\1/p' | head -1)
    fi
    [[ -n $k ]] || die "cannot tell the kernel ABI (set VEINLIGHT_HIL_KVER)"
    echo "$k"
}

check_tools() {
    local missing=() t
    for t in qemu-system-x86_64 cpio gzip make gcc-12 objcopy strip xz flock; do
        command -v "$t" >/dev/null || missing+=("$t")
    done
    # The initramfs needs a statically linked busybox with modprobe/depmod (busybox-static).
    # grep reads the whole list: with -q it exits at the match, busybox then dies of SIGPIPE
    # and pipefail fails the test (3 runs in 5 here).
    if ! [[ -x /bin/busybox ]] || ldd /bin/busybox >/dev/null 2>&1 ||
        ! /bin/busybox --list | grep -x depmod >/dev/null; then
        missing+=("busybox-static")
    fi
    [[ ${#missing[@]} -eq 0 ]] ||
        die "missing: ${missing[*]} (run toolchain/install-deps.sh --hil)"
}

# ------------------------------------------------------------------------------ build ----
fetch_debs() { # folder version packages...
    local dir=$1 ver=$2 p
    shift 2
    for p in "$@"; do
        compgen -G "$dir/${p}_*.deb" >/dev/null && continue
        (cd "$dir" && apt-get download -q "$p=$ver" >/dev/null 2>&1) ||
            die "apt-get download $p=$ver failed"
    done
}

build_cache() { # abi
    local abi=$1 dir=$CACHE/$1
    local series; series=$(echo "$abi" | cut -d. -f1-2) # 6.1
    local ver; ver=$(apt_version "linux-image-$abi")
    [[ -n $ver ]] || { apt-get update -qq >&2 || true; ver=$(apt_version "linux-image-$abi"); }
    [[ -n $ver ]] || die "apt does not know linux-image-$abi"
    say "building the kernel modules for $abi ($ver) into $dir (once; about 2 minutes)"
    local debs=$dir/debs work=$dir/work
    mkdir -p "$debs"
    rm -rf "$work"
    mkdir -p "$work/root" "$work/mods"
    fetch_debs "$debs" "$ver" "linux-image-$abi" "linux-headers-$abi" \
        "linux-headers-${abi%-amd64}-common" "linux-kbuild-$series" "linux-source-$series"
    # libcamera's vimc pipeline needs its IPA module; keep an extract for hosts without it.
    if ! compgen -G "$debs/libcamera-ipa_*.deb" >/dev/null; then
        (cd "$debs" && apt-get download -q libcamera-ipa >/dev/null 2>&1) || true
    fi
    if compgen -G "$debs/libcamera-ipa_*.deb" >/dev/null; then
        rm -rf "$dir/libcamera-ipa"
        dpkg -x "$debs"/libcamera-ipa_*.deb "$dir/libcamera-ipa"
    fi

    local root=$work/root p
    for p in "linux-image-$abi" "linux-headers-$abi" "linux-headers-${abi%-amd64}-common" \
        "linux-kbuild-$series"; do
        dpkg -x "$debs/${p}"_*.deb "$root"
    done
    local hdr=$root/usr/src/linux-headers-$abi
    # The arch headers include the common ones by absolute path; point them at our extract.
    sed -i "s|include /usr/src/|include $root/usr/src/|" "$hdr/Makefile"

    # The three drivers Debian leaves out, built as modules from the matching source.
    local src=linux-source-$series m=$work/mods
    dpkg-deb --fsys-tarfile "$debs/linux-source-${series}"_*.deb |
        tar -x -O "./usr/src/$src.tar.xz" |
        tar -C "$work" -xJ "$src/drivers/gpu/drm/vkms" "$src/drivers/media/test-drivers/vimc" \
            "$src/drivers/gpio/gpio-sim.c" "$src/drivers/gpio/gpiolib.h" "$src/kernel/irq/irq_sim.c"
    mkdir -p "$m/vkms" "$m/vimc" "$m/gpio-sim"
    cp "$work/$src"/drivers/gpu/drm/vkms/* "$m/vkms/"
    cp "$work/$src"/drivers/media/test-drivers/vimc/* "$m/vimc/"
    sed -i 's/^obj-\$(CONFIG_DRM_VKMS)/obj-m/' "$m/vkms/Makefile"
    sed -i 's/^obj-\$(CONFIG_VIDEO_VIMC)/obj-m/' "$m/vimc/Makefile"
    # gpio-sim needs the interrupt simulator, which Debian does not build either: link it into
    # the module. irq_to_desc() is not exported to modules; generic_handle_irq() does the same.
    cp "$work/$src/drivers/gpio/gpio-sim.c" "$m/gpio-sim/gpio-sim-core.c"
    cp "$work/$src/drivers/gpio/gpiolib.h" "$work/$src/kernel/irq/irq_sim.c" "$m/gpio-sim/"
    sed -i 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_irq(irqnum);/' \
        "$m/gpio-sim/irq_sim.c"
    printf 'gpio-sim-y := gpio-sim-core.o irq_sim.o\nobj-m += gpio-sim.o\n' >"$m/gpio-sim/Makefile"
    local d
    for d in vkms vimc gpio-sim; do
        make -s -C "$hdr" M="$m/$d" -j2 modules >"$m/$d.log" 2>&1 ||
            { cat "$m/$d.log" >&2; die "building $d failed"; }
    done

    # The initramfs: busybox, an init, and the closure of the modules we load.
    local kmods=$root/lib/modules/$abi st=$work/initramfs
    rm -rf "$st"
    mkdir -p "$st"/{bin,proc,sys,dev,lower,rw,newroot,share,lib/modules/$abi/extra}
    declare -A where=() taken=()
    local f n
    while IFS= read -r f; do
        n=$(basename "$f" .ko)
        where[${n//-/_}]=$f
    done < <(find "$kmods/kernel" -name '*.ko')
    for d in vkms vimc gpio-sim; do where[${d//-/_}]=$m/$d/$d.ko; done
    local todo=(virtio_pci 9pnet_virtio 9p overlay configfs vivid vimc vkms gpio_sim) cur deps dst
    while [[ ${#todo[@]} -gt 0 ]]; do
        cur=${todo[0]//-/_}
        todo=("${todo[@]:1}")
        [[ -n ${taken[$cur]:-} ]] && continue
        if [[ -z ${where[$cur]:-} ]]; then
            grep -q "/${cur//_/[-_]}.ko$" "$kmods/modules.builtin" && continue
            die "module $cur not found in $abi"
        fi
        taken[$cur]=1
        f=${where[$cur]}
        if [[ $f == "$m"/* ]]; then
            dst=$st/lib/modules/$abi/extra/
        else
            dst=$st/lib/modules/$abi/${f#"$kmods"/}
            mkdir -p "$(dirname "$dst")"
        fi
        cp "$f" "$dst"
        deps=$(objcopy -O binary --only-section=.modinfo "$f" /dev/stdout | tr '\0' '\n' |
            sed -n 's/^depends=//p' | tr ',' ' ')
        # shellcheck disable=SC2206
        todo+=($deps)
    done
    find "$st/lib/modules" -name '*.ko' -exec strip --strip-debug {} +
    cp "$kmods/modules.builtin" "$kmods/modules.order" "$st/lib/modules/$abi/"
    /bin/busybox depmod -b "$st" "$abi"
    cp /bin/busybox "$st/bin/busybox"
    local a
    for a in sh mount mkdir modprobe cat echo sleep poweroff chroot ln sync chmod mv; do
        ln -sf busybox "$st/bin/$a"
    done
    (cd "$st" && find . | cpio -o -H newc --quiet | gzip -1) >"$dir/base.cpio.gz.new"
    mv "$dir/base.cpio.gz.new" "$dir/base.cpio.gz"
    cp "$root/boot/vmlinuz-$abi" "$dir/vmlinuz.new"
    mv "$dir/vmlinuz.new" "$dir/vmlinuz"
    echo "$MODULES_VERSION" >"$dir/version"
    # Keep the cache small: the kernel, the module archive and the small .debs stay (~90 MB).
    rm -rf "$work" "$debs"/linux-source-*.deb
    say "cache ready: $dir ($(du -sh "$dir" | cut -f1))"
}

# The guest's /init (busybox sh). Its parameters come from /share/params.
guest_init() {
    cat <<'EOF'
#!/bin/sh
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
fatal() {
    echo "hil-init: $*" >/dev/ttyS0
    echo 125 >/share/rc 2>/dev/null
    sync
    poweroff -f
}
modprobe -a virtio_pci 9pnet_virtio 9p overlay configfs || fatal "base modules"
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,cache=none share /share ||
    fatal "mounting the run folder"
. /share/params
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,cache=loose,ro hostroot /lower ||
    fatal "mounting the host root"
mount -t tmpfs -o mode=755 rw /rw
mkdir -p /rw/upper /rw/work
mount -t overlay -o lowerdir=/lower,upperdir=/rw/upper,workdir=/rw/work overlay /newroot ||
    fatal "overlay"
mount -t configfs none /sys/kernel/config
mount -t debugfs none /sys/kernel/debug
# Load order fixes the numbering (vivid's nodes first), but the tests look devices up by name.
modprobe vivid $HIL_VIVID || echo "hil-init: vivid failed" >/dev/ttyS0
modprobe vimc || echo "hil-init: vimc failed" >/dev/ttyS0
modprobe vkms $HIL_VKMS || echo "hil-init: vkms failed" >/dev/ttyS0
if modprobe gpio-sim; then
    G=/sys/kernel/config/gpio-sim/hil
    mkdir $G $G/bank0 $G/bank0/line0 $G/bank0/line1
    echo 8 >$G/bank0/num_lines
    echo veinlight-hil >$G/bank0/label
    echo NIR_LEDS >$G/bank0/line0/name
    echo CAM_TRIGGER >$G/bank0/line1/name
    echo 1 >$G/live || echo "hil-init: gpio-sim did not go live" >/dev/ttyS0
else
    echo "hil-init: gpio-sim failed" >/dev/ttyS0
fi
R=/newroot
for d in proc sys dev; do mount --rbind /$d $R/$d; done
mkdir -p $R/dev/pts $R/dev/shm
mount -t devpts -o newinstance,ptmxmode=0666,mode=620 devpts $R/dev/pts
mount -t tmpfs -o mode=1777 shm $R/dev/shm
mount -t tmpfs -o mode=755 run $R/run
mount -t tmpfs -o mode=1777 tmp $R/tmp
mkdir -p $R/run/veinlight-hil
mount --bind /share $R/run/veinlight-hil
if [ -n "$HIL_RW" ]; then
    mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,cache=none rw $R$HIL_RW ||
        fatal "mounting $HIL_RW"
fi
ln -sf /proc/self/fd $R/dev/fd
# There is no udevd. libcamera only takes devices that udev has initialised, so give every
# character device a minimal udev database entry (tests/hil/hil_env.cpp does the same for
# devices that appear later, after a rebind).
mkdir -p $R/run/udev/data
for d in /sys/dev/char/*; do echo "I:1" >$R/run/udev/data/c${d##*/}; done
chmod 0666 /dev/dri/card* /dev/video* /dev/media* /dev/v4l-subdev* /dev/gpiochip* 2>/dev/null
cat /proc/uptime >/share/t_start
chroot $R /bin/bash /run/veinlight-hil/cmd.sh >/share/stdout 2>/share/stderr </dev/null
echo $? >/share/rc.new
cat /proc/uptime >/share/t_end
mv /share/rc.new /share/rc
sync
poweroff -f
EOF
}

# -------------------------------------------------------------------------------- run ----
main() {
    local build_only=0
    if [[ ${1:-} == --build-only ]]; then build_only=1; shift; fi
    [[ ${1:-} == -- ]] && shift
    if [[ $build_only == 0 && $# -eq 0 ]]; then
        sed -n '2,/^set -euo/p' "$0" | sed '$d' >&2
        exit 2
    fi
    check_tools
    local abi; abi=$(kernel_abi)
    local dir=$CACHE/$abi
    mkdir -p "$CACHE"
    if [[ $(cat "$dir/version" 2>/dev/null) != "$MODULES_VERSION" ]]; then
        # One build at a time; a second caller waits and then finds the cache ready.
        exec 9>"$CACHE/.lock"
        flock 9
        [[ $(cat "$dir/version" 2>/dev/null) == "$MODULES_VERSION" ]] || build_cache "$abi"
        exec 9>&-
    fi
    [[ $build_only == 1 ]] && exit 0

    local run; run=$(mktemp -d "${TMPDIR:-/tmp}/veinlight-hil.XXXXXX")
    local qpid=
    trap '[[ -n $qpid ]] && kill $qpid 2>/dev/null; rm -rf "$run"' EXIT
    {
        printf 'HIL_RW=%q\n' "${VEINLIGHT_HIL_RW:-}"
        # vivid-000 single-planar, vivid-001 multi-planar; capture nodes only.
        echo "HIL_VIVID='n_devs=2 node_types=0x1,0x1 multiplanar=1,2'"
        echo "HIL_VKMS='enable_writeback=1'"
    } >"$run/params"
    # The init is packed at every run into a second archive appended to the cached one (the
    # kernel unpacks them in turn), so changing it needs no rebuild and runs never write the
    # cache.
    mkdir -p "$run/initfs"
    guest_init >"$run/initfs/init"
    chmod 755 "$run/initfs/init"
    (cd "$run/initfs" && echo init | cpio -o -H newc --quiet | gzip -1) >"$run/init.cpio.gz"
    cat "$dir/base.cpio.gz" "$run/init.cpio.gz" >"$run/initrd.img"
    {
        echo 'export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin'
        echo 'export HOME=/root TERM=dumb LANG=C.UTF-8 VEINLIGHT_HIL=1'
        if [[ ! -f /usr/lib/x86_64-linux-gnu/libcamera/ipa_vimc.so && -d $dir/libcamera-ipa ]]; then
            local ipa=$dir/libcamera-ipa
            echo "export LIBCAMERA_IPA_MODULE_PATH=$ipa/usr/lib/x86_64-linux-gnu/libcamera"
            echo "export LIBCAMERA_IPA_PROXY_PATH=$ipa/usr/lib/x86_64-linux-gnu/libcamera"
            echo "export LIBCAMERA_IPA_CONFIG_PATH=$ipa/usr/share/libcamera/ipa"
        fi
        local v
        for v in ${VEINLIGHT_HIL_ENV:-}; do
            [[ -n ${!v+x} ]] && printf 'export %s=%q\n' "$v" "${!v}"
        done
        printf 'cd %q 2>/dev/null || cd /\n' "$PWD"
        printf '%s\n' "$*"
    } >"$run/cmd.sh"
    : >"$run/stdout"
    : >"$run/stderr"
    : >"$run/console.log"

    local rw=()
    [[ -n ${VEINLIGHT_HIL_RW:-} ]] &&
        rw=(-virtfs "local,path=$VEINLIGHT_HIL_RW,mount_tag=rw,security_model=none,multidevs=remap")
    local t0; t0=$(date +%s.%N)
    timeout -k 5 "$TIMEOUT" qemu-system-x86_64 -nodefaults -no-user-config -machine pc \
        -accel tcg,thread=multi -cpu max -smp "$SMP" -m "$MEM" -display none -vga none \
        -monitor none -nic none -no-reboot -serial "file:$run/console.log" \
        -kernel "$dir/vmlinuz" -initrd "$run/initrd.img" \
        -append "console=ttyS0 panic=-1 loglevel=4 rdinit=/init nokaslr mitigations=off tsc=reliable" \
        -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
        -virtfs "local,path=$run,mount_tag=share,security_model=none" \
        "${rw[@]}" >"$run/qemu.log" 2>&1 &
    qpid=$!
    local tails=()
    tail -n +1 -f --pid=$qpid "$run/stdout" &
    tails+=($!)
    tail -n +1 -f --pid=$qpid "$run/stderr" >&2 &
    tails+=($!)
    if [[ ${VEINLIGHT_HIL_VERBOSE:-0} == 1 ]]; then
        tail -n +1 -f --pid=$qpid "$run/console.log" >&2 &
        tails+=($!)
    fi
    local tboot=
    if [[ ${VEINLIGHT_HIL_TIMING:-0} == 1 ]]; then
        while kill -0 $qpid 2>/dev/null && [[ ! -s $run/t_start ]]; do sleep 0.1; done
        tboot=$(date +%s.%N)
    fi
    local qrc=0
    wait $qpid || qrc=$?
    qpid=
    wait "${tails[@]}" 2>/dev/null || true
    if [[ ${VEINLIGHT_HIL_TIMING:-0} == 1 ]]; then
        local t1; t1=$(date +%s.%N)
        say "$(awk -v a="$t0" -v b="${tboot:-$t1}" -v c="$t1" \
            'BEGIN{printf "boot %.1f s, command and power-off %.1f s, total %.1f s", b-a, c-b, c-a}')"
    fi
    if [[ -s $run/rc ]]; then
        local rc; rc=$(cat "$run/rc")
        [[ $rc == 125 ]] && tail -20 "$run/console.log" >&2
        exit "$rc"
    fi
    if [[ $qrc == 124 || $qrc == 137 ]]; then
        say "timeout after ${TIMEOUT} s; console tail:"
        tail -20 "$run/console.log" >&2
        exit 124
    fi
    say "the VM ended without a result (qemu status $qrc); console tail:"
    tail -30 "$run/console.log" >&2
    cat "$run/qemu.log" >&2
    exit 125
}

main "$@"
