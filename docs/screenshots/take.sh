#!/usr/bin/env bash
# The README's screenshots, from the real window under Xvfb (1600x1000):
#   bash docs/screenshots/take.sh [path/to/fovea]
# Each is the workstation's window once its first frame is complete.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fovea=${1:-$here/../../build/release/app/fovea}
shot() { # NAME ARGS...
    local name=$1
    shift
    xvfb-run -a -s "-screen 0 1600x1000x24" "$fovea" --screenshot "$here/$name.png" "$@"
}
export XDG_CONFIG_HOME=$(mktemp -d) # a first start: default layout, nothing remembered
trap 'rm -rf "$XDG_CONFIG_HOME"' EXIT
shot workstation phantom:cenovix
shot transfer-function "$here/bone.json" --dock transferFunctionDock
shot left-view "$here/bone.json" --view left --dock transferFunctionDock
shot superior-view phantom:cenovix --view superior
shot slices "$here/bone.json" --layout slices
shot mip "$here/mip.json" --dock renderingDock
shot lens-mip "$here/lens-mip.json" --dock lensDock
shot crop "$here/crop.json" --dock cutDock
shot clip "$here/clip.json" --dock cutDock
shot oblique "$here/bone.json" --layout slices --slice-tilt lr:30
