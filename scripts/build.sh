#!/usr/bin/env bash
# Configures and builds pathsafe in build/ (Release). Does not install dependencies:
# scripts/install-deps.sh does that.
#   scripts/build.sh [cmake --build arguments...]      e.g. scripts/build.sh --target pathsafe
# Environment:
#   PATHSAFE_BUILD_DIR   build folder (default: build, relative to the repository root)
#   PATHSAFE_WERROR      ON/OFF: warnings as errors (default: ON when CI is set, else OFF)
#   PATHSAFE_JOBS        parallel build jobs (default: 2)
#   PATHSAFE_CMAKE_ARGS  more configure arguments, split on spaces (e.g. -DPATHSAFE_WITH_GLPK=OFF)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=${PATHSAFE_BUILD_DIR:-build}
source scripts/build-settings.sh  # $werror, ${extra_args[@]}
cmake -S . -B "$build_dir" \
  -DCMAKE_BUILD_TYPE=Release \
  -DPATHSAFE_WARNINGS_AS_ERRORS="$werror" \
  "${extra_args[@]}"
cmake --build "$build_dir" --parallel "${PATHSAFE_JOBS:-2}" "$@"
