#!/usr/bin/env bash
# README command 2: install what is missing, build, and run the whole test
# suite: the dev preset (Debug, ASan + UBSan) for every unit, GL and GUI test
# (GL/GUI ones under Xvfb), then the release preset for the package check and
# the benchmark smoke runs, the soak and the peak-RSS checks (label rss).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash packaging/install-deps.sh
jobs=$(nproc)

cmake --preset dev >/dev/null
cmake --build --preset dev -j "$jobs"
ctest --preset dev -j "$jobs" --label-exclude "package|bench|rss"

cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release --label-regex "package|bench|rss"
