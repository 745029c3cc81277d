// BindCore (bindings.h): the core of the Python API. The options arrive as the workflow's
// settings structs (bind_settings.cpp), set keyword by keyword by the Python layer
// (python/identune/__init__.py), checked here by the rules the CLI checks its flags by
// (workflow::Check*), and run by the very steps the CLI runs (workflow/): the same
// defaults, the same checks, messages that name the keyword.
//
// Copies: a Recording's arrays are copied once into its IoData (the libraries own their
// data) and read back as read-only views; fit() copies the IoData of its recordings into
// the fit's own list (the FitStep keeps them for models.json); results are returned as new
// arrays, except the views of a Recording.
#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "conversions.h"
#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/recording_reader.h"
#include "identune/ident/uniform_sampling.h"
#include "identune/workflow/analysis_file.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/export.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"
#include "recording.h"

namespace identune::python {

namespace py = pybind11;
using pybind11::literals::operator""_a;

namespace {

using RecordingPtr = std::shared_ptr<PyRecording>;

// ---- plants --------------------------------------------------------------------------

// A plant model: the linear part with its exact deadtime and the input characteristic in
// front of it (identity for a linear model).
struct PyPlant {
  analysis::TransferFunction model;
  analysis::InputMap input{};
};

PyPlant MakePlant(const py::handle& num, const py::handle& den, double delay_s,
                  std::optional<double> offset, std::optional<double> lower,
                  std::optional<double> upper) {
  PyPlant p{analysis::TransferFunction(ToVector(num, "num"), ToVector(den, "den"), delay_s), {}};
  if (lower.has_value() != upper.has_value()) {
    throw InvalidInput("deadzone: give both lower and upper, or neither");
  }
  if (offset) p.input.offset = *offset;
  if (lower) {
    if (!std::isfinite(*lower) || !std::isfinite(*upper) || *lower > *upper) {
      throw InvalidInput(
          fmt::format("deadzone: needs finite lower <= upper, got {} and {}", *lower, *upper));
    }
    p.input.deadzone = analysis::DeadZone{*lower, *upper, false};
  }
  return p;
}

py::array_t<std::complex<double>> FrequencyResponseOf(const PyPlant& p, const py::handle& w) {
  const std::vector<double> frequencies = ToVector(w, "w");
  std::vector<std::complex<double>> g;
  {
    py::gil_scoped_release release;
    g = analysis::FrequencyResponse(p.model, frequencies);
  }
  py::array_t<std::complex<double>> out(static_cast<py::ssize_t>(g.size()));
  std::copy(g.begin(), g.end(), out.mutable_data());
  return out;
}

std::vector<double> CheckedOutput(std::vector<double> y, double Ts) {
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (!std::isfinite(y[k])) {
      throw NumericalFailure(
          fmt::format("the response overflows at t = {} s (the model is unstable)",
                      static_cast<double>(k) * Ts));
    }
  }
  return y;
}

py::array_t<double> SimulateOf(const PyPlant& p, const py::handle& u_values, double Ts) {
  std::vector<double> u = ToVector(u_values, "u");
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (!std::isfinite(u[k])) throw InvalidInput(fmt::format("u[{}] is not finite", k));
  }
  std::vector<double> y;
  {
    py::gil_scoped_release release;
    // The linear part is driven through the input characteristic, v = dz(u - u0), as
    // `identune simulate` does.
    for (double& v : u) v = p.input(v);
    const analysis::SampledPlant plant(p.model, Ts);
    y = CheckedOutput(analysis::Simulate(plant, u), Ts);
  }
  return Copy(y);
}

// The unit step response at t = k Ts (exact at the samples: the zero-order hold of a step
// is the step itself), through the linear part.
py::array_t<double> StepOf(const PyPlant& p, const py::handle& t_values) {
  const std::vector<double> t = ToVector(t_values, "t");
  if (t.size() < 2) throw InvalidInput("t: needs at least 2 times");
  // IoData's rule (uniform_sampling.h): the times of a recording are accepted here too.
  const double Ts = ident::MeanStep(t);
  if (t.front() != 0.0 || !(Ts > 0.0)) {
    throw InvalidInput("t: must start at 0 and increase (uniform times k Ts)");
  }
  if (const auto bad = ident::FindNonUniformStep(t)) {
    throw InvalidInput(
        fmt::format("t: not uniformly spaced at t[{}] = {}", bad->index, t[bad->index]));
  }
  std::vector<double> y;
  {
    py::gil_scoped_release release;
    y = CheckedOutput(analysis::StepResponse(p.model, Ts, t.size()), Ts);
  }
  return Copy(y);
}

