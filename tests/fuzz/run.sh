#!/usr/bin/env bash
# Builds the libFuzzer targets (the clang `fuzz` preset) and fuzzes each
# for S seconds, starting from its seed corpus in tests/fuzz/corpus/NAME.
# New inputs go to build/fuzz/work/NAME (the committed seeds stay as they
# are); crashes, leaks, timeouts and OOMs to build/fuzz/findings/NAME.
#   tests/fuzz/run.sh [--seconds S] [--jobs J] [NAME...]
# Limits as in docs/fuzzing.md: 1 s per input, 2 GiB RSS.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
seconds=60
jobs=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "run.sh: needs clang and libFuzzer (apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
if [ ${#targets[@]} -eq 0 ]; then
  for dir in tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi
status=0
for name in "${targets[@]}"; do
  binary=build/fuzz/tests/fuzz/$name
  work=build/fuzz/work/$name
  findings=build/fuzz/findings/$name
  mkdir -p "$work" "$findings"
  log=build/fuzz/$name.log
  echo "== $name: $seconds s" >&2
  parallel=()
  [ "$jobs" -gt 1 ] && parallel=(-fork="$jobs")
  # Leak checks stay on; any finding makes the fuzzer exit non-zero.
  if ! ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp QT_QPA_PLATFORM=offscreen \
      "$binary" "${parallel[@]}" \
      -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -max_len=1048576 \
      -artifact_prefix="$findings/" -print_final_stats=1 \
      "$work" "tests/fuzz/corpus/$name" >"$log" 2>&1; then
    status=1
    echo "   FINDING: see $log and $findings" >&2
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  echo "$name execs=${execs:-?} edges=${cov:-?} findings=$(ls "$findings" | wc -l)"
done
exit $status
