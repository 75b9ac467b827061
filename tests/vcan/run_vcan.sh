#!/usr/bin/env bash
# Runs a command where a virtual CAN interface vcan0 exists, and returns its exit status.
#
#   run_vcan.sh COMMAND [ARGS...]
#
# With native vcan (an ordinary Linux kernel with the vcan module) it creates vcan0 (needs root)
# and runs COMMAND directly. Otherwise (this project's CI and dev machines: CONFIG_CAN is not
# set, NOTES section 9) it boots Debian's user-mode Linux (/usr/bin/linux.uml) with the host's
# filesystem as root, loads can, can-raw, can-dev and vcan, creates vcan0, runs COMMAND in the
# same working directory and environment (PATH, VSE_*), and powers off. A system call there
# takes 16-19 us pinned to one CPU (below), 0.2 us natively: the tests make no timing
# assertions.
set -euo pipefail

if [ $# -eq 0 ]; then
  echo "usage: run_vcan.sh COMMAND [ARGS...]" >&2
  exit 2
fi

native_vcan() {
  ip link show vcan0 >/dev/null 2>&1 && return 0
  [ "$(id -u)" -eq 0 ] || return 1
  modprobe vcan 2>/dev/null || true
  ip link add dev vcan0 type vcan 2>/dev/null && ip link set up vcan0
}

if [ "${VSE_FORCE_UML:-0}" != "1" ] && native_vcan; then
  exec "$@"
fi

uml=${VSE_UML:-/usr/bin/linux.uml}
if [ ! -x "$uml" ]; then
  echo "run_vcan.sh: no native vcan and no user-mode Linux ($uml); install user-mode-linux" >&2
  exit 2
fi
kver=$(ls /usr/lib/uml/modules | sort -V | tail -1)
moddir=/usr/lib/uml/modules/$kver/kernel
work=$(mktemp -d /tmp/vse-uml.XXXXXX)
trap 'rm -rf "$work"' EXIT

{
  echo '#!/bin/sh'
  echo 'mount -t proc proc /proc'
  echo 'mount -t sysfs sysfs /sys'
  echo 'mount -t tmpfs tmpfs /run 2>/dev/null'
  echo "for m in $moddir/net/can/can.ko $moddir/net/can/can-raw.ko \\"
  echo "         $moddir/drivers/net/can/dev/can-dev.ko $moddir/drivers/net/can/vcan.ko; do"
  echo '  insmod "$m" || { echo "insmod $m failed"; echo 97 > '"$work"'/status; poweroff -f; }'
  echo 'done'
  echo 'ip link set lo up'
  echo 'ip link add dev vcan0 type vcan && ip link set up vcan0'
  printf 'export PATH=%q HOME=%q VSE_IN_UML=1\n' "$PATH" "${HOME:-/root}"
  { env | grep -E '^VSE_[A-Z_]*=' || true; } | while IFS='=' read -r k v; do printf 'export %s=%q\n' "$k" "$v"; done
  printf 'cd %q\n' "$PWD"
  printf '%q ' "$@"
  echo "> $work/output 2>&1 < /dev/null"
  echo "echo \$? > $work/status"
  echo 'sync'
  echo 'poweroff -f'
} > "$work/init"
chmod +x "$work/init"

# Pinned to one CPU (VSE_UML_CPU, default the last this process may use; "all" leaves it free):
# user-mode Linux runs its kernel and every process it hosts as host processes that wake one
# another through ptrace on each system call, and a wake-up across CPUs is slow on a virtual
# machine. On this project's 2-CPU VMs, pinned, a system call took 16-19 us instead of
# 73-90 us, and 200 cansend runs 3.0-3.7 s instead of 7-28 s.
cpu=${VSE_UML_CPU:-$(sed -n 's/^Cpus_allowed_list:.*[-,	 ]//p' /proc/self/status)}
pin=()
if [ "$cpu" != all ] && command -v taskset >/dev/null; then pin=(taskset -c "$cpu"); fi

umid="vse$$"
"${pin[@]}" "$uml" mem=384M umid="$umid" uml_dir="$work" root=/dev/root rootfstype=hostfs rootflags=/ rw \
  con=null con0=null,fd:2 init="$work/init" < /dev/null > "$work/console" 2>&1 || true

cat "$work/output" 2>/dev/null || true
if [ ! -s "$work/status" ]; then
  echo "run_vcan.sh: user-mode Linux did not report a status; its console:" >&2
  tail -40 "$work/console" >&2
  exit 98
fi
exit "$(cat "$work/status")"