// ---- fit ----------------------------------------------------------------------------

struct PyFit {
  std::vector<ident::IoData> data, validation;
  std::vector<std::string> files;
  workflow::FitStep step;
  std::string models_json;
};
using FitPtr = std::shared_ptr<PyFit>;

FitPtr Fit(const std::vector<RecordingPtr>& recordings, const std::vector<RecordingPtr>& validate,
           const workflow::FitSettings& settings) {
  if (recordings.empty()) throw InvalidInput("fit: no recordings");
  workflow::CheckFitSettings(settings);
  const ident::ComparisonOptions options =
      workflow::ComparisonOptionsOf(settings, !validate.empty());
  auto fit = std::make_shared<PyFit>();
  {
    py::gil_scoped_release release;
    for (const RecordingPtr& r : recordings) {
      fit->data.push_back(*r->data);
      fit->files.push_back(r->name);
    }
    for (const RecordingPtr& r : validate) fit->validation.push_back(*r->data);
    // What FitFiles does after reading (workflow/fit.h), on recordings already read.
    fit->step = workflow::FitRecordings(fit->data, fit->validation, fit->files, options,
                                        settings.structures, settings.frf_segment);
    fit->models_json =
        workflow::FormatModelsFile(workflow::ModelsContent(fit->step, fit->data, fit->files));
  }
  return fit;
}

py::dict EmpiricalOf(const ident::EmpiricalFrequencyResponse& e) {
  py::array_t<std::complex<double>> response(static_cast<py::ssize_t>(e.response.size()));
  std::copy(e.response.begin(), e.response.end(), response.mutable_data());
  std::vector<double> reliable(e.reliable.begin(), e.reliable.end());
  py::array_t<bool> reliable_mask(static_cast<py::ssize_t>(e.reliable.size()));
  for (std::size_t k = 0; k < e.reliable.size(); ++k) {
    reliable_mask.mutable_data()[k] = e.reliable[k] != 0;
  }
  return py::dict(
      "w"_a = Copy(e.frequency_rad_per_s), "response"_a = response,
      "magnitude_db"_a = Copy(e.magnitude_db), "phase_deg"_a = Copy(e.phase_deg),
      "coherence"_a = Copy(e.coherence), "magnitude_db_low"_a = Copy(e.magnitude_db_low),
      "magnitude_db_high"_a = Copy(e.magnitude_db_high), "phase_deg_low"_a = Copy(e.phase_deg_low),
      "phase_deg_high"_a = Copy(e.phase_deg_high), "reliable"_a = reliable_mask,
      "segment_samples"_a = e.segment_samples, "segments"_a = e.segments,
      "resolution_rad_per_s"_a = e.resolution_rad_per_s, "confidence"_a = e.confidence);
}

// ---- tune ---------------------------------------------------------------------------

struct PyTune {
  workflow::TuneStep step;
  std::string gains_json;
};
using TunePtr = std::shared_ptr<PyTune>;

TunePtr Finish(workflow::TuneStep step) {
  if (!step.result.IsSolutionUsable()) {
    throw NumericalFailure(step.result.message);
  }
  auto t = std::make_shared<PyTune>();
  t->gains_json = workflow::FormatGainsFile(step);
  t->step = std::move(step);
  return t;
}

// `identune tune --model FILE [--order K]`: byte for byte.
TunePtr TuneFile(const std::string& file, std::optional<int> order,
                 const workflow::TuningSettings& settings) {
  workflow::CheckTuningSettings(settings);
  if (order) workflow::Require("order", *order);
  py::gil_scoped_release release;
  return Finish(workflow::TuneModelFile(file, order, settings));
}

