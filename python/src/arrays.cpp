#include "arrays.hpp"

#include <cstring>
#include <vector>

namespace pathsafe::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string shape_text(std::initializer_list<py::ssize_t> shape) {
  std::string s = "(";
  int i = 0;
  for (py::ssize_t n : shape) s += (i++ ? ", " : "") + (n < 0 ? std::string("m") : std::to_string(n));
  return s + (shape.size() == 1 ? ",)" : ")");
}

}  // namespace

py::array_t<double, py::array::c_style> float_array(const py::handle& value, const char* name,
                                                    std::initializer_list<py::ssize_t> shape) {
  py::array a;
  if (py::isinstance<py::array>(value)) {
    a = py::reinterpret_borrow<py::array>(value);
    if (!a.dtype().is(py::dtype::of<double>())) {
      throw py::type_error(std::string(name) + ": expected a float64 array, got dtype " +
                           std::string(py::str(a.dtype())) + " (convert with numpy.asarray(x, dtype=float))");
    }
  } else {
    try {
      a = py::array_t<double, py::array::forcecast>::ensure(value);
    } catch (const py::error_already_set&) {
      a = py::array();
    }
    if (!a) throw py::type_error(std::string(name) + ": expected a float64 array or a sequence of numbers");
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  py::ssize_t i = 0;
  for (py::ssize_t n : shape) {
    if (ok && n >= 0 && a.shape(i) != n) ok = false;
    ++i;
  }
  if (!ok) {
    throw py::value_error(std::string(name) + ": expected shape " + shape_text(shape) + ", got " + shape_text(a));
  }
  return py::array_t<double, py::array::c_style>::ensure(a);
}

JointVector joint_vector(const py::handle& value, const char* name, int size) {
  const auto a = float_array(value, name, {size});
  JointVector v(size);
  std::memcpy(v.data(), a.data(), sizeof(double) * static_cast<size_t>(size));
  return v;
}

Vector3 vector3(const py::handle& value, const char* name) {
  const auto a = float_array(value, name, {3});
  return Vector3(a.at(0), a.at(1), a.at(2));
}

py::array_t<double> to_array(const Eigen::Ref<const Eigen::VectorXd>& v) {
  py::array_t<double> a(v.size());
  if (v.size() > 0) std::memcpy(a.mutable_data(), v.data(), sizeof(double) * static_cast<size_t>(v.size()));
  return a;
}

py::array_t<double> matrix_array(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) a.mutable_at(r, c) = m(r, c);
  return a;
}

}  // namespace pathsafe::python
