#!/usr/bin/env bash
# Checks that an install script really installs everything the build uses, so that a build
# that works only because a package was installed by hand fails here, not on a new machine.
#   scripts/check-deps.sh [--source DIR] [--verbose] INSTALL_SCRIPT
#
# 1. The packages: the `pkgs=( ... )` list of INSTALL_SCRIPT, closed over Depends and
#    Pre-Depends (apt-cache depends --recurse), plus the base system every Debian machine has
#    (Essential and Priority: required packages and their dependencies).
# 2. The files the build uses: CMake configures the source tree (default: this repository)
#    into a scratch folder with --trace-expand. Taken are every file CMake loads from outside
#    the source tree (the dependencies' package configs, CMake's own modules), every existing
#    file named by an absolute path in a command those configs run (IMPORTED_LOCATION, the
#    files an exported target checks for, include and library paths), and every FILEPATH
#    entry of the resulting cache (compilers, the build tool, find_program/find_library).
# 3. Each file must belong (dpkg -S, after resolving symlinks) to a package of 1. A file of a
#    package outside 1, or of no package at all, is an error naming the file, its package and
#    the line that referenced it.
# Exit 0 all covered, 1 something is not, 2 usage or a configure that failed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
src=$here verbose=0 script=""
while [ $# -gt 0 ]; do
  case "$1" in
    --source) src=$(cd "$2" && pwd); shift 2 ;;
    --verbose) verbose=1; shift ;;
    -*) echo "usage: $0 [--source DIR] [--verbose] INSTALL_SCRIPT" >&2; exit 2 ;;
    *) script=$1; shift ;;
  esac
done
[ -n "$script" ] && [ -f "$script" ] || { echo "usage: $0 [--source DIR] [--verbose] INSTALL_SCRIPT" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# --- 1. the package closure
# The list between `pkgs=(` and `)`, comments removed; the script itself is not run.
mapfile -t pkgs < <(sed -n '/^pkgs=(/,/)/p' "$script" | sed 's/#.*//; s/pkgs=(//; s/)//' | tr -s ' \t' '\n\n' | sed '/^$/d')
[ ${#pkgs[@]} -gt 0 ] || { echo "check-deps: no 'pkgs=( ... )' list in $script" >&2; exit 2; }
mapfile -t base < <(dpkg-query -W -f='${Essential} ${Priority} ${Package}\n' | awk '$1 == "yes" || $2 == "required" {print $3}')
closure() {
  apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
    --no-replaces --no-enhances "$@" 2>/dev/null | awk '!/^ / {gsub(/[<>]/, ""); sub(/:.*/, ""); print}'
}
{ closure "${pkgs[@]}"; closure "${base[@]}"; } | sort -u > "$work/allowed"
for p in "${pkgs[@]}"; do
  grep -qxF "$p" "$work/allowed" || { echo "check-deps: apt knows no package '$p' (listed in $script; run apt-get update?)" >&2; exit 2; }
done

# --- 2. the files the configure uses
trace=$work/trace.txt
if ! cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release --trace-expand \
  --trace-redirect="$trace" > "$work/configure.log" 2>&1; then
  echo "check-deps: configuring $src failed:" >&2
  grep -v '^--' "$work/configure.log" | head -40 >&2
  exit 2
fi
cache=$work/build/CMakeCache.txt
cmake_root=$(sed -n 's/^CMAKE_ROOT:INTERNAL=//p' "$cache")
# "FILE<TAB>WHERE" lines: WHERE says what referenced FILE.
awk -v src="$src/" -v bld="$work/" -v root="$cmake_root/" '
  function inside(f, d) { return substr(f, 1, length(d)) == d }
  match($0, /^\/[^()]*\([0-9]+\):  /) {
    head = substr($0, 1, RLENGTH); args = substr($0, RLENGTH + 1)
    file = head; sub(/\([0-9]+\):  $/, "", file)
    line = head; sub(/^[^(]*\(/, "", line); sub(/\):  $/, "", line)
    if (inside(file, src) || inside(file, bld)) next
    if (!(file in loaded)) { loaded[file] = 1; print file "\tloaded by the configure" }
    if (inside(file, root)) next
    n = split(args, tok, /[ \t;"\047<>()=]+/)
    for (i = 1; i <= n; i++) if (tok[i] ~ /^\//) print tok[i] "\t" file ":" line
  }' "$trace" > "$work/refs"
sed -n 's/^\([A-Za-z0-9_]*\):FILEPATH=\(\/.*\)$/\2\tCMakeCache \1/p' "$cache" >> "$work/refs"
# Existing files only (directories hold files of many packages; a missing optional path is
# not a dependency), each once with its first reference.
while IFS=$'\t' read -r f where; do
  [ -f "$f" ] && printf '%s\t%s\n' "$f" "$where"
done < "$work/refs" | awk -F'\t' '!seen[$1]++' > "$work/files"

# --- 3. owners
# Candidates per file: the path, its symlink target, and both of merged /usr's spellings.
while IFS=$'\t' read -r f _; do
  for c in "$f" "$(readlink -f "$f")"; do
    echo "$c"
    case "$c" in
      /usr/lib/* | /usr/bin/* | /usr/sbin/*) echo "${c#/usr}" ;;
      /lib/* | /lib64/* | /bin/* | /sbin/*) echo "/usr$c" ;;
    esac
  done
done < "$work/files" | sort -u > "$work/candidates"
{ xargs -r -d '\n' dpkg-query -S < "$work/candidates" 2>/dev/null || true; } |
  awk '!/^diversion/ { i = index($0, ": /"); print substr($0, i + 2) "\t" substr($0, 1, i - 1) }' > "$work/owners"
awk -F'\t' -v allowed="$work/allowed" -v verbose="$verbose" '
  BEGIN { while ((getline p < allowed) > 0) ok[p] = 1 }
  FILENAME == ARGV[1] { owners[$1] = $2; next }
  function resolve(c) { return (c in owners) ? owners[c] : "" }
  {
    f = $1; where = $2; cmd = "readlink -f \"" f "\""; cmd | getline real; close(cmd)
    o = resolve(f); if (o == "") o = resolve(real)
    if (o == "" && f ~ /^\/usr\/(lib|bin|sbin)\//) o = resolve(substr(f, 5))
    if (o == "" && real ~ /^\/usr\/(lib|bin|sbin)\//) o = resolve(substr(real, 5))
    if (o == "" && real ~ /^\/(lib|lib64|bin|sbin)\//) o = resolve("/usr" real)
    files++
    if (o == "") { printf "  %s: in no Debian package (installed by hand?)\n      referenced by %s\n", f, where; bad++; next }
    n = split(o, pk, /, */); good = 0
    for (i = 1; i <= n; i++) { sub(/:.*/, "", pk[i]); if (pk[i] in ok) good = 1 }
    if (!good) { printf "  %s: from %s, which the install script neither installs nor depends on\n      referenced by %s\n", f, o, where; bad++; need[o] = 1; next }
    pkgs[o] = 1
    if (verbose) printf "  ok %s (%s)\n", f, o
  }
  END {
    np = 0; for (p in pkgs) np++
    if (bad) {
      list = ""; for (p in need) list = list " " p
      printf "check-deps: %d of %d files the build uses are not installed by the script; add:%s\n", bad, files, list
      exit 1
    }
    printf "check-deps: all %d files the build uses come from the script'"'"'s packages (%d packages)\n", files, np
  }' "$work/owners" "$work/files" || { echo "check-deps: FAILED for $script" >&2; exit 1; }
