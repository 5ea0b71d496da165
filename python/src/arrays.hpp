#pragma once
// NumPy arrays in and out of the module. Inputs must be float64 of the stated shape (a Python
// list or tuple is converted first): another dtype is a TypeError and another shape a ValueError,
// each naming the argument, so a float32 or int array is never silently rounded or cast.

#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "pathsafe/types.hpp"

namespace pathsafe::python {

namespace py = pybind11;

/// `value` as a C-contiguous float64 array with `ndim` dimensions; each `shape` entry ≥ 0 must
/// match (−1: any). Throws TypeError (dtype) or ValueError (shape) naming `name`.
py::array_t<double, py::array::c_style> float_array(const py::handle& value, const char* name,
                                                    std::initializer_list<py::ssize_t> shape);

/// A vector of `size` entries (float64, shape (size,)), checked as above.
JointVector joint_vector(const py::handle& value, const char* name, int size);
Vector3 vector3(const py::handle& value, const char* name);

/// Copies into new NumPy arrays.
py::array_t<double> to_array(const Eigen::Ref<const Eigen::VectorXd>& v);
py::array_t<double> matrix_array(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& m);

}  // namespace pathsafe::python
