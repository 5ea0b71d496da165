#!/usr/bin/env bash
# The soak (long mode, not in CI): PATHSAFE_SOAK_STATES seeded random states (default 10⁶) per
# backend pair, each pair one test of build/'s pathsafe_tests (Release, scripts/build.sh):
#   eq14 closed-form vs glpk-simplex   CrossValSoak.DISABLED_Eq14ClosedFormAgreesWithGlpkSimplex
#   eq11 native vs glpk-simplex        CrossValSoak.DISABLED_Eq11NativeAgreesWithGlpkSimplex
#   certified exact vs brute force     CertifiedExact.NeverAboveBruteForceAndWithinTolerance
# Each prints its states, disagreements and unsafe answers (δ above the safe value) and fails
# on any, then per program the agreement and what it could not compare, and why. A pair's
# states are split into PATHSAFE_SOAK_JOBS consecutive ranges (default: the cores) run side by side (PATHSAFE_TEST_FIRST), so together they cover cases 0 … N−1 of the
# one seeded stream. This script adds the wall time and writes every range's figures to
# results/soak.txt (the README's "Reliability" quotes the last run).
#   scripts/soak.sh [pair...]        pairs: eq14 eq11 certified (default: all three)
# Environment: PATHSAFE_SOAK_STATES, PATHSAFE_SOAK_JOBS, PATHSAFE_TEST_SEED (randomizer.hpp),
# PATHSAFE_BUILD_DIR.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

states=${PATHSAFE_SOAK_STATES:-1000000}
build_dir=${PATHSAFE_BUILD_DIR:-build}
jobs=${PATHSAFE_SOAK_JOBS:-$(nproc)}
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "soak.sh: PATHSAFE_SOAK_JOBS must be a positive integer" >&2; exit 2; }
pairs=("$@")
[[ ${#pairs[@]} -eq 0 ]] && pairs=(eq14 eq11 certified)

bash scripts/build.sh --target pathsafe_tests
mkdir -p results
out=results/soak.txt
{
  echo "# scripts/soak.sh $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(date -u +%Y-%m-%dT%H:%MZ), $states states per pair"
  echo "# $(uname -m), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
} > "$out"
status=0
for pair in "${pairs[@]}"; do
  case "$pair" in
    eq14) filter=CrossValSoak.DISABLED_Eq14ClosedFormAgreesWithGlpkSimplex ;;
    eq11) filter=CrossValSoak.DISABLED_Eq11NativeAgreesWithGlpkSimplex ;;
    certified) filter=CertifiedExact.NeverAboveBruteForceAndWithinTolerance ;;
    *) echo "soak.sh: unknown pair '$pair' (eq14, eq11, certified)" >&2; exit 2 ;;
  esac
  start=$SECONDS
  chunk=$(( (states + jobs - 1) / jobs ))
  logs=() pids=()
  for ((j = 0; j < jobs; ++j)); do
    first=$((j * chunk))
    (( first < states )) || break
    count=$(( states - first < chunk ? states - first : chunk ))
    logs+=("$(mktemp)")
    PATHSAFE_TEST_FIRST=$first PATHSAFE_TEST_COUNT=$count "$build_dir/tests/pathsafe_tests" \
      --gtest_also_run_disabled_tests --gtest_filter="$filter" > "${logs[-1]}" 2>&1 &
    pids+=($!)
  done
  verdict=passed
  for pid in "${pids[@]}"; do wait "$pid" || verdict=FAILED; done
  seconds=$((SECONDS - start))
  [[ $verdict == passed ]] || status=1
  for log in "${logs[@]}"; do
    failures=$(grep -c 'Failure$' "$log" || true)
    figures=$(grep -E '^\[ (soak|info) ' "$log" | head -1 | sed -E 's/^\[ (soak|info) +\] //')
    printf '%s: %s; %s gtest failures\n' "$pair" "$figures" "$failures" | tee -a "$out"
    grep -E '^  [a-z0-9]+/[a-z]+: ' "$log" | sed 's/^/  /' >> "$out" || true  # per program: agreement, not compared and why
    if grep -q 'Failure$' "$log"; then  # keep the range's log: each finding and its state
      kept="results/soak-$pair-$(grep -oE 'states from [0-9]+' "$log" | head -1 | grep -oE '[0-9]+$').log"
      cp "$log" "$kept"
      grep -A2 '^Failed$' "$log" | grep -vE '^(Failed|--)$' | head -20
      echo "soak.sh: the findings and their states in $kept"
    fi
    rm -f "$log"
  done
  printf '%s: %s states in %d ranges, %s, %d s wall\n' "$pair" "$states" "${#logs[@]}" "$verdict" "$seconds" | tee -a "$out"
done
echo "soak.sh: figures in $out"
exit $status
