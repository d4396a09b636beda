#!/usr/bin/env bash
# README command 1: install what is missing, build, and open the workstation
# on the built-in phantom. Without a display it runs the same workstation
# under Xvfb, renders the phantom and writes a PNG (and says where).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash packaging/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
fovea="$root/build/release/app/fovea"
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
  exec "$fovea" "$@"
fi
mkdir -p "$root/out"
shot="$root/out/fovea-phantom.png"
echo "run.sh: no display here; opening the workstation under Xvfb and saving its first frame" >&2
xvfb-run -a -s "-screen 0 1920x1080x24" "$fovea" --screenshot "$shot" "$@"
