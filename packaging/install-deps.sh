#!/usr/bin/env bash
# Installs the Debian packages Fovea needs to build, test and run.
# Idempotent: asks apt only for what is missing. Must run as root (or sudo).
set -euo pipefail

BUILD_PACKAGES=(
  build-essential cmake ninja-build pkg-config file
  qt6-base-dev libqt6opengl6-dev libgl-dev
  libvtk9-dev libinsighttoolkit5-dev libgdcm-tools
  libdcmtk-dev dcmtk libgdcm-dev zlib1g-dev
)
RUNTIME_PACKAGES=(
  qt6-qpa-plugins qt6-image-formats-plugins libgl1-mesa-dri libqt6sql6-sqlite ffmpeg
  xvfb xauth mesa-utils
)
# The PACS tests' real peer, started on 127.0.0.1 by the tests themselves,
# with its DICOMweb plugin, openssl for the certificate of the https test
# and socat as its TLS front (bookworm's Orthanc crashes on its own https);
# matplotlib for the bench's plots (tests/bench/plots.py, run by bench_smoke).
TEST_PACKAGES=(
  orthanc orthanc-dicomweb openssl socat python3-matplotlib
)

missing=()
for pkg in "${BUILD_PACKAGES[@]}" "${RUNTIME_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#BUILD_PACKAGES[@]}+${#RUNTIME_PACKAGES[@]}+${#TEST_PACKAGES[@]} packages present" >&2
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
