#!/usr/bin/env bash
# Installs the Debian packages dfcouple needs to build, test and plot, if any
# is missing. Idempotent; prints nothing when everything is already there.
set -euo pipefail

packages=(
  cmake make g++ clang
  libeigen3-dev libfmt-dev catch2 libomp-dev libcli11-dev
  python3-vtk9 python3-matplotlib
)

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

SUDO=()
if [[ "$(id -u)" -ne 0 ]]; then
  SUDO=(sudo)
fi

echo "setup.sh: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq >&2
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
