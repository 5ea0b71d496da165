#!/usr/bin/env bash
# The build with the optional backends off: builds build-minimal/ (scripts/build.sh) with GLPK,
# Ipopt and NLopt off and Ceres on (the case study and the bridge are still built), no
# benchmarks; checks that config.hpp says so, and runs every test but the notebooks (the
# consumer project installs the whole build, so everything is built). What is left is
# closed-form and native: a test that needs an optional backend is compiled only under its
# PATHSAFE_HAS_<X> or skips, and everything else must pass without it.
#   scripts/test-minimal.sh [ctest arguments...]      e.g. scripts/test-minimal.sh -R CrossVal
# Does not install dependencies (scripts/install-deps.sh does). Environment:
#   PATHSAFE_MINIMAL_BUILD_DIR   build folder (default: build-minimal)
#   PATHSAFE_WERROR, PATHSAFE_JOBS, PATHSAFE_CMAKE_ARGS   as in scripts/build.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=${PATHSAFE_MINIMAL_BUILD_DIR:-build-minimal}
PATHSAFE_BUILD_DIR="$build_dir" \
PATHSAFE_CMAKE_ARGS="-DPATHSAFE_WITH_GLPK=OFF -DPATHSAFE_WITH_IPOPT=OFF -DPATHSAFE_WITH_NLOPT=OFF \
-DPATHSAFE_WITH_CERES=ON -DPATHSAFE_BUILD_BENCHMARKS=OFF ${PATHSAFE_CMAKE_ARGS:-}" \
  bash scripts/build.sh

config="$build_dir/generated/include/pathsafe/config.hpp"
for backend in GLPK IPOPT NLOPT; do
  if ! grep -q "^#define PATHSAFE_HAS_${backend} 0$" "$config"; then
    echo "test-minimal.sh: $config does not say PATHSAFE_HAS_${backend} 0" >&2
    exit 1
  fi
done

ctest --test-dir "$build_dir" --output-on-failure -j "${PATHSAFE_JOBS:-2}" -E '^notebook_' "$@"
