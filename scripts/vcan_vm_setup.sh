#!/usr/bin/env bash
# Prepares what tests/vcan/run_in_vm.sh needs to run test programs against the real Linux CAN
# stack (vcan) inside a small qemu VM, on a host whose own kernel has no CAN support.
# Usage: scripts/vcan_vm_setup.sh [CACHE_DIR]
#   CACHE_DIR defaults to $EXOHIL_VM_CACHE, else ${XDG_CACHE_HOME:-$HOME/.cache}/exohil/vcan-vm.
# Idempotent and quiet-fast when everything is there (no apt call at all then):
#   1. installs the Debian packages qemu-system-x86 busybox-static cpio xz-utils if missing;
#   2. when CACHE_DIR/kernel/ is not complete yet: downloads the current Debian kernel package
#      (the one linux-image-amd64 depends on, or $EXOHIL_VM_KERNEL_PKG) with `apt-get download`,
#      unpacks it with `dpkg -x` (nothing is installed on the host), and keeps only
#        CACHE_DIR/kernel/vmlinuz             the kernel, as packaged (bzImage)
#        CACHE_DIR/kernel/vmlinux             the same kernel uncompressed (ELF, PVH entry): qemu
#                                             boots it in ~3 s instead of ~5.5 s without KVM, as
#                                             the bzImage's xz decompression is slow under TCG
#        CACHE_DIR/kernel/boot                which of the two run_in_vm.sh boots
#        CACHE_DIR/kernel/modules/*.ko        can, can-raw, can-dev, vcan (decompressed)
#        CACHE_DIR/kernel/modules.load        the module file names in load (dependency) order
#        CACHE_DIR/kernel/VERSION             kernel release, package name and version
# Exits non-zero with a message naming what is missing when it cannot finish.
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail

# The modules the VM loads, by module name (as in modinfo's depends= field).
modules=(can can-raw can-dev vcan)
host_packages=(qemu-system-x86 busybox-static cpio xz-utils)

die() { echo "vcan_vm_setup: error: $*" >&2; exit 1; }
say() { echo "vcan_vm_setup: $*"; }

cache="${1:-${EXOHIL_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/exohil/vcan-vm}}"
kdir="$cache/kernel"

sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
apt_updated=0
apt_update() {
  if [ "$apt_updated" -eq 0 ]; then
    "${sudo_cmd[@]}" apt-get update -qq || die "apt-get update failed"
    apt_updated=1
  fi
}

# 1. Host packages (one dpkg-query for all of them).
missing=()
for p in "${host_packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)"
  [[ "$status" == *"install ok installed"* ]] || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${missing[*]}"
  apt_update
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null \
    || die "apt-get install ${missing[*]} failed"
fi
for c in qemu-system-x86_64 busybox cpio xz; do
  command -v "$c" > /dev/null || die "'$c' not found after installing ${host_packages[*]}"
done

# 2. Kernel and modules, unless already cached.
cache_complete() {
  [ -s "$kdir/VERSION" ] && [ -s "$kdir/vmlinuz" ] && [ -s "$kdir/modules.load" ] || return 1
  [ -s "$kdir/boot" ] && [ -s "$kdir/$(head -n1 "$kdir/boot")" ] || return 1
  local m
  for m in "${modules[@]}"; do [ -s "$kdir/modules/$m.ko" ] || return 1; done
}
if cache_complete; then
  [ ${#missing[@]} -gt 0 ] && say "kernel already cached in $kdir ($(head -n1 "$kdir/VERSION"))"
  exit 0
fi

mkdir -p "$cache" || die "cannot create $cache"
work="$(mktemp -d "$cache/.setup.XXXXXX")"
trap 'rm -rf "$work"' EXIT

pkg="${EXOHIL_VM_KERNEL_PKG:-}"
if [ -z "$pkg" ]; then
  find_pkg() {
    apt-cache depends linux-image-amd64 2>/dev/null \
      | awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9].*-amd64$/ && !n++ { print $2 }'
  }
  pkg="$(find_pkg)"
  if [ -z "$pkg" ]; then apt_update; pkg="$(find_pkg)"; fi
  [ -n "$pkg" ] || die "apt-cache depends linux-image-amd64 names no kernel package"
fi
case "$pkg" in *-unsigned* | *-dbg*) die "use a signed, non-debug kernel package, not $pkg" ;; esac

say "downloading $pkg"
download() {
  local opts=()
  # As root, apt drops to the _apt user, which cannot write into $work: stay root for this.
  [ "$(id -u)" -eq 0 ] && opts=(-o APT::Sandbox::User=root)
  (cd "$work" && apt-get download -qq "${opts[@]}" "$pkg")
}
if ! download; then
  apt_update
  download || die "apt-get download $pkg failed"
