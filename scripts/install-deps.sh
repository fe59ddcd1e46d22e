#!/usr/bin/env bash
# Installs the Debian packages tetrast needs that are not installed yet.
# Idempotent and quiet when nothing is missing.
#   scripts/install-deps.sh          what `make demo` and `make test` need (the list `pkgs`;
#                                    scripts/check-deps.sh checks it against the build)
#   scripts/install-deps.sh --dev    also the developer tools of scripts/ (`dev_pkgs`)
set -euo pipefail
# chromium: the ctest report_browser opens the HTML report in a real (headless) browser.
pkgs=(
  build-essential cmake pkg-config ninja-build ccache universal-ctags
  libglm-dev libopenimageio-dev openimageio-tools libtet1.5-dev libembree-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev
  gnuplot-nox chromium
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer + ASan/UBSan runtimes
)
# debootstrap: scripts/fresh-machine-test.sh.
dev_pkgs=(debootstrap)
if [ "${1:-}" = --dev ]; then pkgs+=("${dev_pkgs[@]}"); fi
missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
