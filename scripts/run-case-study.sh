#!/usr/bin/env bash
# The main job: the case study of section IV (docs/case-study.md) with the shipped defaults.
# Installs the dependencies (scripts/install-deps.sh, a no-op when they are there), builds the
# `pathsafe` tool (scripts/build.sh), then runs every scaling law — nominal, zone, iso-ssm,
# eq14-nearest, eq14-sound, eq12, eq11 — on the RAPID path of data/case_study/path.json with
# the scripted operator, plus a small Monte Carlo over seeded random operators.
#   scripts/run-case-study.sh [extra pathsafe case-study options...]   e.g. --monte-carlo 0
# Environment:
#   PATHSAFE_BUILD_DIR    build folder (default: build)
#   PATHSAFE_RESULTS_DIR  output folder (default: results/case-study)
#   PATHSAFE_MONTE_CARLO  random operators per law (default: 2)
# Output: the table on stdout, progress on stderr, files in the output folder (README).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# Installing and building are progress too: to stderr, so stdout holds only the table.
bash scripts/install-deps.sh >&2
bash scripts/build.sh --target pathsafe >&2
build_dir=${PATHSAFE_BUILD_DIR:-build}
out=${PATHSAFE_RESULTS_DIR:-results/case-study}
start=$(date +%s.%N)
"$build_dir/tools/pathsafe" case-study --out "$out" --monte-carlo "${PATHSAFE_MONTE_CARLO:-2}" --seed 1 "$@"
end=$(date +%s.%N)
awk -v a="$start" -v b="$end" -v out="$out" \
  'BEGIN { printf "run-case-study: case study took %.1f s (after the build); files in %s\n", b - a, out }' >&2