// A model of a fit, with the fit's other models (--robust) and its recording's Ts, as
// `tune --model models.json` on that fit's models.json named `name`.
TunePtr TuneFit(const FitPtr& fit, std::size_t index, const std::string& name,
                const workflow::TuningSettings& settings) {
  workflow::CheckTuningSettings(settings);
  if (index >= fit->step.comparison.models.size()) throw InvalidInput("tune: no such model");
  py::gil_scoped_release release;
  const workflow::PlantSet plants = workflow::PlantsOf(fit->step.comparison, index, name);
  return Finish(
      workflow::Tune(plants, workflow::ResolveTuning(settings, fit->data.front().Ts()), settings));
}

// A plant given by its coefficients, alone (no recorded Ts: --Ts or the default).
TunePtr TunePlant(const PyPlant& plant, const std::string& name,
                  const workflow::TuningSettings& settings) {
  workflow::CheckTuningSettings(settings);
  py::gil_scoped_release release;
  const workflow::ModelEntry entry{plant.model.order(), plant.model, plant.input};
  const workflow::PlantSet plants{{entry},      plant.model, std::nullopt,
                                  std::nullopt, name,        plant.input};
  return Finish(workflow::Tune(plants, workflow::ResolveTuning(settings, std::nullopt), settings));
}

// Every objective's value, named as gains.json's "values" (None where it writes null).
py::dict ValuesOf(const design::ObjectiveValues& v) {
  return py::dict("setpoint_ise"_a = Finite(v.setpoint_ise),
                  "setpoint_iae"_a = Finite(v.setpoint_iae), "load_iae"_a = Finite(v.load_iae),
                  "load_ise"_a = Finite(v.load_ise), "load_ie"_a = Finite(v.load_ie));
}

py::list BaselinesOf(const workflow::TuneStep& step) {
  py::list rows;
  for (const workflow::BaselineRow& row : step.baselines) {
    py::dict d("key"_a = row.key, "label"_a = row.label, "note"_a = row.note);
    const design::LoopPerformance& p = row.performance;
    d["gains"] = row.gains ? py::cast(*row.gains) : py::none();
    d["ise"] = row.gains ? py::cast(p.ise) : py::none();
    d["Ms"] = row.gains ? py::cast(p.Ms) : py::none();
    d["stable"] = row.gains ? py::cast(p.stable) : py::none();
    d["Mt"] = row.gains ? py::cast(Finite(p.Mt)) : py::none();
    d["Mks"] = row.gains ? py::cast(Finite(p.Mks)) : py::none();
    d["values"] = row.gains ? py::object(ValuesOf(p.values)) : py::none();
    d["objective_value"] =
        row.gains ? py::cast(Finite(p.values.Of(step.tuning.objective))) : py::none();
    rows.append(d);
  }
  return rows;
}

// The trade-off front as gains.json's "tradeoff" holds it, the points' controllers as Gains
// (None for an infeasible point); None when none was swept.
py::object TradeoffOf(const workflow::TuneStep& step) {
  if (!step.tradeoff) return py::none();
  const design::TradeoffFront& front = *step.tradeoff;
  const bool ms = front.limit == design::TradeoffLimit::kMs;
  py::list points;
  for (const design::TradeoffPoint& p : front.points) {
    py::dict d("limit"_a = p.limit, "feasible"_a = p.feasible);
    d["objective"] = p.feasible ? py::cast(Finite(p.objective)) : py::none();
    d["Ms"] = p.feasible ? py::cast(Finite(p.Ms)) : py::none();
    d["Mt"] = p.feasible ? py::cast(Finite(p.Mt)) : py::none();
    d["Mks"] = p.feasible ? py::cast(Finite(p.Mks)) : py::none();
    d["gains"] = p.gains ? py::cast(*p.gains) : py::none();
    points.append(d);
  }
  const design::TuningResult& r = step.result;
  const std::optional<double> own =
      ms ? std::optional(step.tuning.ms_limit) : step.tuning.mks_limit;
  return py::dict(
      "limit"_a = ms ? "ms" : "mks", "points"_a = points,
      "chosen"_a = py::dict("limit"_a = own, "value"_a = ms ? Finite(r.Ms) : Finite(r.Mks),
                            "objective"_a = Finite(r.objective)));
}

