#!/usr/bin/env bash
# Renders the golden image set (tests/golden/images.txt) and compares the SHA-1 of each image's
# pixels with tests/golden/hashes.txt: a change of structure must leave every image bit for bit
# as it was. Pixels are hashed by OpenImageIO's `iinfo --hash` (another reader than ours).
#   scripts/golden-images.sh [--tetrast BIN] [--record] [--keep DIR]
#   --record  write tests/golden/hashes.txt from this binary instead of checking
#   --keep    leave the images in DIR
# Exit 0 all identical (or recorded), 1 a difference or a render that failed. The scenes read
# the data sets through the data root (data/, or $TETRAST_DATA; docs/scene-format.md).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin="$here/build/release/tetrast" record=0 keep=""
while [ $# -gt 0 ]; do
  case "$1" in
    --tetrast) bin=$2; shift 2 ;;
    --record) record=1; shift ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "usage: $0 [--tetrast BIN] [--record] [--keep DIR]" >&2; exit 2 ;;
  esac
done
list="$here/tests/golden/images.txt" hashes="$here/tests/golden/hashes.txt"
out=${keep:-$(mktemp -d)}
mkdir -p "$out"
[ -n "$keep" ] || trap 'rm -rf "$out"' EXIT
cd "$here"
fail=0 n=0 new=""
while IFS='|' read -r name args; do
  name=${name//[[:space:]]/}
  case "$name" in ''|'#'*) continue ;; esac
  ext=${args##*OUT.}; ext=${ext%% *}
  img="$out/$name.$ext"
  # shellcheck disable=SC2086
  set -- ${args//OUT.$ext/$img}
  if [ "$1" = reference ]; then shift; "$bin" reference "$@" >/dev/null; else "$bin" render "$@" >/dev/null; fi
  h=$(iinfo --hash "$img" | sed -n 's/.*SHA-1: *\([0-9A-Fa-f]*\).*/\1/p')
  [ -n "$h" ] || { echo "golden-images: $name: no hash from iinfo" >&2; exit 1; }
  n=$((n + 1))
  if [ "$record" = 1 ]; then
    new+="$name $h"$'\n'
    echo "recorded  $name $h"
  else
    want=$(awk -v k="$name" '$1 == k {print $2}' "$hashes")
    if [ "$h" = "$want" ]; then echo "identical $name"; else echo "DIFFERS   $name: $h, expected ${want:-none}"; fail=1; fi
  fi
done < "$list"
if [ "$record" = 1 ]; then
  printf '%s' "$new" > "$hashes"
  echo "golden-images: $n hashes written to tests/golden/hashes.txt"
  exit 0
fi
if [ "$fail" = 0 ]; then echo "golden-images: all identical ($n images)"; else echo "golden-images: differences"; fi
exit $fail
