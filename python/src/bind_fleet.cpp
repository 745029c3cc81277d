// identune.fleet's worker side (bindings.h).
#include "bindings.h"

namespace identune::python {

void BindFleet(pybind11::module_& /*m*/) {}

}  // namespace identune::python
