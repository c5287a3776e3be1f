#!/usr/bin/env bash
# Installs what scenefam needs on a Debian machine with Python 3.11: the Debian packages
# (through apt-get, only those missing), a virtual environment in .venv, and the package with
# the extras named as arguments (e.g. `scripts/setup.sh dev pyrender`; `dev` also brings chromium for the
# browser tests). Safe to run again.
# `pyrender` is special: pyrender 0.1.45 pins PyOpenGL 3.1.0, which breaks EGL and OSMesa, so
# it is installed without that pin (its other needs are installed by name).
set -euo pipefail
cd "$(dirname "$0")/.."

python=${PYTHON:-python3.11}
command -v "$python" >/dev/null 2>&1 || python=python3

apt_packages=(libosmesa6 libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0)
# The GUI's tests drive Debian's chromium with Playwright (`playwright install` cannot fetch browsers).
for extra in "$@"; do [ "$extra" = dev ] && apt_packages+=(chromium); done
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
pip=(.venv/bin/python -m pip install -q --disable-pip-version-check)
extras=()
want_pyrender=0
for extra in "$@"; do
    if [ "$extra" = pyrender ]; then want_pyrender=1; else extras+=("$extra"); fi
done
joined=$(IFS=,; echo "${extras[*]}")
"${pip[@]}" -e ".${joined:+[$joined]}"
if [ "$want_pyrender" = 1 ]; then
    "${pip[@]}" "PyOpenGL==3.1.10" freetype-py "pyglet<2" networkx scipy imageio six Pillow
    "${pip[@]}" --no-deps "pyrender==0.1.45"
fi
