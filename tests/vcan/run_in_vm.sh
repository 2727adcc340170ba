#!/usr/bin/env bash
# Runs a test script inside a small qemu VM whose Linux kernel has the real CAN stack, with
# the virtual CAN interfaces vcan0 and vcan1 up; for hosts whose own kernel has no AF_CAN.
#
# Usage: tests/vcan/run_in_vm.sh [--cache DIR] [--timeout SECONDS] [--out LOGFILE] [--verbose]
#                                SCRIPT [FILE...]
#   SCRIPT      a shell script (busybox sh) run in the VM as `sh /opt/test/run.sh`, in /opt/test
#   FILE...     programs and data it needs, each copied to /opt/test/<basename>; ELF files bring
#               along every shared library ldd lists and the dynamic loader; directories are
#               copied whole (their ELF files bring their libraries too)
#   --cache     what scripts/vcan_vm_setup.sh prepared (default $EXOHIL_VM_CACHE, else
#               ${XDG_CACHE_HOME:-$HOME/.cache}/exohil/vcan-vm)
#   --timeout   seconds for the whole boot + run + poweroff (default 300)
#   --out       keep the VM's console log there (it is printed anyway when the run fails)
#   --verbose   stream the console while the VM runs
# Environment: EXOHIL_VM_MEM (default 512M), EXOHIL_VM_SMP (vCPUs, default 2),
#   EXOHIL_VM_KVM=1 (use /dev/kvm; by default TCG, which boots and runs the tests in 4-5 s
#   here, while this host's KVM stops the VM with "KVM internal error" after 55 s: then the run
#   boots again under TCG), EXOHIL_VM_APPEND (extra kernel command line),
#   EXOHIL_VM_KEEP_TMP=1 (keep the temp dir with the initramfs, for debugging).
#
# In the VM: busybox, the modules can can-raw can-dev vcan loaded, vcan0 and vcan1 up, lo up
# (with multicast, and a 224.0.0.0/4 route so DDS discovery works on lo), tmpfs on /tmp,
# /dev/shm and /run, HOME=/tmp, PATH=/opt/test:/bin:/sbin:/usr/bin:/usr/sbin, root user.
#
# Exit status: the script's own exit status; 124 when the timeout struck (qemu killed);
# 125 when the VM printed no result (kernel panic, broken initramfs, qemu error);
# 77 when the cache or a host tool is missing (run scripts/vcan_vm_setup.sh), which ctest
# can count as skipped with SKIP_RETURN_CODE 77; 2 for bad usage.
set -euo pipefail

usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; }
die() { echo "run_in_vm: error: $*" >&2; exit "${2:-2}"; }
skip() {
  echo "run_in_vm: SKIP: $* -- run scripts/vcan_vm_setup.sh${cache_arg:+ $cache_arg} first" >&2
  exit 77
}

cache="${EXOHIL_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/exohil/vcan-vm}"
cache_arg=""
timeout_s=300
out=""
verbose=0
while [ $# -gt 0 ]; do
  case "$1" in
    --cache) [ $# -ge 2 ] || die "--cache needs a directory"; cache="$2"; cache_arg="$2"; shift 2 ;;
    --cache=*) cache="${1#*=}"; cache_arg="$cache"; shift ;;
    --timeout) [ $# -ge 2 ] || die "--timeout needs seconds"; timeout_s="$2"; shift 2 ;;
    --timeout=*) timeout_s="${1#*=}"; shift ;;
    --out) [ $# -ge 2 ] || die "--out needs a file"; out="$2"; shift 2 ;;
    --out=*) out="${1#*=}"; shift ;;
    --verbose | -v) verbose=1; shift ;;
    -h | --help) usage; exit 0 ;;
    --) shift; break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) break ;;
  esac
