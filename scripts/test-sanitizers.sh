#!/usr/bin/env bash
# The unit, property and CLI tests under AddressSanitizer and UndefinedBehaviorSanitizer:
# configures build-sanitize/ with the `sanitize` preset (CMakePresets.json), builds only what
# those tests run (pathsafe_tests and the pathsafe tool; no benchmarks, no consumer project,
# no notebooks, none of the case study's five whole-path runs), and runs them with ctest. Any
# sanitizer report aborts its test, so it fails.
#   scripts/test-sanitizers.sh [ctest arguments...]      e.g. scripts/test-sanitizers.sh -R Bridge
# Does not install dependencies (scripts/install-deps.sh does). Environment:
#   PATHSAFE_SANITIZE_BUILD_DIR   build folder (default: build-sanitize)
#   PATHSAFE_WERROR, PATHSAFE_JOBS, PATHSAFE_CMAKE_ARGS   as in scripts/build.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=${PATHSAFE_SANITIZE_BUILD_DIR:-build-sanitize}
source scripts/build-settings.sh  # $werror, ${extra_args[@]}

cmake --preset sanitize -B "$build_dir" -DPATHSAFE_WARNINGS_AS_ERRORS="$werror" "${extra_args[@]}"
cmake --build "$build_dir" --parallel "${PATHSAFE_JOBS:-2}" --target pathsafe_tests pathsafe

# halt_on_error with -fno-sanitize-recover: the first report ends the process with an error.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizer-suppressions/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# Left out besides the notebooks and the consumer project: the case study's whole-path closed
# loops (minutes each under ASan at -O1, the same library code the unit tests run).
long='CaseStudy\.(MovingOperator|StaticOperatorWithLatency|StaticOperatorInThePath)|CaseStudyCli\.(WritesSummary|MonteCarlo)'
ctest --test-dir "$build_dir" --output-on-failure -j "${PATHSAFE_JOBS:-2}" \
  -E "^(notebook_|consumer_project\$|${long})" "$@"
