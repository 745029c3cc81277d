// BindErrors (bindings.h): the Python exceptions and the translation of the C++ ones.
#include <exception>

#include "bindings.h"
#include "conversions.h"
#include "identune/analysis/error.h"
#include "identune/workflow/setting_rules.h"

namespace identune::python {

namespace py = pybind11;

void BindErrors(py::module_& m) {
  // Created once, kept for the translator (the module lives as long as the interpreter).
  static py::exception<InvalidInput> invalid(m, "InvalidInputError", PyExc_ValueError);
  static py::exception<NumericalFailure> numerical(m, "NumericalError", PyExc_RuntimeError);
  invalid.doc() =
      "A value, array, file or option that breaks one of identune's rules (a ValueError); "
      "the message is the CLI's (exit code 2, or 1 for an invalid option).";
  numerical.doc() =
      "A numerical failure: no model converged, no feasible controller (a RuntimeError); "
      "the CLI's exit code 3.";
  // By value: pybind11's translator type is void (*)(std::exception_ptr).
  // NOLINTNEXTLINE(performance-unnecessary-value-param)
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const InvalidInput& e) {
      PyErr_SetString(invalid.ptr(), workflow::InSettingTerms(e.what()).c_str());
    } catch (const FileError& e) {
      PyErr_SetString(invalid.ptr(), e.what());
    } catch (const NumericalFailure& e) {
      PyErr_SetString(numerical.ptr(), workflow::InSettingTerms(e.what()).c_str());
    }
  });
}

}  // namespace identune::python
