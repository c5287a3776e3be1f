#!/usr/bin/env bash
# Installs what scenefam needs on a Debian machine with Python 3.11: the Debian packages
# (through apt-get, only those missing), a virtual environment in .venv, and the package with
# the extras named as arguments (e.g. `scripts/setup.sh dev`). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

python=${PYTHON:-python3.11}
command -v "$python" >/dev/null 2>&1 || python=python3

apt_packages=(libosmesa6)
"$python" -c 'import venv, ensurepip' 2>/dev/null || apt_packages+=(python3-venv)
missing=()
for pkg in "${apt_packages[@]}"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    sudo=""
    [ "$(id -u)" = 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ -x .venv/bin/python ] || "$python" -m venv .venv
extras=$(IFS=,; echo "$*")
.venv/bin/python -m pip install -q --disable-pip-version-check -e ".${extras:+[$extras]}"
