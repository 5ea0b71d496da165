# The module from the install prefix: installs this build into a scratch prefix and imports
# pathsafe from <prefix>/<PATHSAFE_PYTHON_INSTALL_DIR> (not from the build tree), then runs one cycle.
#   cmake -DBUILD_DIR=... -DPREFIX=... -DSITE=lib/python3.11/site-packages -DPYTHON=... -DSCENARIO=... -P run_installed_test.cmake
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}"
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} failed (${rc})")
endif()
set(check [=[
import sys, pathsafe
assert pathsafe.__file__.startswith(sys.argv[1]), pathsafe.__file__
sc = pathsafe.load_scenario(sys.argv[2])
out = pathsafe.SafetyCycle(sc.robot).update(sc.q, sc.qdot, sc.obstacles)
assert 0.0 <= out.delta <= 1.0 and str(out.status) == "optimal", out
print(pathsafe.__file__, out.delta)
]=])
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${PREFIX}/${SITE}" PYTHONDONTWRITEBYTECODE=1
          "${PYTHON}" -c "${check}" "${PREFIX}/${SITE}" "${SCENARIO}"
  WORKING_DIRECTORY "${PREFIX}"  # python -c puts the working folder first on sys.path
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "import pathsafe from ${PREFIX}/${SITE} failed (${rc})")
endif()
if(NOT EXISTS "${PREFIX}/${SITE}/pathsafe.pyi")
  message(FATAL_ERROR "${PREFIX}/${SITE}/pathsafe.pyi was not installed")
endif()
