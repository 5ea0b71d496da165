// Errors as Python sees them: bad files and fields are pathsafe.InputError (a ValueError with
// .file and .field), bad option values pathsafe.OptionError (a ValueError naming the option, as
// the command line's message does); std::invalid_argument from validate() is a ValueError.

#include "bindings.hpp"
#include "common.hpp"
#include "pathsafe/io.hpp"

namespace pathsafe::python {

void bind_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<cli::UsageError> option_error(m, "OptionError", PyExc_ValueError);
  input_error.doc() = "Bad input file or field: a ValueError whose message names the file and the field; "
                      "attributes file and field.";
  option_error.doc() = "Bad option value (formulation, solver, capsule rule, criterion, tolerance, human motion): "
                       "a ValueError whose message names the option as the command line does.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::handle(input_error.ptr())(e.what());
      error.attr("file") = e.file();
      error.attr("field") = e.field();
      PyErr_SetObject(input_error.ptr(), error.ptr());
    } catch (const cli::UsageError& e) {
      option_error(e.what());
    }
  });
}

}  // namespace pathsafe::python
