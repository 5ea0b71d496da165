#!/usr/bin/env bash
# Regenerates the reference answers data/reference/answers/*.json from the committed
# scenarios data/reference/scenarios/*.json (see data/reference/README.md).
#
#   scripts/regenerate-references.sh [--cli PATH] [--out DIR] [SCENARIO.json ...]
#
#   --cli PATH   the pathsafe executable (default: $PATHSAFE_CLI, else build/tools/pathsafe)
#   --out DIR    where the answers go (default: data/reference/answers)
#   SCENARIO     scenario files (default: every data/reference/scenarios/*.json)
#
# Per scenario, one `pathsafe eval … --json` per answer (run from the repository root):
#   eq14, eq12, eq11 × {nearest, sound} by glpk-simplex (the reference LP solver);
#   exact × {nearest, sound} by native (GLPK cannot solve `exact`): the library's dense
#   sampling of eq. (2) with golden-section refinement (solve_exact, 64 samples per link),
#   the cross-check, deterministic and without an iteration limit (Ipopt's local
#   solves hit theirs at the contact scenario);
#   eq12, eq11 × sound by ipopt as well: GLPK takes the `sound` cone row through its ℓ1
#   bound, so the backends that solve the cone row exactly are compared with this answer.
# Each answer keeps the eval fields that do not depend on timing (solve_time_us is dropped,
# so a regeneration on an unchanged build reproduces the files byte for byte) and the exact
# command that made it. Needs bash and jq.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

cli="${PATHSAFE_CLI:-build/tools/pathsafe}"
out="data/reference/answers"
scenarios=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --cli) cli="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    -*) echo "regenerate-references.sh: unknown option $1" >&2; exit 2 ;;
    *) scenarios+=("$1"); shift ;;
  esac
done
if [[ ${#scenarios[@]} -eq 0 ]]; then scenarios=(data/reference/scenarios/*.json); fi
command -v jq >/dev/null || { echo "regenerate-references.sh: jq not found" >&2; exit 2; }
[[ -x "$cli" ]] || { echo "regenerate-references.sh: $cli: not an executable (use --cli)" >&2; exit 2; }

# Versions: pathsafe's own, GLPK's from the glpk.h the build compiled against (GLPK has no
# pkg-config file), Ipopt's from pkg-config.
pathsafe_version="$("$cli" --version | head -n 1 | sed 's/^pathsafe //')"
glpk_version="unknown"
cache="$(dirname "$(dirname "$cli")")/CMakeCache.txt"
if [[ -f "$cache" ]]; then
  glpk_h="$(sed -n 's/^GLPK_INCLUDE_DIR:PATH=//p' "$cache")/glpk.h"
  if [[ -f "$glpk_h" ]]; then
    glpk_version="$(sed -n 's/^#define GLP_MAJOR_VERSION *\([0-9]*\).*/\1/p' "$glpk_h").$(sed -n 's/^#define GLP_MINOR_VERSION *\([0-9]*\).*/\1/p' "$glpk_h")"
  fi
fi
ipopt_version="$(pkg-config --modversion ipopt 2>/dev/null || echo unknown)"

# formulation solver rule
answers_spec=(
  "eq14 glpk-simplex nearest" "eq14 glpk-simplex sound"
  "eq12 glpk-simplex nearest" "eq12 glpk-simplex sound"
  "eq11 glpk-simplex nearest" "eq11 glpk-simplex sound"
  "eq12 ipopt sound" "eq11 ipopt sound"
  "exact native nearest" "exact native sound"
)

mkdir -p "$out"
for scenario in "${scenarios[@]}"; do
  name="$(basename "$scenario" .json)"
  tmp="$(mktemp)"
  for spec in "${answers_spec[@]}"; do
    read -r formulation solver rule <<<"$spec"
    args=(eval "$scenario" --formulation "$formulation" --solver "$solver" --capsule-rule "$rule" --json)
    "$cli" "${args[@]}" |
      jq -c --arg cmd "pathsafe ${args[*]}" \
        '{command: $cmd} + (. | del(.solve_time_us, .scenario, .robot))' >>"$tmp"
  done
  jq -s --arg scenario "$scenario" --arg pv "$pathsafe_version" --arg gv "$glpk_version" --arg iv "$ipopt_version" \
    '{scenario: $scenario,
      generator: "scripts/regenerate-references.sh",
      pathsafe_version: $pv,
      glpk_version: $gv,
      ipopt_version: $iv,
      references: {lp: "glpk-simplex", exact: "native", sound_cone: "ipopt"},
      answers: .}' "$tmp" >"$out/$name.json"
  rm -f "$tmp"
  echo "wrote $out/$name.json"
done