done
[ $# -ge 1 ] || { usage >&2; exit 2; }
if ! [[ "$timeout_s" =~ ^[0-9]+$ ]] || [ "$timeout_s" -eq 0 ]; then
  die "--timeout wants whole seconds > 0"
fi
script="$1"
shift
[ -f "$script" ] || die "no such script: $script"
for f in "$@"; do [ -e "$f" ] || die "no such file: $f"; done
mem="${EXOHIL_VM_MEM:-512M}"
smp="${EXOHIL_VM_SMP:-2}"

kdir="$cache/kernel"
kernel="$kdir/$(head -n1 "$kdir/boot" 2> /dev/null || echo vmlinuz)"
if [ ! -s "$kernel" ] || [ ! -s "$kdir/modules.load" ]; then skip "no VM kernel in $kdir"; fi
while read -r m; do
  [ -s "$kdir/modules/$m" ] || skip "module $m missing from $kdir/modules"
done < "$kdir/modules.load"
for c in qemu-system-x86_64 cpio ldd; do command -v "$c" > /dev/null || skip "'$c' not found"; done
busybox="$(command -v busybox || true)"
[ -n "$busybox" ] || skip "busybox not found (Debian package busybox-static)"
# A static busybox: ldd says "not a dynamic executable" (and exits non-zero) for it.
if ldd "$busybox" > /dev/null 2>&1; then skip "$busybox is not static (install busybox-static)"; fi

tmp="$(mktemp -d "${TMPDIR:-/tmp}/exohil-vm.XXXXXX")"
qemu_pid=""
tail_pid=""
# shellcheck disable=SC2317  # called by the EXIT trap
cleanup() {
  if [ -n "$qemu_pid" ]; then kill "$qemu_pid" 2> /dev/null || true; fi
  if [ -n "$tail_pid" ]; then kill "$tail_pid" 2> /dev/null || true; fi
  if [ "${EXOHIL_VM_KEEP_TMP:-0}" = 1 ]; then
    echo "run_in_vm: kept $tmp (EXOHIL_VM_KEEP_TMP=1)" >&2
  else
    rm -rf "$tmp"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

root="$tmp/root"
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,etc,proc,sys,dev,tmp,run,root,opt/test,lib/modules}

# busybox; /init makes its applet links (busybox --install -s) before anything else.
cp "$busybox" "$root/bin/busybox"
ln -s busybox "$root/bin/sh"

# Kernel modules, in the load order vcan_vm_setup.sh worked out.
cp "$kdir"/modules/*.ko "$root/lib/modules/"
cp "$kdir/modules.load" "$root/lib/modules/modules.load"

# Shared libraries: each is copied to the very path ldd resolved it to (symlinks followed), and
# the directories go into /etc/ld.so.conf (and ld.so.cache) so the loader finds them again.
declare -A libdirs=()
add_lib() {
  local src="$1"
  [ -e "$root$src" ] && return 0
  mkdir -p "$root$(dirname "$src")"
  cp -L "$src" "$root$src"
  libdirs[$(dirname "$src")]=1
}
add_elf_deps() {
  local elf="$1" line lib
  local listing
  # A static program or a non-program ELF (object file): nothing to bring.
  listing="$(ldd "$elf" 2> /dev/null)" || return 0
  while read -r line; do
    case "$line" in
      *"=> not found"*) die "$elf: shared library ${line%% *} not found on the host (ldd)" 1 ;;
      *"=> /"*) lib="${line#*=> }"; lib="${lib%% (*}"; add_lib "$lib" ;;
      /*) lib="${line%% (*}"; add_lib "$lib" ;;  # the dynamic loader
    esac
  done <<< "$listing"
  # glibc dlopens libgcc_s for pthread_cancel and backtraces; bring it along when it exists.
  lib="$(ldconfig -p 2> /dev/null | awk '/libgcc_s\.so\.1 .*x86-64/ && !n++ { print $NF }')"
  [ -n "$lib" ] && add_lib "$lib"
  return 0
}
is_elf() { [ "$(head -c 4 "$1" 2> /dev/null | tr -d '\0')" = $'\x7fELF' ]; }

declare -A seen=([run.sh]=1)
for f in "$@"; do
  name="$(basename "$f")"
  [ -z "${seen[$name]:-}" ] || die "two files named $name (or one named run.sh) for /opt/test"
  seen[$name]=1
  cp -RL "$f" "$root/opt/test/$name"
  if [ -d "$f" ]; then
    while IFS= read -r -d '' g; do
      is_elf "$g" && add_elf_deps "$g"
    done < <(find "$root/opt/test/$name" -type f -print0)
  elif is_elf "$f"; then
    add_elf_deps "$f"
  fi
done
cp "$script" "$root/opt/test/run.sh"

if [ ${#libdirs[@]} -gt 0 ]; then
  printf '%s\n' "${!libdirs[@]}" | sort > "$root/etc/ld.so.conf"
  # Without a cache the loader still tries its default dirs; LD_LIBRARY_PATH is the fallback.
  ldconfig -r "$root" 2> /dev/null || printf '%s\n' "${!libdirs[@]}" > "$root/etc/ld.library.path"
fi

cat > "$root/etc/passwd" << 'EOF'
root:x:0:0:root:/tmp:/bin/sh
nobody:x:65534:65534:nobody:/nonexistent:/bin/false
EOF
cat > "$root/etc/group" << 'EOF'
root:x:0:
nogroup:x:65534:
EOF
cat > "$root/etc/hosts" << 'EOF'
127.0.0.1 localhost exohil-vm
::1 localhost ip6-localhost ip6-loopback
EOF
echo exohil-vm > "$root/etc/hostname"
echo 'hosts: files' > "$root/etc/nsswitch.conf"

cat > "$root/init" << 'EOF'
#!/bin/sh
# exohil VM init: CAN modules, vcan0/vcan1, run /opt/test/run.sh, print the result, power off.
/bin/busybox --install -s
export PATH=/opt/test:/bin:/sbin:/usr/bin:/usr/sbin HOME=/tmp USER=root LOGNAME=root TMPDIR=/tmp
export TERM=dumb
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2>/dev/null
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /dev/pts
mount -t tmpfs -o mode=1777 tmpfs /tmp
mount -t tmpfs -o mode=1777 tmpfs /dev/shm
mount -t tmpfs -o mode=755 tmpfs /run
exec 0</dev/null
[ -r /etc/ld.library.path ] && export LD_LIBRARY_PATH="$(tr '\n' ':' < /etc/ld.library.path)"

result() {
  echo
  echo "EXOHIL_VM_RESULT rc=$1"
  poweroff -f
  sleep 5
}
fail() { echo "exohil-vm: setup failed: $*"; result 125; }

hostname exohil-vm
while read -r m; do
  insmod "/lib/modules/$m" || fail "insmod $m"
done < /lib/modules/modules.load
ip link set lo up || fail "lo up"
ip link set lo multicast on 2>/dev/null
ip route add 224.0.0.0/4 dev lo 2>/dev/null
for i in vcan0 vcan1; do
  ip link add dev "$i" type vcan || fail "ip link add $i type vcan"
  ip link set up "$i" || fail "ip link set up $i"
done
echo "exohil-vm: kernel $(uname -r), vcan0 vcan1 up, running run.sh"

cd /opt/test
sh /opt/test/run.sh
result "$?"
EOF
chmod 755 "$root/init" "$root/opt/test/run.sh"

(cd "$root" && find . -print0 | cpio --null -o -H newc --quiet) > "$tmp/initramfs.cpio" \
  || die "cpio failed" 125

accel=(-accel tcg -cpu max)
if [ "${EXOHIL_VM_KVM:-0}" = 1 ] && [ -e /dev/kvm ] && (exec 3<> /dev/kvm) 2> /dev/null; then
  accel=(-enable-kvm -cpu host)
fi
log="${out:-$tmp/console.log}"
mkdir -p "$(dirname "$log")"
: > "$log"
append="console=ttyS0 panic=-1 oops=panic quiet loglevel=4 ${EXOHIL_VM_APPEND:-}"

start=$(date +%s.%N)
# One boot; sets timed_out, kvm_failed and qemu_rc.
boot() {
  # qemu runs under timeout(1) as a safety net: should this script itself be killed with SIGKILL,
  # qemu still dies 30 s after the deadline. A TERM to timeout is passed on to qemu.
  timeout -s KILL $((timeout_s + 30)) qemu-system-x86_64 "${accel[@]}" -m "$mem" -smp "$smp" \
    -nodefaults -no-user-config -display none -monitor none -serial stdio -no-reboot \
    -kernel "$kernel" -initrd "$tmp/initramfs.cpio" -append "$append" \
    < /dev/null >> "$log" 2>&1 &
  qemu_pid=$!
  if [ "$verbose" = 1 ]; then
    tail -n +1 -f --pid="$qemu_pid" "$log" &
    tail_pid=$!
  fi
  # Wait for qemu, at most timeout_s seconds (checked 10 times a second). A KVM that cannot
  # emulate an instruction (seen on a nested-virtualisation host: "KVM internal error", the VM
  # stopped for good) ends the wait at once.
  local deadline=$((timeout_s * 10)) ticks=0
  kvm_failed=0
  while kill -0 "$qemu_pid" 2> /dev/null && [ "$ticks" -lt "$deadline" ]; do
    sleep 0.1
    ticks=$((ticks + 1))
    if [ $((ticks % 10)) -eq 0 ] && grep -q "^KVM internal error" "$log"; then kvm_failed=1; break; fi
  done
  timed_out=0
  if kill -0 "$qemu_pid" 2> /dev/null; then
    [ "$kvm_failed" = 1 ] || timed_out=1
    kill "$qemu_pid" 2> /dev/null || true
    for _ in 1 2 3 4 5 6 7 8 9 10; do
      kill -0 "$qemu_pid" 2> /dev/null || break
      sleep 0.2
    done
    kill -9 "$qemu_pid" 2> /dev/null || true
  fi
  qemu_rc=0
  wait "$qemu_pid" 2> /dev/null || qemu_rc=$?
  qemu_pid=""
  # (qemu may also have ended right after saying it)
  if grep -q "^KVM internal error" "$log"; then kvm_failed=1; timed_out=0; fi
  if [ -n "$tail_pid" ]; then wait "$tail_pid" 2> /dev/null || true; tail_pid=""; fi
}
boot
if [ "$kvm_failed" = 1 ]; then
  echo "run_in_vm: KVM failed on this host (\"KVM internal error\": an instruction it could not" \
    "emulate); booting again under TCG (the default without EXOHIL_VM_KVM=1)" >&2
  mv "$log" "$log.kvm"
  : > "$log"
  accel=(-accel tcg -cpu max)
  boot
fi
elapsed=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }')

# Serial consoles end lines with \r\n.
sed -i 's/\r$//' "$log"
show_log() {
  [ "$verbose" = 1 ] && return 0
  echo "----- VM console${out:+ (kept in $out)} -----" >&2
  cat "$log" >&2
  echo "----- end of VM console -----" >&2
}

if [ "$timed_out" = 1 ]; then
  show_log
  echo "run_in_vm: TIMEOUT: the VM did not finish within ${timeout_s} s; qemu killed" >&2
  exit 124
fi
rc="$(sed -n 's/^EXOHIL_VM_RESULT rc=\([0-9][0-9]*\)$/\1/p' "$log" | tail -n1)"
if [ -z "$rc" ]; then
  show_log
  echo "run_in_vm: ERROR: the VM printed no EXOHIL_VM_RESULT line (qemu exit $qemu_rc after" \
    "${elapsed} s): kernel panic, broken initramfs or qemu failure; see the console above" >&2
  exit 125
fi
if [ "$rc" != 0 ]; then
  show_log
  echo "run_in_vm: FAILED: run.sh exited $rc in the VM (${elapsed} s)" >&2
else
  # The script's own output: what came between init's banner and the result line.
  [ "$verbose" = 1 ] || sed -n '/^exohil-vm: kernel /,/^EXOHIL_VM_RESULT /p' "$log" \
    | sed '1d;$d' | sed '${/^$/d}'
  echo "run_in_vm: ok: run.sh exited 0 in the VM (${elapsed} s)"
fi
exit "$rc"