// Gains(...) in Python: the refined PID with its measurement filter (filter_order 0: none,
// Tf then None).
design::PidGains MakeGains(double Kp, double Ti, double Td, double b, double N,
                           std::optional<double> umin, std::optional<double> umax,
                           std::optional<double> Tt, int filter_order, std::optional<double> Tf) {
  const design::PidGains gains(Kp, Ti, Td, b, N, umin, umax, Tt);
  if (filter_order == 0 && Tf) throw InvalidInput("Tf: needs filter_order 1 or 2");
  if (filter_order != 0 && !Tf) throw InvalidInput("Tf: filter_order 1 or 2 needs Tf [s]");
  return gains.WithFilter({filter_order, Tf.value_or(0.0)});
}

// ---- analyze and export ---------------------------------------------------------------

struct PyAnalysis {
  workflow::AnalyzeStep step;
  std::string json;
};

std::shared_ptr<PyAnalysis> Analyze(const PyPlant& plant,
                                    const std::optional<design::PidGains>& gains,
                                    const TunePtr& tuned, const workflow::AnalyzeOptions& options) {
  workflow::CheckAnalyzeOptions(options);
  if (options.sampled && !gains) throw InvalidInput("analyze: sampled=True needs gains");
  py::gil_scoped_release release;
  // The controller as tuned: its dead-zone compensator (analyze --pid gains.json).
  std::optional<design::InputCompensator> compensator;
  if (tuned) compensator = tuned->step.tuning.closed_loop.compensator;
  workflow::AnalyzeStep step =
      workflow::Analyze(plant.model, gains, options, plant.input, compensator);
  std::string json = workflow::FormatAnalysisFile(step);
  return std::make_shared<PyAnalysis>(PyAnalysis{std::move(step), std::move(json)});
}

// The gains document `export` reads: a tuning's gains.json (as just written), a gains file,
// or bare gains.
workflow::GainsDocument DocumentOf(const py::object& gains, const std::string& source) {
  if (py::isinstance<PyTune>(gains)) {
    return workflow::GainsDocumentOf(gains.cast<const PyTune&>().step, source);
  }
  const auto& g = gains.cast<const design::PidGains&>();
  nlohmann::json object = {
      {"Kp", g.Kp()}, {"Ti", g.Ti()}, {"Td", g.Td()}, {"b", g.b()}, {"N", g.N()}};
  if (g.filter().order != 0) {
    object["filter_order"] = g.filter().order;
    object["Tf"] = g.filter().Tf;
  }
  if (std::isfinite(g.umin())) object["umin"] = g.umin();
  if (std::isfinite(g.umax())) object["umax"] = g.umax();
  object["Tt"] = g.Tt();
  return workflow::GainsDocumentOf(object, source);
}

std::string ExportDocument(const workflow::GainsDocument& document,
                           const std::optional<PyPlant>& plant, workflow::ExportOptions options,
                           bool json) {
  workflow::CheckExportOptions(options);
  if (plant) options.plant_input = plant->input;
  const workflow::ExportStep step = workflow::Export(document, options);
  return json ? workflow::FormatExportJson(step) : workflow::FormatExportHeader(step);
}

}  // namespace