fi
deb="$(find "$work" -maxdepth 1 -name "${pkg}_*.deb" -print -quit)"
[ -n "$deb" ] || die "apt-get download $pkg left no .deb in $work"

say "unpacking $(basename "$deb")"
dpkg -x "$deb" "$work/root" || die "dpkg -x $deb failed"
vmlinuz="$(find "$work/root/boot" -maxdepth 1 -name 'vmlinuz-*' -print -quit)"
[ -n "$vmlinuz" ] || die "$pkg has no /boot/vmlinuz-*"
release="${vmlinuz##*/vmlinuz-}"
moddir="$work/root/lib/modules/$release/kernel"
[ -d "$moddir" ] || die "$pkg has no lib/modules/$release/kernel"

new="$work/kernel"
mkdir -p "$new/modules"
cp "$vmlinuz" "$new/vmlinuz"

# Copies (and decompresses) module $1 into $new/modules/$1.ko.
extract_module() {
  local name="$1" f
  f="$(find "$moddir" \( -name "$name.ko" -o -name "$name.ko.xz" -o -name "$name.ko.zst" \
        -o -name "$name.ko.gz" \) -print -quit)"
  [ -n "$f" ] || die "module $name not found in $pkg"
  case "$f" in
    *.ko) cp "$f" "$new/modules/$name.ko" ;;
    *.ko.xz) xz -dc "$f" > "$new/modules/$name.ko" ;;
    *.ko.gz) gzip -dc "$f" > "$new/modules/$name.ko" ;;
    *.ko.zst)
      command -v zstd > /dev/null || die "$f is zstd-compressed: apt-get install zstd"
      zstd -qdc "$f" > "$new/modules/$name.ko" ;;
  esac
  say "module $name <- ${f#"$moddir"/}"
}
# The depends= field of a module's .modinfo section (comma-separated module names).
module_depends() {
  tr '\0' '\n' < "$new/modules/$1.ko" | sed -n 's/^depends=//p'
}

for m in "${modules[@]}"; do extract_module "$m"; done

# Load order: a module after everything it depends on; every dependency must be in the list.
order=()
declare -A placed=()
place() {
  local m="$1" d deps
  [ "${placed[$m]:-}" = visiting ] && die "dependency cycle at $m"
  [ -n "${placed[$m]:-}" ] && return 0
  placed[$m]=visiting
  deps="$(module_depends "$m")"
  for d in ${deps//,/ }; do
    [ -f "$new/modules/$d.ko" ] || die "module $m depends on $d, which is not in: ${modules[*]}"
    place "$d"
  done
  placed[$m]=1
  order+=("$m")
}
for m in "${modules[@]}"; do place "$m"; done
printf '%s.ko\n' "${order[@]}" > "$new/modules.load"
for m in "${order[@]}"; do
  say "  $m depends on: $(module_depends "$m" | sed 's/^$/(nothing)/')"
done

# The uncompressed kernel, for qemu's PVH boot (needs CONFIG_PVH): the bzImage's payload starts
# at the first xz (or gzip) magic. Any failure here only means booting the slower vmlinuz.
boot=vmlinuz
config="$work/root/boot/config-$release"
if [ -f "$config" ] && grep -qx 'CONFIG_PVH=y' "$config"; then
  for magic in '\xfd7zXZ\x00' '\x1f\x8b\x08\x00'; do
    off="$(LC_ALL=C grep -obUaP "$magic" "$new/vmlinuz" | cut -d: -f1 | head -n1 || true)"
    [ -n "$off" ] || continue
    case "$magic" in
      *XZ*) unpack=(xz -dc --single-stream) ;;
      *) unpack=(gzip -dc) ;;
    esac
    tail -c +$((off + 1)) "$new/vmlinuz" | "${unpack[@]}" > "$new/vmlinux" 2> /dev/null || true
    if [ "$(head -c 4 "$new/vmlinux" | tr -d '\0')" = $'\x7fELF' ]; then
      boot=vmlinux
      break
    fi
    rm -f "$new/vmlinux"
  done
fi
echo "$boot" > "$new/boot"
if [ "$boot" = vmlinux ]; then
  say "extracted the uncompressed kernel (vmlinux, PVH boot)"
else
  say "no uncompressed kernel could be extracted; run_in_vm.sh boots vmlinuz (slower)"
fi

version="$(dpkg-deb -f "$deb" Version)"
printf '%s\n%s %s\n' "$release" "$pkg" "$version" > "$new/VERSION"

# Swap the finished directory in, so a partial run never leaves a cache that looks complete.
rm -rf "$kdir"
mv "$new" "$kdir"
say "cached kernel $release ($pkg $version) in $kdir, load order: ${order[*]}"
