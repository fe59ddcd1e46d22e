#!/usr/bin/env bash
# Opens a `tetrast report` page in headless Chromium and checks that every <img> loaded
# (naturalWidth > 0): the page's own script writes the count into #image-check, which we
# read back from --dump-dom. Runs scripts/install-deps.sh (which installs Debian's `chromium`)
# if chromium is missing.
#
#   scripts/browser-test.sh [--tetrast BIN] [INDEX.html]
#
# Without INDEX.html it first writes a tiny report (a generated 64x64 scene, three variants)
# with BIN (default build/release/tetrast) into a temporary directory.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin="$here/build/release/tetrast"
index=""
while [ $# -gt 0 ]; do
  case "$1" in
    --tetrast) bin="$2"; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) index="$1"; shift ;;
  esac
done

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  # chromium is one of the packages of scripts/install-deps.sh.
  bash "$here/scripts/install-deps.sh"
  browser=$(command -v chromium)
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/tetrast-browser-XXXXXX")
trap 'rm -rf "$work"' EXIT
if [ -z "$index" ]; then
  [ -x "$bin" ] || { echo "browser-test: no tetrast binary at $bin (use --tetrast BIN)" >&2; exit 1; }
  cat >"$work/experiment.json" <<'JSON'
{
  "frames": 1, "warmup": 0,
  "scenes": [{"name": "tiny", "scene": {
    "mesh": {"generate": "grid", "n": [6, 6, 6], "field": {"type": "orbital"}},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.4, 0.2, 1, 0.4, 4], [1, 1, 0.9, 0.2, 12]]},
    "image": {"width": 64, "height": 64}}}],
  "variants": [
    {"name": "preint", "variant": {"method": "preint"}},
    {"name": "classic", "variant": {"method": "classic"}},
    {"name": "stein", "variant": {"method": "stein"}}
  ]
}
JSON
  "$bin" report "$work/experiment.json" -o "$work/report" >/dev/null
  index="$work/report/index.html"
fi
[ -f "$index" ] || { echo "browser-test: $index not found" >&2; exit 1; }
url="file://$(cd "$(dirname "$index")" && pwd)/$(basename "$index")"

timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$work/profile" --virtual-time-budget=10000 --dump-dom "$url" \
  >"$work/dom.html" 2>"$work/chromium.log" || {
  echo "browser-test: chromium failed:" >&2; tail -20 "$work/chromium.log" >&2; exit 1; }

line=$(grep -o '<p[^>]*id="image-check"[^>]*>[^<]*' "$work/dom.html" || true)
loaded=$(sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p' <<<"$line")
total=$(sed -n 's/.*data-total="\([0-9]*\)".*/\1/p' <<<"$line")
if [ -z "$loaded" ] || [ -z "$total" ]; then
  echo "browser-test: the page's image check did not run (no #image-check result in the DOM)" >&2
  exit 1
fi
echo "browser-test: $url: ${line##*>}"
if [ "$total" -eq 0 ] || [ "$loaded" -ne "$total" ]; then
  echo "browser-test: FAILED: $loaded of $total images loaded" >&2
  exit 1
fi
echo "browser-test: ok ($total images)"
