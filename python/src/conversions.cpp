#include "conversions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::python {

namespace py = pybind11;

namespace {

std::string ShapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    text += fmt::format("{}{}", d ? ", " : "", a.shape(d));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

std::vector<double> ToVector(const py::handle& values, const std::string& name) {
  py::array array;
  try {
    array = py::array::ensure(values);
  } catch (const py::error_already_set&) {
    array = py::array();
  }
  if (!array) {
    throw InvalidInput(fmt::format("{}: expected a one-dimensional array of numbers, got {}", name,
                                   py::str(py::type::of(values)).cast<std::string>()));
  }
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InvalidInput(fmt::format("{}: dtype {} is not a real number type (float or integer)",
                                   name, py::str(array.dtype()).cast<std::string>()));
  }
  if (array.ndim() != 1) {
    throw InvalidInput(
        fmt::format("{}: expected a one-dimensional array, got shape {}", name, ShapeText(array)));
  }
  // Contiguous float64: read in place; anything else: NumPy converts (one copy).
  const auto doubles =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!doubles) throw InvalidInput(fmt::format("{}: cannot be converted to float64", name));
  const double* data = doubles.data();
  return {data, data + doubles.size()};
}

py::array_t<double> View(const std::vector<double>& values, const py::handle& owner) {
  py::array_t<double> view(static_cast<py::ssize_t>(values.size()), values.data(), owner);
  // Read-only: the C++ object is immutable, and a write would bypass its checks.
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::array_t<double> Copy(const std::vector<double>& values) {
  py::array_t<double> copy(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), copy.mutable_data());
  return copy;
}

std::optional<double> Finite(double value) {
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<double> Finite(const std::optional<double>& value) {
  return value ? Finite(*value) : std::nullopt;
}

}  // namespace identune::python
