#!/usr/bin/env bash
# The system libraries rlpipe needs beyond its Python packages: OSMesa, through which MuJoCo
# renders off-screen on the CPU (MUJOCO_GL=osmesa; Debian's libosmesa6). The Makefile runs this
# before `make train`, `make test` and the rest; CI runs it through `make test`.
#
# Present: silent. Missing on Debian/Ubuntu as root or with passwordless sudo: installed with
# apt-get. Missing elsewhere (not root, another OS, apt failed): one line saying what is
# missing and how to install it, and exit 0: training works without videos.
set -u

have_osmesa() {
    "${PYTHON:-python3}" -c 'import ctypes.util, sys; sys.exit(ctypes.util.find_library("OSMesa") is None)' 2>/dev/null
}

have_osmesa && exit 0

package=libosmesa6
skip="until then runs skip their videos and frame strips"
if ! command -v apt-get >/dev/null 2>&1; then
    echo "rlpipe: off-screen rendering needs OSMesa (libOSMesa), not found: install your system's OSMesa package (Fedora: mesa-libOSMesa; macOS: none needed with MUJOCO_GL=glfw); $skip" >&2
    exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
    sudo=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo=(sudo -n)
else
    echo "rlpipe: off-screen rendering needs $package, not installed: sudo apt-get install $package; $skip" >&2
    exit 0
fi
echo "rlpipe: installing $package (off-screen MuJoCo rendering) with apt-get" >&2
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
if { "${sudo[@]}" apt-get update -q && "${sudo[@]}" apt-get install -y -q --no-install-recommends "$package"; } >"$log" 2>&1; then
    rm -f "$log"
    exit 0
fi
echo "rlpipe: apt-get could not install $package ($(tail -n 1 "$log")): install it yourself (apt-get install $package); $skip" >&2
rm -f "$log"
exit 0
