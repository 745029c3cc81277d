// BindModelAssessment (bindings.h): a fitted candidate of identune.fit as a Python object
// over the C++ result itself (ident::ModelAssessment), with what models.json records of
// it under the same names; None where the file writes null (a quantity that is absent or
// not finite, e.g. the criteria of a failed fit).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "bindings.h"
#include "conversions.h"
#include "identune/ident/model_comparison.h"
#include "identune/workflow/models_file.h"

namespace identune::python {

namespace py = pybind11;
using pybind11::literals::operator""_a;

namespace {

// {name: value} of the reported parameters (models.json's "parameters" and "stddev").
py::dict Parameters(const ident::ModelAssessment& m, bool stddev) {
  py::dict d;
  for (const workflow::ReportedParameter& p : workflow::ReportedParameters(m)) {
    d[py::str(p.name)] = stddev ? Finite(p.stddev) : Finite(p.value);
  }
  return d;
}

}  // namespace

void BindModelAssessment(py::module_& m) {
  using ident::ModelAssessment;
  py::class_<ModelAssessment>(m, "ModelAssessment", "A fitted candidate and its assessment")
      .def_property_readonly("structure",
                             [](const ModelAssessment& a) { return a.structure.Code(); })
      .def_property_readonly(
          "input",
          [](const ModelAssessment& a) -> py::object {
            if (!a.fit.model) return py::none();
            const analysis::InputMap input = a.fit.model->input();
            if (input.IsIdentity()) return py::none();
            py::dict d;
            if (input.offset != 0.0) d["offset"] = input.offset;
            if (input.deadzone) {
              d["deadzone"] =
                  py::dict("lower"_a = input.deadzone->lower, "upper"_a = input.deadzone->upper,
                           "assumed_symmetric"_a = input.deadzone->assumed_symmetric);
            }
            return d;
          })
      .def_property_readonly("parameters",
                             [](const ModelAssessment& a) { return Parameters(a, false); })
      .def_property_readonly("stddev", [](const ModelAssessment& a) { return Parameters(a, true); })
      .def_property_readonly("covariance",
                             [](const ModelAssessment& a) -> py::object {
                               const auto& c = a.fit.covariance;
                               if (c.empty()) return py::none();
                               py::array_t<double> out({c.size(), c.size()});
                               auto view = out.mutable_unchecked<2>();
                               for (std::size_t i = 0; i < c.size(); ++i) {
                                 for (std::size_t j = 0; j < c.size(); ++j) {
                                   view(i, j) = std::isfinite(c[i][j]) ? c[i][j] : std::nan("");
                                 }
                               }
                               return out;
                             })
      .def_property_readonly("covariance_parameters",
                             [](const ModelAssessment& a) -> py::object {
                               if (a.fit.covariance.empty()) return py::none();
                               py::list names;
                               for (const auto& p : a.fit.parameters) names.append(p.name);
                               return names;
                             })
      .def_property_readonly("fit_percent",
                             [](const ModelAssessment& a) {
                               return a.fit_validation_percent ? Finite(a.fit_validation_percent)
                                                               : Finite(a.fit_estimation_percent);
                             })
      .def_property_readonly("mse", [](const ModelAssessment& a) { return Finite(a.criteria.mse); })
      .def_property_readonly("aic", [](const ModelAssessment& a) { return Finite(a.criteria.aic); })
      .def_property_readonly("aicc",
                             [](const ModelAssessment& a) { return Finite(a.criteria.aicc); })
      .def_property_readonly("bic", [](const ModelAssessment& a) { return Finite(a.criteria.bic); })
      .def_property_readonly("fpe", [](const ModelAssessment& a) { return Finite(a.criteria.fpe); })
      .def_property_readonly(
          "residuals",
          [](const ModelAssessment& a) {
            return py::dict(
                "autocorrelation_lags_outside_99"_a = a.residuals.autocorrelation_lags_outside,
                "cross_correlation_lags_outside_99"_a = a.residuals.cross_correlation_lags_outside);
          })
      .def_property_readonly("has_model",
                             [](const ModelAssessment& a) { return a.fit.model.has_value(); })
      .def_property_readonly("solver_message",
                             [](const ModelAssessment& a) { return a.fit.message; });
}

}  // namespace identune::python
