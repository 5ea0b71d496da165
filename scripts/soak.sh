#!/usr/bin/env bash
# The soak (long mode, not in CI): PATHSAFE_SOAK_STATES seeded random states (default 10⁶) per
# backend pair, each pair one test of build/'s pathsafe_tests (Release, scripts/build.sh):
#   eq14 closed-form vs glpk-simplex   CrossValSoak.DISABLED_Eq14ClosedFormAgreesWithGlpkSimplex
#   eq11 native vs glpk-simplex        CrossValSoak.DISABLED_Eq11NativeAgreesWithGlpkSimplex
#   certified exact vs brute force     CertifiedExact.NeverAboveBruteForceAndWithinTolerance
# Each prints its states, disagreements and unsafe answers (δ above the safe value) and fails
# on any; this script adds the wall time and writes every figure to results/soak.txt (the
# README's "Reliability" quotes the last run).
#   scripts/soak.sh [pair...]        pairs: eq14 eq11 certified (default: all three)
# Environment: PATHSAFE_SOAK_STATES, PATHSAFE_TEST_SEED (randomizer.hpp), PATHSAFE_BUILD_DIR.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

states=${PATHSAFE_SOAK_STATES:-1000000}
build_dir=${PATHSAFE_BUILD_DIR:-build}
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
  log=$(mktemp)
  if PATHSAFE_TEST_COUNT="$states" "$build_dir/tests/pathsafe_tests" --gtest_also_run_disabled_tests \
       --gtest_filter="$filter" > "$log" 2>&1; then
    verdict=passed
  else
    verdict=FAILED
    status=1
  fi
  seconds=$((SECONDS - start))
  failures=$(grep -c 'Failure$' "$log" || true)
  figures=$(grep -E '^\[ (soak|info) ' "$log" | head -1 | sed -E 's/^\[ (soak|info) +\] //')
  printf '%s: %s; %s gtest failures; %s; %d s wall\n' "$pair" "$figures" "$failures" "$verdict" "$seconds" | tee -a "$out"
  [[ $verdict == passed ]] || tail -40 "$log"
  rm -f "$log"
done
echo "soak.sh: figures in $out"
exit $status
