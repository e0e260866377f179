#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and fuzzes each one.
#
#   tests/fuzz/run-fuzzers.sh [--prebuilt DIR] [--build-dir DIR] [--only TARGET] [SECONDS]
#
# SECONDS per target (default 60). --prebuilt is a normal gcc build of this
# tree (default build/, as `cmake --preset release` makes it); its libraries
# are brought up to date first, and the fuzz tree links them (see
# tests/fuzz/CMakeLists.txt for why). --build-dir is the clang tree (default
# build-fuzz-clang/, the "fuzz" preset's). Inputs that find new coverage are
# kept in BUILD_DIR/corpus/TARGET, crashes in BUILD_DIR/artifacts/TARGET; a
# crash makes the script exit 1 after the remaining targets have run. To keep
# a crash as a regression test: fix the product, then copy the input into
# tests/fuzz/regressions/TARGET/ (replayed by ctest's fuzz_replay_TARGET).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
prebuilt="$repo/build"
build_dir="$repo/build-fuzz-clang"
only=""
seconds=60
while [ $# -gt 0 ]; do
  case "$1" in
    --prebuilt) prebuilt=$2; shift 2 ;;
    --build-dir) build_dir=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "run-fuzzers.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) seconds=$1; shift ;;
  esac
done
case "$seconds" in ''|*[!0-9]*) echo "run-fuzzers.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;; esac

# clang with libFuzzer: Debian's clang-14 and libclang-rt-14-dev (deploy/install-deps.sh).
cxx=""
for candidate in clang++-14 clang++; do
  if command -v "$candidate" >/dev/null; then cxx=$(command -v "$candidate"); break; fi
done
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
  >"$probe/probe.cc"
if [ -z "$cxx" ] || ! "$cxx" -fsanitize=fuzzer,address,undefined "$probe/probe.cc" -o "$probe/probe" \
    >"$probe/log" 2>&1; then
  echo "run-fuzzers.sh: no clang++ with libFuzzer (${cxx:-clang++-14 not on PATH}):" >&2
  [ -s "$probe/log" ] && sed -n '1,5p' "$probe/log" >&2
  echo "run-fuzzers.sh: install packages clang-14 and libclang-rt-14-dev (bash deploy/install-deps.sh)" >&2
  exit 1
fi

echo "== building the libraries of $prebuilt"
if [ ! -f "$prebuilt/CMakeCache.txt" ]; then
  echo "run-fuzzers.sh: $prebuilt is not a CMake build directory: run cmake --preset release first" >&2
  exit 1
fi
cmake --build "$prebuilt" --target palletdock_server >"$probe/prebuilt.log" 2>&1 ||
  { tail -30 "$probe/prebuilt.log" >&2; exit 1; }

echo "== configuring and building the fuzz targets in $build_dir ($cxx)"
start=$(date +%s)
cmake -S "$repo" -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Fuzz \
  -DPALLETDOCK_FUZZ=ON -DPALLETDOCK_FUZZ_PREBUILT_DIR="$prebuilt" \
  -DPALLETDOCK_BUILD_BENCHMARKS=OFF >"$build_dir.configure.log" 2>&1 ||
  { cat "$build_dir.configure.log" >&2; exit 1; }
cmake --build "$build_dir" -j2 --target palletdock_fuzzers
echo "== built in $(( $(date +%s) - start )) s"

# The target list of CMakeLists.txt: the lines between "set(PALLETDOCK_FUZZ_TARGETS" and ")".
targets=$(sed -n '/^set(PALLETDOCK_FUZZ_TARGETS/,/)/p' "$here/CMakeLists.txt" |
          sed -e 's/^set(PALLETDOCK_FUZZ_TARGETS//' -e 's/)//' | tr -s ' \n' '\n' | grep -v '^$')
failed=()
summary=()
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
for t in $targets; do
  [ -n "$only" ] && [ "$t" != "$only" ] && continue
  corpus="$build_dir/corpus/$t"
  artifacts="$build_dir/artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  inputs=("$here/corpus/$t")
  [ -d "$here/regressions/$t" ] && inputs+=("$here/regressions/$t")
  log="$build_dir/$t.log"
  echo "== fuzzing $t for ${seconds} s (log $log)"
  status=0
  "$build_dir/tests/fuzz/${t}_fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$corpus" "${inputs[@]}" >"$log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -oE 'cov: [0-9]+ ft: [0-9]+' || true)
  summary+=("$(printf '%-24s %10s runs %8s/s  %s' "$t" "${runs:-?}" "${rate:-?}" "${last:-}")")
  if [ "$status" -ne 0 ]; then
    failed+=("$t")
    echo "== $t FAILED (exit $status); the report:" >&2
    grep -A40 -m1 -E '==ERROR|ERROR: libFuzzer|runtime error|property violated|not rejected' "$log" >&2 || tail -40 "$log" >&2
  fi
done
echo "== summary (${seconds} s each)"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzzers.sh: crashes in ${failed[*]}: inputs in $build_dir/artifacts/" >&2
  exit 1
fi
