// `import pathsafe`: the library's objects and statuses with NumPy arrays (README, "Python").
//
//   import pathsafe
//   sc = pathsafe.load_scenario("data/scenarios/fig3.json")
//   cycle = pathsafe.SafetyCycle(sc.robot, formulation="eq14", solver="closed-form")
//   print(cycle.update(sc.q, sc.qdot, sc.obstacles).delta)

#include "bindings.hpp"
#include "pathsafe/config.hpp"

PYBIND11_MODULE(pathsafe, m) {
  namespace py = pybind11;
  m.doc() = "Path-consistent safety velocity scaling (Zanchettin & Rocco, IROS 2013): the pathsafe C++ library "
            "from Python. Units: metres, radians, seconds.";
  m.attr("__version__") = PATHSAFE_VERSION_STRING;
  pathsafe::python::bind_errors(m);
  pathsafe::python::bind_model(m);
  pathsafe::python::bind_cycle(m);
  pathsafe::python::bind_case_study(m);
  py::dict build;
  build["ceres"] = static_cast<bool>(PATHSAFE_HAS_CERES);
  build["glpk"] = static_cast<bool>(PATHSAFE_HAS_GLPK);
  build["ipopt"] = static_cast<bool>(PATHSAFE_HAS_IPOPT);
  build["nlopt"] = static_cast<bool>(PATHSAFE_HAS_NLOPT);
  m.attr("BUILD") = build;
}
