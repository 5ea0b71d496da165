# Sourced by the scripts that configure a build (build.sh, test-sanitizers.sh, fuzz.sh): the
# settings they share, from the environment.
#   PATHSAFE_WERROR      ON/OFF: warnings as errors (default: ON when CI is set, else OFF) -> $werror
#   PATHSAFE_CMAKE_ARGS  more configure arguments, split on spaces                        -> ${extra_args[@]}
if [[ -n "${PATHSAFE_WERROR:-}" ]]; then
  werror=$PATHSAFE_WERROR
elif [[ -n "${CI:-}" && "${CI}" != "false" ]]; then
  werror=ON
else
  werror=OFF
fi
read -r -a extra_args <<< "${PATHSAFE_CMAKE_ARGS:-}"
