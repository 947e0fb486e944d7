#!/usr/bin/env bash
# Install what the tests need on a fresh Debian machine, then run the whole suite.
# Used by CI (.ci/run) and by hand: bash tests/run.sh [pytest args]
set -euo pipefail
cd "$(dirname "$0")/.."

# A virtual X server and software OpenGL for the GUI tests, and the X libraries GLFW loads.
missing=()
command -v Xvfb >/dev/null 2>&1 || missing+=(xvfb)
# xdotool moves the X pointer over the real window (tests/test_gui.py: no sample lost).
command -v xdotool >/dev/null 2>&1 || missing+=(xdotool)
for pkg in libgl1-mesa-dri libglx-mesa0 libgl1 libegl1 libxrandr2 libxinerama1 libxcursor1 libxi6 libxxf86vm1; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    if command -v apt-get >/dev/null 2>&1; then
        SUDO=""
        [ "$(id -u)" -ne 0 ] && SUDO="sudo"
        echo "installing system packages: ${missing[*]}"
        $SUDO apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
    else
        echo "warning: cannot install ${missing[*]} (no apt-get); GUI tests may be skipped" >&2
    fi
fi

PY=${PYTHON:-python3}
$PY -m pip install -q --disable-pip-version-check -e '.[test]'
exec $PY -m pytest -q "$@"
