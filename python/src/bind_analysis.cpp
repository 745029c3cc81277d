// BindAnalysis (bindings.h): the results of identune.analyze as Python objects over the
// C++ structs themselves (analysis/loop_analysis.h, design/closed_loop.h): attributes named
// as analysis.json's keys, NumPy arrays for the series, None for what the file writes as
// null (a quantity that does not exist, or is not finite: the Ms of an unstable loop).
// Arrays are read-only views of the struct's vectors, kept alive by the object.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <vector>

#include "bindings.h"
#include "conversions.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/workflow/analyze.h"

namespace identune::python {

namespace py = pybind11;

namespace {

// A read-only NumPy view of the vector `member` of the object `self` holds.
template <typename Class>
auto ArrayOf(std::vector<double> Class::*member) {
  return [member](const py::object& self) { return View(self.cast<const Class&>().*member, self); };
}

template <typename Class>
auto FiniteOf(double Class::*member) {
  return [member](const Class& c) { return Finite(c.*member); };
}

void BindLoop(py::module_& m) {
  using analysis::GainCrossing;
  using analysis::LoopAnalysis;
  using analysis::PhaseCrossing;
  py::class_<GainCrossing>(m, "GainCrossing", "|L| = 1 at this frequency")
      .def_readonly("frequency_rad_per_s", &GainCrossing::frequency_rad_per_s)
      .def_readonly("phase_margin_deg", &GainCrossing::phase_margin_deg)
      .def_readonly("delay_margin_s", &GainCrossing::delay_margin_s);
  py::class_<PhaseCrossing>(m, "PhaseCrossing", "L real and negative at this frequency")
      .def_readonly("frequency_rad_per_s", &PhaseCrossing::frequency_rad_per_s)
      .def_readonly("gain_margin", &PhaseCrossing::gain_margin);
  py::class_<LoopAnalysis>(m, "LoopAnalysis",
                           "Nyquist stability, Ms/Mt and the margins of a loop (deadtime exact)")
      .def_property_readonly("stable", [](const LoopAnalysis& a) { return a.nyquist.stable; })
      .def_property_readonly("encirclements",
                             [](const LoopAnalysis& a) { return a.nyquist.encirclements; })
      .def_property_readonly("open_loop_rhp_poles",
                             [](const LoopAnalysis& a) { return a.nyquist.open_loop_rhp_poles; })
      .def_property_readonly("closed_loop_rhp_poles",
                             [](const LoopAnalysis& a) -> std::optional<int> {
                               if (a.nyquist.neutral) return std::nullopt;
                               return a.nyquist.closed_loop_rhp_poles;
                             })
      .def_property_readonly("neutral", [](const LoopAnalysis& a) { return a.nyquist.neutral; })
      .def_property_readonly("Ms", [](const LoopAnalysis& a) { return Finite(a.peaks.Ms); })
      .def_property_readonly(
          "Ms_frequency_rad_per_s",
          [](const LoopAnalysis& a) { return Finite(a.peaks.Ms_frequency_rad_per_s); })
      .def_property_readonly("Mt", [](const LoopAnalysis& a) { return Finite(a.peaks.Mt); })
      .def_property_readonly(
          "Mt_frequency_rad_per_s",
          [](const LoopAnalysis& a) { return Finite(a.peaks.Mt_frequency_rad_per_s); })
      .def_property_readonly("Mks", [](const LoopAnalysis& a) { return Finite(a.peaks.Mks); })
      .def_property_readonly(
          "Mks_frequency_rad_per_s",
          [](const LoopAnalysis& a) { return Finite(a.peaks.Mks_frequency_rad_per_s); })
      .def_property_readonly("gain_margin",
                             [](const LoopAnalysis& a) { return Finite(a.margins.gain_margin); })
      .def_property_readonly("gain_margin_db",
                             [](const LoopAnalysis& a) { return Finite(a.margins.gain_margin_db); })
      .def_property_readonly(
          "phase_crossover_rad_per_s",
          [](const LoopAnalysis& a) { return Finite(a.margins.phase_crossover_rad_per_s); })
      .def_property_readonly(
          "phase_margin_deg",
          [](const LoopAnalysis& a) { return Finite(a.margins.phase_margin_deg); })
      .def_property_readonly(
          "gain_crossover_rad_per_s",
          [](const LoopAnalysis& a) { return Finite(a.margins.gain_crossover_rad_per_s); })
      .def_property_readonly("delay_margin_s",
                             [](const LoopAnalysis& a) { return Finite(a.margins.delay_margin_s); })
      .def_property_readonly("gain_crossings",
                             [](const LoopAnalysis& a) { return a.margins.gain_crossings; })
      .def_property_readonly("phase_crossings",
                             [](const LoopAnalysis& a) { return a.margins.phase_crossings; });
}

void BindCurves(py::module_& m) {
  using analysis::LoopCurves;
  py::class_<LoopCurves>(m, "LoopCurves", "L(jw), |S| and |T| on a frequency grid")
      .def_property_readonly("frequency_rad_per_s", ArrayOf(&LoopCurves::frequency_rad_per_s))
      .def_property_readonly("nyquist_real", ArrayOf(&LoopCurves::nyquist_real))
      .def_property_readonly("nyquist_imag", ArrayOf(&LoopCurves::nyquist_imag))
      .def_property_readonly("loop_magnitude_db", ArrayOf(&LoopCurves::loop_magnitude_db))
      .def_property_readonly("loop_phase_deg", ArrayOf(&LoopCurves::loop_phase_deg))
      .def_property_readonly("sensitivity_db", ArrayOf(&LoopCurves::sensitivity_db))
      .def_property_readonly("complementary_sensitivity_db",
                             ArrayOf(&LoopCurves::complementary_sensitivity_db));
  using analysis::UltimateGain;
  py::class_<UltimateGain>(m, "UltimateGain", "The plant's ultimate gain and period")
      .def_property_readonly("Ku", [](const UltimateGain& u) { return Finite(u.Ku); })
      .def_property_readonly("Tu_s", [](const UltimateGain& u) { return Finite(u.Tu_s); })
      .def_property_readonly("w180_rad_per_s",
                             [](const UltimateGain& u) { return Finite(u.w180_rad_per_s); });
}

void BindResponse(py::module_& m) {
  using design::ClosedLoopResponse;
  // A response that overflows has no characteristics: diverges is True and the rest None,
  // as analysis.json has it.
  auto characteristic = [](auto get) {
    return [get](const ClosedLoopResponse& r) -> std::optional<double> {
      if (workflow::Diverges(r) || !r.step) return std::nullopt;
      return Finite(get(*r.step));
    };
  };
  py::class_<ClosedLoopResponse>(m, "StepResponse", "A simulated loop's response")
      .def_property_readonly("diverges",
                             [](const ClosedLoopResponse& r) { return workflow::Diverges(r); })
      .def_property_readonly("ise",
                             [](const ClosedLoopResponse& r) -> std::optional<double> {
                               if (workflow::Diverges(r)) return std::nullopt;
                               return r.ise;
                             })
      .def_property_readonly("iae",
                             [](const ClosedLoopResponse& r) -> std::optional<double> {
                               if (workflow::Diverges(r)) return std::nullopt;
                               return r.iae;
                             })
      .def_property_readonly("overshoot_percent", characteristic([](const analysis::StepInfo& s) {
                               return std::optional<double>(s.overshoot_percent);
                             }))
      .def_property_readonly(
          "rise_time_s", characteristic([](const analysis::StepInfo& s) { return s.rise_time_s; }))
      .def_property_readonly("settling_time_s", characteristic([](const analysis::StepInfo& s) {
                               return s.settling_time_s;
                             }))
      .def_property_readonly("time_s", ArrayOf(&ClosedLoopResponse::time))
      .def_property_readonly("r", ArrayOf(&ClosedLoopResponse::r))
      .def_property_readonly("y", ArrayOf(&ClosedLoopResponse::y))
      .def_property_readonly("u", ArrayOf(&ClosedLoopResponse::u))
      .def_property_readonly("e", ArrayOf(&ClosedLoopResponse::e));

  using workflow::LoadResponse;
  // Its numbers None where it diverges, as analysis.json's "load_response" has them.
  auto number = [](auto get) {
    return [get](const LoadResponse& l) -> std::optional<double> {
      if (workflow::Diverges(l.response)) return std::nullopt;
      return get(l);
    };
  };
  auto series = [](std::vector<double> ClosedLoopResponse::*member) {
    return [member](const py::object& self) {
      return View(self.cast<const LoadResponse&>().response.*member, self);
    };
  };
  py::class_<LoadResponse>(m, "LoadResponse",
                           "The loop's response to a unit step load at the plant input, r = 0")
      .def_property_readonly("diverges",
                             [](const LoadResponse& l) { return workflow::Diverges(l.response); })
      .def_property_readonly("ise", number([](const LoadResponse& l) { return l.response.ise; }))
      .def_property_readonly("iae", number([](const LoadResponse& l) { return l.response.iae; }))
      .def_property_readonly("ie", number([](const LoadResponse& l) { return l.ie; }))
      .def_property_readonly("peak_abs_y",
                             number([](const LoadResponse& l) { return l.peak_abs_y; }))
      .def_property_readonly("peak_time_s",
                             number([](const LoadResponse& l) { return l.peak_time_s; }))
      .def_property_readonly("time_s", series(&ClosedLoopResponse::time))
      .def_property_readonly("y", series(&ClosedLoopResponse::y))
      .def_property_readonly("u", series(&ClosedLoopResponse::u))
      .def_property_readonly("e", series(&ClosedLoopResponse::e));
}

}  // namespace

void BindAnalysis(py::module_& m) {
  BindLoop(m);
  BindCurves(m);
  BindResponse(m);
}

}  // namespace identune::python
