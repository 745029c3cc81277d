// BindSettings (bindings.h): the settings structs of the workflow's steps as Python classes,
// one attribute per keyword of identune.fit, tune, analyze and export_c. A new object holds
// the struct's defaults (the package's keyword defaults are read from them); a choice is
// set by its name and refused at once when it is not one (SettingError: "deadzone: 'x' is
// not one of auto, none, symmetric, asymmetric"); numbers are checked by the step before
// it runs (workflow::Check*), with the rules the CLI checks its flags by.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/tune.h"

namespace identune::python {

namespace py = pybind11;

namespace {

// The enum `text` names in `table`. @throws SettingError naming `field`.
template <typename E>
E ChoiceOf(const workflow::ChoiceTable<E>& table, const std::string& text, const char* field) {
  std::string why = workflow::ChoiceViolation(table, text);
  if (!why.empty()) throw workflow::SettingError(field, std::move(why));
  for (const auto& [name, value] : table) {
    if (name == text) return value;
  }
  return table.front().second;
}

// A property of `cls` that reads and writes the member `get(self)` returns a reference to.
template <typename Class, typename Access>
void Field(py::class_<Class>& cls, const char* name, Access access, const char* doc) {
  using T = std::decay_t<decltype(access(std::declval<Class&>()))>;
  cls.def_property(
      name, [access](Class& self) -> T { return access(self); },
      [access](Class& self, T value) { access(self) = std::move(value); }, doc);
}

// A choice of `table` as a property of names.
template <typename Class, typename E, typename Access>
void ChoiceField(py::class_<Class>& cls, const char* name, const workflow::ChoiceTable<E>& table,
                 Access access, const char* doc) {
  cls.def_property(
      name, [access, &table](Class& self) { return workflow::NameOf(table, access(self)); },
      [access, &table, name](Class& self, const std::string& text) {
        access(self) = ChoiceOf(table, text, name);
      },
      doc);
}

void BindFitSettings(py::module_& m) {
  using workflow::FitSettings;
  py::class_<FitSettings> c(m, "FitSettings", "The settings of identune.fit (FitSettings)");
  c.def(py::init<>());
  Field(
      c, "structures", [](FitSettings & s) -> auto& { return s.structures.structures; },
      "'auto' or MATLAB's process-model codes");
  Field(
      c, "orders", [](FitSettings & s) -> auto& { return s.structures.orders; },
      "the shorthand P{N}D for each N; replaces structures when given");
  ChoiceField(
      c, "deadzone", workflow::kDeadZoneChoices,
      [](FitSettings & s) -> auto& { return s.structures.deadzone; }, "input dead zone");
  Field(
      c, "validation_fraction", [](FitSettings & s) -> auto& { return s.validation_fraction; },
      "share of each record held out (its tail) for validation");
  Field(
      c, "max_delay_s", [](FitSettings & s) -> auto& { return s.max_delay_s; },
      "largest deadtime scanned [s] (None: 20 % of the record)");
  Field(
      c, "robust_loss", [](FitSettings & s) -> auto& { return s.robust_loss; },
      "none, huber:SCALE or cauchy:SCALE");
  ChoiceField(
      c, "initial", workflow::kInitialConditions,
      [](FitSettings & s) -> auto& { return s.initial; }, "initial condition");
  Field(
      c, "frf_segment", [](FitSettings & s) -> auto& { return s.frf_segment; },
      "Welch segment length of the empirical frequency response [samples]; 0: the rule");
}

void BindTuningSettings(py::module_& m) {
  using workflow::TuningSettings;
  py::class_<TuningSettings> c(m, "TuningSettings",
                               "The settings of identune.tune (TuningSettings)");
  c.def(py::init<>());
  Field(
      c, "ms_limit", [](TuningSettings & s) -> auto& { return s.tuning.ms_limit; },
      "largest allowed Ms (Eq. 17)");
  Field(
      c, "mt_limit", [](TuningSettings & s) -> auto& { return s.tuning.mt_limit; },
      "largest allowed Mt = max |T| (None: no limit)");
  Field(
      c, "mks_limit", [](TuningSettings & s) -> auto& { return s.tuning.mks_limit; },
      "largest allowed Mks = max |C S|, noise to control [u per unit of y] (None: no limit)");
  ChoiceField(
      c, "objective", workflow::kObjectives,
      [](TuningSettings & s) -> auto& { return s.tuning.objective; },
      "what the GA minimises: setpoint-ise (Eq. 14), setpoint-iae, load-iae, load-ise, load-ie");
  Field(
      c, "population", [](TuningSettings & s) -> auto& { return s.tuning.ga.population; },
      "GA population (Table 2)");
  Field(
      c, "generations", [](TuningSettings & s) -> auto& { return s.tuning.ga.generations; },
      "GA generations (Table 2)");
  Field(
      c, "crossover", [](TuningSettings & s) -> auto& { return s.tuning.ga.crossover; },
      "crossover probability per pair (Table 2)");
  Field(
      c, "mutation", [](TuningSettings & s) -> auto& { return s.tuning.ga.mutation; },
      "mutation probability per bit (Table 2)");
  Field(
      c, "selective_pressure",
      [](TuningSettings & s) -> auto& { return s.tuning.ga.selective_pressure; },
      "linear-ranking selective pressure (Table 2)");
  Field(
      c, "seed", [](TuningSettings & s) -> auto& { return s.tuning.ga.seed; }, "GA seed");
  Field(
      c, "threads", [](TuningSettings & s) -> auto& { return s.tuning.ga.threads; },
      "worker threads (0: all cores)");
  // None: the recording's Ts (a fit's model), else the default.
  c.def_property(
      "Ts",
      [](const TuningSettings& s) -> std::optional<double> {
        if (!s.Ts_given) return std::nullopt;
        return s.tuning.closed_loop.Ts;
      },
      [](TuningSettings& s, std::optional<double> Ts) {
        s.Ts_given = Ts.has_value();
        s.tuning.closed_loop.Ts = Ts.value_or(TuningSettings{}.tuning.closed_loop.Ts);
      },
      "controller sample time [s] (None: the recording's, else the default)");
  Field(
      c, "horizon_s", [](TuningSettings & s) -> auto& { return s.tuning.closed_loop.horizon_s; },
      "simulated time [s] of the objective");
  Field(
      c, "reference", [](TuningSettings & s) -> auto& { return s.reference; },
      "'step' or a recording (time, r) at Ts");
  // A number (fixed) or "tune" (TuningOptions::tune_N), as --N reads it.
  c.def_property(
      "N",
      [](const TuningSettings& s) -> py::object {
        if (s.tuning.tune_N) return py::str(workflow::kTuneN);
        return py::float_(s.tuning.N);
      },
      [](TuningSettings& s, const py::object& value) {
        if (py::isinstance<py::str>(value)) {
          const std::string text = value.cast<std::string>();
          if (text != workflow::kTuneN) {
            throw workflow::SettingError("N", "'" + text + "' is neither a number nor 'tune'");
          }
          s.tuning.tune_N = true;
          return;
        }
        s.tuning.N = value.cast<double>();
        s.tuning.tune_N = false;
      },
      "derivative filter: a number, fixed, or 'tune' (tuned with the gains in (2, 100), with "
      "filter_order 0)");
  Field(
      c, "b_max", [](TuningSettings & s) -> auto& { return s.tuning.b_max; }, "upper bound of b");
  Field(
      c, "kp_max", [](TuningSettings & s) -> auto& { return s.tuning.kp_max; },
      "upper bound of Kp (None: Ku)");
  Field(
      c, "ti_max", [](TuningSettings & s) -> auto& { return s.tuning.ti_max; },
      "upper bound of Ti [s] (None: Tu)");
  Field(
      c, "td_max", [](TuningSettings & s) -> auto& { return s.tuning.td_max; },
      "upper bound of Td [s] (None: Tu)");
  Field(
      c, "filter_order", [](TuningSettings & s) -> auto& { return s.tuning.filter_order; },
      "measurement filter: 0 none, 1 or 2 (N then no longer acts)");
  Field(
      c, "Tf", [](TuningSettings & s) -> auto& { return s.tuning.Tf; },
      "the filter's time constant [s], fixed (None: tuned in (Ts, tf_max))");
  Field(
      c, "tf_max", [](TuningSettings & s) -> auto& { return s.tuning.tf_max; },
      "upper bound of the tuned Tf [s] (None: Td's upper bound)");
  ChoiceField(
      c, "ms_loop", workflow::kLoops, [](TuningSettings & s) -> auto& { return s.tuning.ms_loop; },
      "the loop whose Ms is constrained");
  Field(
      c, "robust", [](TuningSettings & s) -> auto& { return s.robust; },
      "tune for every model of the fit at once");
  Field(
      c, "robust_samples", [](TuningSettings & s) -> auto& { return s.robust_samples; },
      "with robust: parameter draws per model");
  ChoiceField(
      c, "robust_objective", workflow::kRobustObjectives,
      [](TuningSettings & s) -> auto& { return s.tuning.robust_objective; },
      "with robust: worst-case or mean of the objective");
  c.def_property(
      "polish", [](const TuningSettings& s) { return !s.no_polish; },
      [](TuningSettings& s, bool polish) { s.no_polish = !polish; },
      "the local polish after the GA");
  Field(
      c, "compare_paper", [](TuningSettings & s) -> auto& { return s.compare_paper; },
      "add the paper's Table 3 gains to the baselines");
  ChoiceField(
      c, "tradeoff", workflow::kTradeoffs, [](TuningSettings & s) -> auto& { return s.tradeoff; },
      "after the tuning, the front of the best objective against the Ms or Mks limit (none)");
  Field(
      c, "tradeoff_points", [](TuningSettings & s) -> auto& { return s.tradeoff_points; },
      "tunings on the trade-off front");
}

void BindAnalyzeOptions(py::module_& m) {
  using workflow::AnalyzeOptions;
  py::class_<AnalyzeOptions> c(m, "AnalyzeOptions",
                               "The settings of identune.analyze (AnalyzeOptions)");
  c.def(py::init<>());
  Field(
      c, "Ts", [](AnalyzeOptions & o) -> auto& { return o.Ts; }, "sample time [s]");
  Field(
      c, "horizon_s", [](AnalyzeOptions & o) -> auto& { return o.horizon_s; },
      "simulated time [s]");
  Field(
      c, "reference", [](AnalyzeOptions & o) -> auto& { return o.reference; },
      "reference profile ('': a unit step)");
  Field(
      c, "noise_sd", [](AnalyzeOptions & o) -> auto& { return o.noise_sd; },
      "measurement noise on y");
  Field(
      c, "seed", [](AnalyzeOptions & o) -> auto& { return o.seed; }, "seed of the noise");
  Field(
      c, "load_disturbance", [](AnalyzeOptions & o) -> auto& { return o.load_disturbance; },
      "step added to the plant input");
  Field(
      c, "load_disturbance_time_s",
      [](AnalyzeOptions & o) -> auto& { return o.load_disturbance_time_s; },
      "when the load disturbance starts [s]");
  Field(
      c, "sampled", [](AnalyzeOptions & o) -> auto& { return o.sampled; },
      "also the sampled loop at Ts");
}

void BindExportOptions(py::module_& m) {
  using workflow::ExportOptions;
  py::class_<ExportOptions> c(m, "ExportOptions",
                              "The settings of identune.export_c (ExportOptions)");
  c.def(py::init<>());
  Field(
      c, "Ts", [](ExportOptions & o) -> auto& { return o.Ts; },
      "sample time [s] (None: the gains')");
  ChoiceField(
      c, "real_type", workflow::kRealTypes, [](ExportOptions & o) -> auto& { return o.real_type; },
      "the firmware's real type");
  Field(
      c, "prefix", [](ExportOptions & o) -> auto& { return o.prefix; }, "identifier prefix");
  Field(
      c, "umin", [](ExportOptions & o) -> auto& { return o.umin; }, "lower output limit");
  Field(
      c, "umax", [](ExportOptions & o) -> auto& { return o.umax; }, "upper output limit");
  Field(
      c, "Tt", [](ExportOptions & o) -> auto& { return o.Tt; },
      "anti-windup tracking time [s] (None: sqrt(Ti Td))");
}

}  // namespace

void BindSettings(py::module_& m) {
  BindFitSettings(m);
  BindTuningSettings(m);
  BindAnalyzeOptions(m);
  BindExportOptions(m);
}

}  // namespace identune::python
