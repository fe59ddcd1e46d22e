#!/usr/bin/env bash
# Lists the functions of the library, CLI and scene loader that are longer than a limit
# (default 120 lines), longest first: "LINES FILE:LINE NAME". Uses Universal Ctags (Debian
# package universal-ctags, installed by scripts/install-deps.sh) for where each definition
# starts and ends. Tests and benchmarks are left out.
#   scripts/function-lengths.sh [--limit N] [--all] [--fail]
#   --all   every function, not only the long ones
#   --fail  exit 1 when a function is over the limit (default: a warning list, exit 0)
set -euo pipefail
limit=120 all=0 fail=0
while [ $# -gt 0 ]; do
  case "$1" in
    --limit) limit=$2; shift 2 ;;
    --all) all=1; shift ;;
    --fail) fail=1; shift ;;
    *) echo "usage: $0 [--limit N] [--all] [--fail]" >&2; exit 2 ;;
  esac
done
cd "$(dirname "$0")/.."
ctags_bin=$(command -v ctags-universal || command -v ctags || true)
if [ -z "$ctags_bin" ] || ! "$ctags_bin" --version 2>/dev/null | grep -q Universal; then
  echo "function-lengths: Universal Ctags not found (install universal-ctags)" >&2
  exit 2
fi
list=$(git ls-files -- 'core/*' 'raster/*' 'pipeline/*' 'tetra/*' 'sort/*' 'reference/*' 'apps/*' |
       grep -E '\.(cpp|h)$' || true)
[ -n "$list" ] || exit 0
rows=$(for f in $list; do
  "$ctags_bin" -x --language-force=c++ --kinds-c++=f --fields=+ne \
    --_xformat="%{end} %{line} $f %{scope} %{name}" "$f" 2>/dev/null
done | awk -v lim="$limit" -v all="$all" '{
  n = $1 - $2 + 1; scope = ($4 == "-") ? "" : $4 "::"
  gsub(/__anon[0-9a-f]+::/, "", scope)
  if (all || n > lim) printf "%d %s:%d %s%s\n", n, $3, $2, scope, $5
}' | sort -k1,1nr)
if [ -n "$rows" ]; then
  if [ "$all" = 1 ]; then
    echo "$rows"
  else
    echo "function-lengths: $(echo "$rows" | wc -l) function(s) over $limit lines:"
    echo "$rows" | sed 's/^/  /'
    [ "$fail" = 1 ] && exit 1
  fi
else
  [ "$all" = 1 ] || echo "function-lengths: no function over $limit lines"
fi
exit 0
