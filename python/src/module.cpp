// identune._core: the extension module of the Python package (python/identune/).
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "solver_log.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "identune's C++ core; use the package identune, not this module";
  m.attr("__version__") = IDENTUNE_VERSION;
  // Ceres' log (glog) stays off the interpreter's stderr unless IDENTUNE_LOG is set.
  identune::cli::RouteSolverLog(false);
  identune::python::BindErrors(m);
  identune::python::BindSettings(m);
  identune::python::BindAnalysis(m);
  identune::python::BindModelAssessment(m);
  identune::python::BindCore(m);
  identune::python::BindFleet(m);
}
