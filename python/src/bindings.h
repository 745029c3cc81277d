// The parts of the extension module identune._core, each registered by one function
// (module.cpp calls them in order). The module is a thin binding: conversions between
// NumPy/Python values and the C++ types, the workflow's settings structs, then the very
// steps the CLI calls (workflow/), so that every number and every JSON text is the CLI's.
#pragma once

#include <pybind11/pybind11.h>

namespace identune::python {

/// InvalidInputError (a ValueError) and NumericalError (a RuntimeError), and the
/// translation of the C++ exceptions: identune::InvalidInput and identune::FileError become
/// InvalidInputError with the same message (library fields named as settings).
void BindErrors(pybind11::module_& m);

/// FitSettings, TuningSettings, AnalyzeOptions, ExportOptions: the workflow's settings
/// structs, one attribute per keyword.
void BindSettings(pybind11::module_& m);

/// LoopAnalysis, LoopCurves, UltimateGain, StepResponse: identune.analyze's results.
void BindAnalysis(pybind11::module_& m);

/// ModelAssessment: a fitted candidate of identune.fit.
void BindModelAssessment(pybind11::module_& m);

/// Recording, read, Model, fit, Gains, tune, analyze, export_c.
void BindCore(pybind11::module_& m);

/// What identune.fleet runs on each worker: one recording as `identune batch` computes it.
void BindFleet(pybind11::module_& m);

}  // namespace identune::python
