#!/usr/bin/env bash
# Runs a command in a clean clone of this checkout's HEAD on a fresh Debian 12 system: a
# debootstrap chroot (minbase) with only the packages that a new build machine has, so that what
# the project's scripts forget to install shows up (how the README's figure for a fresh machine
# was measured; docs/build-options.md, "A fresh machine").
#   sudo scripts/fresh-debian.sh [--minimal] [--keep] [-- COMMAND...]
# COMMAND runs in the clone's root (default: bash scripts/test.sh, the README's test command); its
# time is printed at the end. --minimal: only git and ca-certificates on top of minbase, instead of
# the new machine's toolchain (build-essential, cmake, GoogleTest/Mock, Google Benchmark,
# clang-format, clang-tidy, cppcheck, clangd, bear, gdb, valgrind, heaptrack, python3).
# --keep: keep the chroot (its path is printed) instead of removing it.
# Needs root and a Debian mirror (VITA_DEBIAN_MIRROR, default http://deb.debian.org/debian); installs
# debootstrap on the host where it is missing.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
minimal=0 keep=0 command=(bash scripts/test.sh)
while (($#)); do
  case $1 in
    --minimal) minimal=1; shift ;;
    --keep) keep=1; shift ;;
    --) shift; (($#)) && command=("$@"); break ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "fresh-debian.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ $(id -u) -eq 0 ]] || { echo "fresh-debian.sh: needs root (chroot, mount)" >&2; exit 1; }
if ! command -v debootstrap >/dev/null; then
  echo "=== fresh-debian.sh: installing debootstrap"
  apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap >/dev/null
fi

base=(git ca-certificates)
((minimal)) || base+=(build-essential cmake libgtest-dev libgmock-dev libbenchmark-dev clang-format clang-tidy
                      cppcheck clangd bear gdb valgrind heaptrack python3)
chroot_dir=$(mktemp -d /tmp/vita-fresh-debian.XXXXXX)
cleanup() {
  local m
  for m in proc dev sys; do umount -R "$chroot_dir/$m" 2>/dev/null || true; done
  if grep -q " $chroot_dir/" /proc/mounts; then  # never remove through a mount of the host's /dev
    echo "fresh-debian.sh: something is still mounted in $chroot_dir; left in place" >&2
  elif ((keep)); then
    echo "fresh-debian.sh: the chroot is kept in $chroot_dir"
  else
    rm -rf --one-file-system "$chroot_dir"
  fi
}
trap cleanup EXIT

echo "=== fresh-debian.sh: debootstrap bookworm (minbase) in $chroot_dir"
debootstrap --variant=minbase bookworm "$chroot_dir" "${VITA_DEBIAN_MIRROR:-http://deb.debian.org/debian}" \
  >"$chroot_dir.debootstrap.log" 2>&1 || { tail -20 "$chroot_dir.debootstrap.log" >&2; exit 1; }
rm -f "$chroot_dir.debootstrap.log"
cp /etc/resolv.conf "$chroot_dir/etc/"
mount -t proc proc "$chroot_dir/proc"
mount --rbind /dev "$chroot_dir/dev"
mount --rbind /sys "$chroot_dir/sys"
echo "=== fresh-debian.sh: the base packages: ${base[*]}"
chroot "$chroot_dir" env DEBIAN_FRONTEND=noninteractive bash -c \
  "apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends ${base[*]} >/dev/null"
git clone -q "$root" "$chroot_dir/root/vita"
echo "=== fresh-debian.sh: ${command[*]} (clean clone of $(git -C "$root" rev-parse --short HEAD))"
started=$SECONDS
status=0
chroot "$chroot_dir" bash -c 'cd /root/vita && exec "$@"' bash "${command[@]}" || status=$?
echo "=== fresh-debian.sh: '${command[*]}' exited with $status after $((SECONDS - started)) s"
exit "$status"
