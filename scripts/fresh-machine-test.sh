#!/usr/bin/env bash
# The fresh-machine test: bootstraps a minimal Debian 12 (bookworm) into a scratch folder,
# clones this repository's committed HEAD into it (no ../shared, no build tree, no packages
# but the base system), installs make, and runs `make demo` there in a chroot:
# scripts/install-deps.sh must install everything else, the configure must succeed, the demo
# must render. With --test it then
# runs `make test` too. Needs root and debootstrap (`scripts/install-deps.sh --dev`), a few GB
# of disk and the Debian archive.
#
#   scripts/fresh-machine-test.sh [--test] [--source REPO] [--keep DIR] [--jobs N] [--wrap CMD]
#   --test      also run `make test` (builds the test suites and benchmarks, runs ctest)
#   --source    the repository whose HEAD is cloned (default: the one this script is in)
#   --keep DIR  bootstrap into DIR and leave it there (default: a temporary folder, removed)
#   --jobs N    build jobs inside the chroot (default: nproc)
#   --wrap CMD  run the build steps (make demo, make test) as `CMD chroot ...`, e.g. a job
#               slot on a shared machine
# Prints the wall time of each phase. Exit 0 when every phase passed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
run_test=0 keep="" jobs=$(nproc) wrap=""
while [ $# -gt 0 ]; do
  case "$1" in
    --test) run_test=1; shift ;;
    --source) here=$(cd "$2" && pwd); shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --wrap) wrap=$2; shift 2 ;;
    -h | --help) sed -n 2,17p "$0"; exit 0 ;;
    *) echo "usage: $0 [--test] [--source REPO] [--keep DIR] [--jobs N] [--wrap CMD]" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "fresh-machine-test: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "fresh-machine-test: needs debootstrap: run scripts/install-deps.sh --dev" >&2; exit 2; }

root=${keep:-$(mktemp -d "${TMPDIR:-/var/tmp}/tetrast-fresh-XXXXXX")}
mkdir -p "$root"
chmod 755 "$root"  # mktemp's 0700 keeps apt's _apt user out of the chroot's cache
mounts=()
cleanup() {
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done
  if [ -z "$keep" ]; then
    # Never delete through a mount that is still there (it would reach the host's /dev).
    if findmnt -rn -o TARGET | grep -q "^$root/"; then
      echo "fresh-machine-test: $root still has mounts; not removed" >&2
    else
      rm -rf --one-file-system "$root"
    fi
  fi
}
trap cleanup EXIT
phase() { printf '== %s\n' "$1"; t0=$SECONDS; }
took() { printf '   %s: %d s\n' "$1" $((SECONDS - t0)); times+=("$1 $((SECONDS - t0)) s"); }
times=()

# The Debian mirror and apt sources of this machine, so that the chroot sees the same archive
# (including security updates); debootstrap's default mirror when there are none.
mirror=""
if [ -f /etc/apt/sources.list.d/debian.sources ]; then
  mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources)
elif [ -f /etc/apt/sources.list ]; then
  mirror=$(awk '$1 == "deb" && $3 ~ /^bookworm$/ {print $2; exit}' /etc/apt/sources.list)
fi

phase "debootstrap bookworm (minbase) into $root"
if [ ! -x "$root/bin/bash" ]; then
  # shellcheck disable=SC2086
  debootstrap --variant=minbase bookworm "$root" $mirror > "$root.debootstrap.log" 2>&1 ||
    { tail -20 "$root.debootstrap.log" >&2; exit 1; }
fi
rm -f "$root.debootstrap.log"
if [ -f /etc/apt/sources.list.d/debian.sources ]; then
  cp /etc/apt/sources.list.d/debian.sources "$root/etc/apt/sources.list.d/"
  rm -f "$root/etc/apt/sources.list"  # debootstrap's one-line copy of the same archive
elif [ -f /etc/apt/sources.list ]; then
  cp /etc/apt/sources.list "$root/etc/apt/sources.list"
fi
cp /etc/resolv.conf "$root/etc/resolv.conf"
took "debootstrap"

for m in proc sys dev dev/pts dev/shm; do
  mkdir -p "$root/$m"
  case $m in
    proc) mount -t proc proc "$root/proc" ;;
    sys) mount -t sysfs sys "$root/sys" ;;
    *) mount --bind "/$m" "$root/$m" ;;
  esac
  mounts+=("$root/$m")
done

phase "clean clone of $(git -C "$here" rev-parse --short HEAD) into /home/tetrast (no ../shared)"
rm -rf "$root/home/tetrast"
git clone --quiet --no-hardlinks "$here" "$root/home/tetrast"
took "clone"

in_chroot() {
  # A clean environment: nothing of the host's (no TETRAST_DATA, no compiler cache).
  env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    DEBIAN_FRONTEND=noninteractive TERM=dumb "$@"
}
# A minimal Debian has no make: the one package a user installs by hand before `make demo`
# (README). Everything else comes from scripts/install-deps.sh.
phase "apt-get install make"
in_chroot chroot "$root" bash -c 'apt-get update -qq && apt-get install -y -qq --no-install-recommends make >/dev/null'
took "install make"

phase "make deps (scripts/install-deps.sh in the chroot)"
in_chroot chroot "$root" bash -c 'cd /home/tetrast && make deps'
took "make deps"

phase "make demo"
# shellcheck disable=SC2086
in_chroot $wrap chroot "$root" bash -c "cd /home/tetrast && make demo JOBS=$jobs"
for f in out/demo/preint_gf3.png out/demo/reference.exr out/demo/spx_gf3.png out/demo/index.html; do
  [ -s "$root/home/tetrast/$f" ] || { echo "fresh-machine-test: make demo did not write $f" >&2; exit 1; }
done
took "make demo"

if [ "$run_test" = 1 ]; then
  phase "make test"
  # shellcheck disable=SC2086
  in_chroot $wrap chroot "$root" bash -c "cd /home/tetrast && make test JOBS=$jobs" |
    tee "$root/make-test.log"
  skipped=$(grep -cE '\*\*\*(Skipped|Not Run)' "$root/make-test.log" || true)
  echo "   tests skipped or not run: $skipped"
  took "make test"
fi

echo "fresh-machine-test: passed ($(IFS=,; echo "${times[*]}"))"
