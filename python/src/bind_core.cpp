#include "bindings.h"
namespace identune::python {
void BindCore(pybind11::module_& /*m*/) {}
}  // namespace identune::python
