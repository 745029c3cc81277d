// Conversions between Python values and the C++ types of the libraries, and the
// exceptions the binding raises. Each conversion checks what it takes and refuses with an
// identune::InvalidInput naming the argument (InvalidInputError in Python), so that a
// wrong array never reaches the libraries.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace identune::python {

/// A numerical failure (no convergence, no feasible controller): NumericalError in Python.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The values of a one-dimensional array of real numbers (any NumPy real or integer dtype,
/// or a sequence of numbers), copied into a vector: the libraries own their data. A
/// non-contiguous view or another dtype is converted (NumPy copies it once, then the
/// vector is filled). Finiteness is checked where the value is used (e.g. IoData).
/// @throws InvalidInput "NAME: ..." for another shape, a complex, boolean or non-numeric
/// dtype, or an object that is no array.
std::vector<double> ToVector(const pybind11::handle& values, const std::string& name);

/// A read-only NumPy view of `values`, which `owner` keeps alive: no copy.
pybind11::array_t<double> View(const std::vector<double>& values, const pybind11::handle& owner);

/// A number as the files write it: the value, or absent (None, JSON null) where it is not
/// finite (the Ms of an unstable loop, the criteria of a failed fit).
std::optional<double> Finite(double value);
std::optional<double> Finite(const std::optional<double>& value);

/// A copy of `values` as a new NumPy array.
pybind11::array_t<double> Copy(const std::vector<double>& values);

}  // namespace identune::python