void BindCore(py::module_& m) {
  py::class_<PyRecording, RecordingPtr>(m, "Recording")
      .def(py::init([](const py::handle& u, const py::handle& y, std::optional<double> Ts,
                       const py::object& t, std::string name) {
             auto r = std::make_shared<PyRecording>();
             r->name = std::move(name);
             if (t.is_none()) {
               if (!Ts) throw InvalidInput("Recording: give Ts, or the time stamps t");
               r->data = std::make_shared<const ident::IoData>(
                   ident::IoData::FromSamples(ToVector(u, "u"), ToVector(y, "y"), *Ts));
             } else {
               std::vector<double> time = ToVector(t, "t");
               const double mean_step = time.size() > 1 ? (time.back() - time.front()) /
                                                              static_cast<double>(time.size() - 1)
                                                        : 0.0;
               r->data = std::make_shared<const ident::IoData>(
                   std::move(time), ToVector(u, "u"), ToVector(y, "y"), Ts.value_or(mean_step));
             }
             return r;
           }),
           "u"_a, "y"_a, "Ts"_a = py::none(), py::kw_only(), "t"_a = py::none(),
           "name"_a = "<array>")
      .def_property_readonly("t",
                             [](const py::object& self) {
                               return View(self.cast<const PyRecording&>().data->time(), self);
                             })
      .def_property_readonly("u",
                             [](const py::object& self) {
                               return View(self.cast<const PyRecording&>().data->u(), self);
                             })
      .def_property_readonly("y",
                             [](const py::object& self) {
                               return View(self.cast<const PyRecording&>().data->y(), self);
                             })
      .def_property_readonly("Ts", [](const PyRecording& r) { return r.data->Ts(); })
      .def_readonly("name", &PyRecording::name)
      .def("__len__", [](const PyRecording& r) { return r.data->size(); })
      .def(py::pickle(
          [](const PyRecording& r) {
            return py::make_tuple(Copy(r.data->time()), Copy(r.data->u()), Copy(r.data->y()),
                                  r.data->Ts(), r.name);
          },
          [](const py::tuple& s) {
            auto r = std::make_shared<PyRecording>();
            r->data = std::make_shared<const ident::IoData>(
                ToVector(s[0], "t"), ToVector(s[1], "u"), ToVector(s[2], "y"), s[3].cast<double>());
            r->name = s[4].cast<std::string>();
            return r;
          }));

  m.def(
      "_read",
      [](const std::string& path, const std::string& input, const std::string& output,
         const std::string& time, std::optional<double> Ts) {
        ident::CsvOptions columns;
        columns.input_column = input;
        columns.output_column = output;
        columns.time_column = time;
        columns.Ts = Ts;
        auto r = std::make_shared<PyRecording>();
        r->name = path;
        {
          py::gil_scoped_release release;
          r->data = std::make_shared<const ident::IoData>(ident::ReadRecording(path, columns));
        }
        return r;
      },
      "path"_a, "input"_a, "output"_a, "time"_a, "Ts"_a);

  py::class_<PyPlant>(m, "_Plant")
      .def(py::init(&MakePlant), "num"_a, "den"_a, "delay_s"_a, "offset"_a = py::none(),
           "lower"_a = py::none(), "upper"_a = py::none())
      .def_property_readonly("num", [](const PyPlant& p) { return Copy(p.model.num()); })
      .def_property_readonly("den", [](const PyPlant& p) { return Copy(p.model.den()); })
      .def_property_readonly("delay_s", [](const PyPlant& p) { return p.model.delay_s(); })
      .def("frequency_response", &FrequencyResponseOf, "w"_a)
      .def("simulate", &SimulateOf, "u"_a, "Ts"_a)
      .def("step", &StepOf, "t"_a)
      .def(py::pickle(
          [](const PyPlant& p) {
            py::object lower = py::none(), upper = py::none();
            if (p.input.deadzone) {
              lower = py::cast(p.input.deadzone->lower);
              upper = py::cast(p.input.deadzone->upper);
            }
            return py::make_tuple(Copy(p.model.num()), Copy(p.model.den()), p.model.delay_s(),
                                  p.input.offset, lower, upper);
          },
          [](const py::tuple& s) {
            return MakePlant(s[0], s[1], s[2].cast<double>(), s[3].cast<double>(),
                             s[4].cast<std::optional<double>>(),
                             s[5].cast<std::optional<double>>());
          }));

  py::class_<PyFit, FitPtr>(m, "_Fit")
      .def_readonly("models_json", &PyFit::models_json)
      .def_property_readonly("recommendation",
                             [](const PyFit& f) { return f.step.comparison.reason; })
      .def_property_readonly("selected_index",
                             [](const PyFit& f) { return f.step.comparison.selected_index; })
      .def_property_readonly("warnings",
                             [](const PyFit& f) {
                               std::vector<std::string> all;
                               for (std::size_t i = 0; i < f.step.data_warnings.size(); ++i) {
                                 for (const std::string& w : f.step.data_warnings[i]) {
                                   all.push_back(f.files[i] + ": " + w);
                                 }
                               }
                               for (const std::string& w : f.step.comparison.warnings) {
                                 all.push_back(workflow::InSettingTerms(w));
                               }
                               return all;
                             })
      .def_property_readonly("notes", [](const PyFit& f) { return f.step.notes; })
      .def_property_readonly("empirical",
                             [](const PyFit& f) -> py::object {
                               if (!f.step.empirical) return py::none();
                               return EmpiricalOf(*f.step.empirical);
                             })
      .def(
          "assessment",
          [](const PyFit& f, std::size_t index) -> const ident::ModelAssessment& {
            return f.step.comparison.models.at(index);
          },
          py::return_value_policy::reference_internal)
      .def_property_readonly("size", [](const PyFit& f) { return f.step.comparison.models.size(); })
      .def("plant", [](const PyFit& f, std::size_t index) {
        const ident::ModelAssessment& a = f.step.comparison.models.at(index);
        if (!a.fit.model) {
          throw InvalidInput(fmt::format("{} has no model (its fit failed)", a.structure.Code()));
        }
        const workflow::ModelEntry entry = workflow::EntryOf(a);
        return PyPlant{entry.model, entry.input};
      });
  m.def("_fit", &Fit, "recordings"_a, "validate"_a, "settings"_a);

  py::class_<design::PidGains>(m, "Gains", "The refined PID of Eq. (9)-(11)")
      .def(py::init(&MakeGains), py::kw_only(), "Kp"_a, "Ti"_a, "Td"_a, "b"_a = 1.0, "N"_a = 10.0,
           "umin"_a = py::none(), "umax"_a = py::none(), "Tt"_a = py::none(), "filter_order"_a = 0,
           "Tf"_a = py::none())
      .def_property_readonly("Kp", &design::PidGains::Kp)
      .def_property_readonly("Ti", &design::PidGains::Ti)
      .def_property_readonly("Td", &design::PidGains::Td)
      .def_property_readonly("b", &design::PidGains::b)
      .def_property_readonly("N", &design::PidGains::N)
      // An output limit that is not set is None (the library's -inf/+inf).
      .def_property_readonly("umin",
                             [](const design::PidGains& g) -> std::optional<double> {
                               if (!std::isfinite(g.umin())) return std::nullopt;
                               return g.umin();
                             })
      .def_property_readonly("umax",
                             [](const design::PidGains& g) -> std::optional<double> {
                               if (!std::isfinite(g.umax())) return std::nullopt;
                               return g.umax();
                             })
      .def_property_readonly("Tt", &design::PidGains::Tt)
      .def_property_readonly(
          "filter_order", [](const design::PidGains& g) { return g.filter().order; },
          "the measurement filter's order: 0 none, 1 or 2")
      .def_property_readonly(
          "Tf",
          [](const design::PidGains& g) -> std::optional<double> {
            if (g.filter().order == 0) return std::nullopt;
            return g.filter().Tf;
          },
          "the measurement filter's time constant [s] (None without a filter)")
      .def("__repr__",
           [](const design::PidGains& g) {
             const design::MeasurementFilter& f = g.filter();
             return fmt::format("Gains(Kp={}, Ti={}, Td={}, b={}, N={}{})",
                                workflow::FormatNumber(g.Kp()), workflow::FormatNumber(g.Ti()),
                                workflow::FormatNumber(g.Td()), workflow::FormatNumber(g.b()),
                                workflow::FormatNumber(g.N()),
                                f.order == 0 ? std::string()
                                             : fmt::format(", filter_order={}, Tf={}", f.order,
                                                           workflow::FormatNumber(f.Tf)));
           })
      // An absent limit (infinite) travels as None, which the constructor takes as absent.
      .def(py::pickle(
          [](const design::PidGains& g) {
            return py::make_tuple(g.Kp(), g.Ti(), g.Td(), g.b(), g.N(), Finite(g.umin()),
                                  Finite(g.umax()), g.Tt(), g.filter().order, g.filter().Tf);
          },
          [](const py::tuple& s) {
            return design::PidGains(s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>(),
                                    s[3].cast<double>(), s[4].cast<double>(),
                                    s[5].cast<std::optional<double>>(),
                                    s[6].cast<std::optional<double>>(), s[7].cast<double>())
                .WithFilter({s[8].cast<int>(), s[9].cast<double>()});
          }));

  py::class_<PyTune, TunePtr>(m, "_Tune")
      .def_readonly("gains_json", &PyTune::gains_json)
      .def_property_readonly("gains", [](const PyTune& t) { return *t.step.result.gains; })
      .def_property_readonly("ise", [](const PyTune& t) { return workflow::SetpointIse(t.step); })
      .def_property_readonly(
          "objective",
          [](const PyTune& t) { return workflow::ObjectiveName(t.step.tuning.objective); })
      .def_property_readonly("objective_value",
                             [](const PyTune& t) { return t.step.result.objective; })
      .def_property_readonly(
          "values",
          [](const PyTune& t) { return ValuesOf(t.step.result.per_model.front().values); })
      .def_property_readonly("Ms", [](const PyTune& t) { return t.step.result.Ms; })
      .def_property_readonly("Mt", [](const PyTune& t) { return Finite(t.step.result.Mt); })
      .def_property_readonly("Mks", [](const PyTune& t) { return Finite(t.step.result.Mks); })
      .def_property_readonly("tradeoff", [](const PyTune& t) { return TradeoffOf(t.step); })
      .def_property_readonly("Ts", [](const PyTune& t) { return t.step.tuning.closed_loop.Ts; })
      .def_property_readonly("warnings",
                             [](const PyTune& t) {
                               std::vector<std::string> all;
                               for (const std::string& w : t.step.warnings) {
                                 all.push_back(workflow::InSettingTerms(w));
                               }
                               return all;
                             })
      .def_property_readonly("baselines", [](const PyTune& t) { return BaselinesOf(t.step); });
  m.def("_tune_file", &TuneFile, "path"_a, "order"_a, "settings"_a);
  m.def("_tune_fit", &TuneFit, "fit"_a, "index"_a, "name"_a, "settings"_a);
  m.def("_tune_plant", &TunePlant, "plant"_a, "name"_a, "settings"_a);

  // The step's parts as the objects of bind_analysis.cpp, each kept alive by this handle
  // (reference_internal: their arrays view the step's vectors).
  constexpr auto kPart = py::return_value_policy::reference_internal;
  py::class_<PyAnalysis, std::shared_ptr<PyAnalysis>>(m, "_Analysis")
      .def_readonly("json", &PyAnalysis::json)
      .def_property_readonly(
          "loop", [](const PyAnalysis& a) -> const auto& { return a.step.loop; }, kPart)
      .def_property_readonly(
          "sampled_loop",
          [](const PyAnalysis& a) -> const analysis::LoopAnalysis* {
            return a.step.sampled ? &*a.step.sampled : nullptr;
          },
          kPart)
      .def_property_readonly(
          "plant", [](const PyAnalysis& a) -> const auto& { return a.step.ultimate; }, kPart)
      .def_property_readonly(
          "curves", [](const PyAnalysis& a) -> const auto& { return a.step.curves; }, kPart)
      .def_property_readonly(
          "sampled_curves",
          [](const PyAnalysis& a) -> const analysis::LoopCurves* {
            return a.step.sampled_curves ? &*a.step.sampled_curves : nullptr;
          },
          kPart)
      .def_property_readonly(
          "step_response",
          [](const PyAnalysis& a) -> const design::ClosedLoopResponse* {
            return a.step.closed ? &*a.step.closed : nullptr;
          },
          kPart)
      .def_property_readonly(
          "load_response",
          [](const PyAnalysis& a) -> const workflow::LoadResponse* {
            return a.step.load ? &*a.step.load : nullptr;
          },
          kPart)
      .def_property_readonly(
          "open_loop_response",
          [](const PyAnalysis& a) -> const design::ClosedLoopResponse* {
            return a.step.open ? &*a.step.open : nullptr;
          },
          kPart);
  m.def("_analyze", &Analyze, "plant"_a, "gains"_a, "tuned"_a, "options"_a);

  m.def(
      "_export",
      [](const py::object& gains, const std::string& source, const std::optional<PyPlant>& plant,
         const workflow::ExportOptions& options,
         bool json) { return ExportDocument(DocumentOf(gains, source), plant, options, json); },
      "gains"_a, "source"_a, "plant"_a, "options"_a, "json"_a);
  m.def(
      "_export_file",
      [](const std::string& path, const workflow::ExportOptions& options, bool json) {
        return ExportDocument(workflow::ParseGainsDocument(workflow::ReadFile(path), path),
                              std::nullopt, options, json);
      },
      "path"_a, "options"_a, "json"_a);
}

}  // namespace identune::python
