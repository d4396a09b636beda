#!/usr/bin/env bash
# Builds the .deb with CPack, checks what it declares and holds, installs it
# with dpkg -i, runs /usr/bin/fovea --version, and removes it again.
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
for pkg in qt6-qpa-plugins libgl1-mesa-dri libdcmtk17 libqt6widgets6; do
  grep -q "$pkg" <<<"$depends" || { echo "FAIL: Depends lacks $pkg"; exit 1; }
done
contents=$(dpkg-deb -c "$deb")
for path in ./usr/bin/fovea ./usr/share/applications/fovea.desktop \
            ./usr/share/icons/hicolor/scalable/apps/fovea.svg; do
  grep -q " $path\$" <<<"$contents" || { echo "FAIL: package lacks $path"; exit 1; }
done
if dpkg-deb -c "$deb" | grep -q "usr/lib"; then echo "note: package ships libraries"; fi

if [ "$(id -u)" -ne 0 ]; then
  echo "not root: skipping dpkg -i (contents checked)"
  exit 0
fi
dpkg -i "$deb"
trap 'dpkg -r fovea >/dev/null || true' EXIT
out=$(/usr/bin/fovea --version)
echo "$out"
[ "$out" = "fovea $expected_version" ] || { echo "FAIL: expected 'fovea $expected_version'"; exit 1; }
echo "PASS: package installs and runs"
