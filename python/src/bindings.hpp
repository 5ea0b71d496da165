#pragma once
// The parts of the `pathsafe` Python module, one file each; module.cpp calls them in order.

#include <vector>

#include <pybind11/pybind11.h>

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"

namespace pathsafe::python {

namespace py = pybind11;

void bind_errors(py::module_& m);      // errors.cpp: InputError, OptionError
void bind_model(py::module_& m);       // model.cpp: Robot, Obstacle, Task, Scenario, loaders
/// geometry.cpp: Robot's kinematics, Jacobians and rows E, f, t_b (called by bind_model).
void bind_robot_geometry(py::class_<Robot>& robot);
void bind_cycle(py::module_& m);       // cycle.cpp: SafetyCycle, CycleResult, backends
void bind_case_study(py::module_& m);  // case_study.cpp: run_case_study, benchmark_states

/// A row set as a dict of arrays (E, f, t_b, …; geometry.cpp).
py::dict rows_dict(const Kinematics& kin, const ConstraintSet& rows);

/// Obstacles from Python: a sequence of Obstacle, or a float64 array of points, shape (m, 3).
void obstacles_from(const py::handle& value, std::vector<Obstacle>& out);

}  // namespace pathsafe::python
