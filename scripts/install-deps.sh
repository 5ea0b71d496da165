#!/usr/bin/env bash
# Installs the Debian 12 (bookworm) packages pathsafe builds, tests and runs with.
#   scripts/install-deps.sh               build, test and benchmark dependencies
#   scripts/install-deps.sh --notebooks   the same, plus the Python stack for notebooks/
#   scripts/install-deps.sh --check       only list what is missing (exit 1 if anything is)
# Idempotent: when every package is already installed it returns without touching apt.
# Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config    # toolchain; pkg-config finds Ipopt
  libeigen3-dev nlohmann-json3-dev    # core library
  liburdfdom-dev                      # core library: robots in the URDF form
  libglpk-dev                         # GLPK backend (the reference LP solver)
  coinor-libipopt-dev                 # Ipopt backend
  libnlopt-dev libnlopt-cxx-dev       # NLopt backend (C library, nlopt.hpp)
  libceres-dev                        # inverse kinematics for the case study
  libcli11-dev                        # the pathsafe command-line tool
  libgtest-dev libgmock-dev           # tests
  libbenchmark-dev                    # benchmarks
  jq                                  # scripts/regenerate-references.sh (and its test)
  clang libclang-rt-14-dev            # scripts/fuzz.sh: libFuzzer and clang's sanitizer runtimes
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/) and its tests
)
notebook_packages=(python3-numpy python3-matplotlib python3-pandas jupyter-nbconvert python3-ipykernel)

check_only=0
for arg in "$@"; do
  case "$arg" in
    --notebooks) packages+=("${notebook_packages[@]}") ;;
    --check) check_only=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

missing=()
for package in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$package")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

if [[ $check_only -eq 1 ]]; then
  echo "install-deps: missing ${missing[*]}"
  exit 1
fi

if [[ $(id -u) -eq 0 ]]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "install-deps: missing ${missing[*]}; run as root or install sudo" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update
"${sudo[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
