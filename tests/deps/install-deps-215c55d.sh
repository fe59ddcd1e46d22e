#!/usr/bin/env bash
# Fixture of the ctest deps_check_catches_a_missing_package: scripts/install-deps.sh as it was
# at commit 215c55d, before openimageio-tools, ninja-build, ccache and universal-ctags were
# added. scripts/check-deps.sh must fail on it, naming /usr/bin/iconvert and openimageio-tools.
# Installs the Debian packages tetrast needs that are not installed yet.
# Idempotent and quiet when nothing is missing.
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config
  libglm-dev libopenimageio-dev libtet1.5-dev libembree-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev
  gnuplot-nox
)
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
