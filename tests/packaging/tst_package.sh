#!/usr/bin/env bash
# Builds the .deb with CPack, checks what it declares and holds, runs the
# gaze command from the unpacked tree (plugins found relative to the
# program), installs it with dpkg -i, runs /usr/bin/fovea --version and
# /usr/bin/fovea gaze, and removes it again.
set -euo pipefail
build=$1
expected_version=$2
cd "$build"
rm -f fovea_*.deb
cpack -G DEB >cpack.log 2>&1 || { cat cpack.log; exit 1; }
deb=$(ls fovea_*.deb | head -n 1)
echo "built $deb"

depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for pkg in qt6-qpa-plugins libgl1-mesa-dri libdcmtk17 libqt6sql6-sqlite libqt6widgets6; do
  grep -q "$pkg" <<<"$depends" || { echo "FAIL: Depends lacks $pkg"; exit 1; }
done
contents=$(dpkg-deb -c "$deb")
for path in ./usr/bin/fovea ./usr/share/applications/fovea.desktop \
            ./usr/share/icons/hicolor/scalable/apps/fovea.svg; do
  grep -q " $path\$" <<<"$contents" || { echo "FAIL: package lacks $path"; exit 1; }
done
# The gaze interface library and the three gaze plugins (lib/ or lib/<triplet>/).
for lib in fovea/libfovea_gazeapi.so fovea/plugins/libfovea_gaze_mouse.so \
           fovea/plugins/libfovea_gaze_replay.so fovea/plugins/libfovea_gaze_opengaze.so; do
  grep -Eq " \./usr/lib(/[^/]+)?/$lib\$" <<<"$contents" || { echo "FAIL: package lacks $lib"; exit 1; }
done

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
printf 't,x,y,valid\n0,0.25,0.5,1\n0.05,0.25,0.5,1\n0.1,0.9,0.9,0\n' >"$scratch/walk.csv"
# `fovea gaze replay:` prints one JSON line per row of the tiny recording.
check_gaze() {
  local out
  out=$(env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM "$1" gaze "replay:$scratch/walk.csv" --seconds 1) ||
    { echo "FAIL: $1 gaze exited $?"; exit 1; }
  echo "$out"
  [ "$(grep -c . <<<"$out")" -eq 3 ] || { echo "FAIL: expected 3 gaze lines from $1"; exit 1; }
  grep -Eqv '^\{"t": [0-9.]+, "x": [0-9.]+, "y": [0-9.]+, "valid": (true|false)\}$' <<<"$out" &&
    { echo "FAIL: malformed gaze line from $1"; exit 1; }
  return 0
}
# Relocatable: unpacked anywhere, the program finds its library and plugins.
dpkg-deb -x "$deb" "$scratch/root"
check_gaze "$scratch/root/usr/bin/fovea"

if [ "$(id -u)" -ne 0 ]; then
  echo "not root: skipping dpkg -i (contents checked)"
  exit 0
fi
dpkg -i "$deb"
trap 'dpkg -r fovea >/dev/null || true; rm -rf "$scratch"' EXIT
out=$(/usr/bin/fovea --version)
echo "$out"
[ "$out" = "fovea $expected_version" ] || { echo "FAIL: expected 'fovea $expected_version'"; exit 1; }
check_gaze /usr/bin/fovea
echo "PASS: package installs and runs"
