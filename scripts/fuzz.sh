#!/usr/bin/env bash
# The bounded fuzz run: configures build-fuzz/ with the `fuzz` preset (clang, libFuzzer, ASan,
# UBSan; CMakePresets.json), builds the fuzz targets of fuzz/ and the libraries they link, and
# runs each for PATHSAFE_FUZZ_SECONDS (default 60) from its committed seed corpus with ctest
# (label fuzz). Any crash, hang, leak, sanitizer report or failed property fails the run; the
# input that did it is left in build-fuzz/fuzz/artifacts/ (replay: build-fuzz/fuzz/fuzz_<target> <file>).
#   scripts/fuzz.sh [ctest arguments...]        e.g. scripts/fuzz.sh -R cycle_update
# Does not install dependencies (scripts/install-deps.sh does). Environment:
#   PATHSAFE_FUZZ_BUILD_DIR   build folder (default: build-fuzz)
#   PATHSAFE_FUZZ_SECONDS     length of each target's run [s] (default 60)
#   PATHSAFE_WERROR, PATHSAFE_JOBS, PATHSAFE_CMAKE_ARGS   as in scripts/build.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=${PATHSAFE_FUZZ_BUILD_DIR:-build-fuzz}
source scripts/build-settings.sh  # $werror, ${extra_args[@]}

cmake --preset fuzz -B "$build_dir" -DPATHSAFE_WARNINGS_AS_ERRORS="$werror" \
  -DPATHSAFE_FUZZ_SECONDS="${PATHSAFE_FUZZ_SECONDS:-60}" "${extra_args[@]}"
cmake --build "$build_dir" --parallel "${PATHSAFE_JOBS:-2}" --target pathsafe_fuzzers

export ASAN_OPTIONS="detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
ctest --test-dir "$build_dir" --output-on-failure -j "${PATHSAFE_JOBS:-2}" -L fuzz "$@"
