#include "render/analysis_printer.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "identune/design/input_compensator.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {

std::string FormatAnalysis(const workflow::AnalyzeStep& s) {
  std::string table;
  const auto out = std::back_inserter(table);
  const analysis::LoopAnalysis& a = s.loop;
  fmt::format_to(out, "plant: G(s) = {}\n", workflow::FormatTransferFunction(s.plant));
  if (!s.input.IsIdentity()) {
    fmt::format_to(out, "  input characteristic: v = dz(u - {}), dead zone {}\n",
                   workflow::FormatNumber(s.input.offset),
                   s.input.deadzone
                       ? fmt::format("[{}, {}]", workflow::FormatNumber(s.input.deadzone->lower),
                                     workflow::FormatNumber(s.input.deadzone->upper))
                       : std::string("none"));
    fmt::format_to(out, "  note: {}\n", design::kLinearPartNote);
  }
  if (const auto& k = s.compensator) {
    fmt::format_to(out,
                   "  simulated with the dead-zone compensator: u0 {}, dead zone [{}, {}], band w "
                   "{}\n",
                   workflow::FormatNumber(k->u0), workflow::FormatNumber(k->lower),
                   workflow::FormatNumber(k->upper), workflow::FormatNumber(k->w));
  }
  fmt::format_to(out, "  ultimate gain Ku {}, w180 {} rad/s, Tu {}\n",
                 workflow::FormatOrNone(s.ultimate.Ku),
                 workflow::FormatOrNone(s.ultimate.w180_rad_per_s),
                 workflow::FormatOrNone(s.ultimate.Tu_s, " s"));
  if (s.gains) {
    const design::MeasurementFilter& f = s.gains->filter();
    fmt::format_to(out, "controller: Kp {} Ti {} s Td {} s b {} {}\n",
                   workflow::FormatNumber(s.gains->Kp()), workflow::FormatNumber(s.gains->Ti()),
                   workflow::FormatNumber(s.gains->Td()), workflow::FormatNumber(s.gains->b()),
                   f.order == 0 ? "N " + workflow::FormatNumber(s.gains->N())
                                : fmt::format("measurement filter of order {}, Tf {} s", f.order,
                                              workflow::FormatNumber(f.Tf)));
  }
  fmt::format_to(out, "loop ({}), deadtime exact:\n", s.gains ? "C G" : "G alone");
  if (a.nyquist.neutral) {
    fmt::format_to(out,
                   "  Nyquist: UNSTABLE: a neutral delay system (biproper loop with deadtime and "
                   "|L(inf)| >= 1): infinitely many closed-loop poles at or right of the "
                   "imaginary axis, which no margin removes; lower the high-frequency gain (a "
                   "derivative filter, a smaller Kp)\n");
  } else {
    fmt::format_to(out,
                   "  Nyquist: {} ({} clockwise encirclements of -1, {} open-loop RHP poles, {} "
                   "closed-loop RHP poles)\n",
                   a.nyquist.stable ? "stable" : "UNSTABLE", a.nyquist.encirclements,
                   a.nyquist.open_loop_rhp_poles, a.nyquist.closed_loop_rhp_poles);
  }
  const auto at = [](double w) {
    return std::isfinite(w) ? workflow::FormatNumber(w) + " rad/s" : std::string("w -> inf");
  };
  // Mks = max |C S|, noise to control: with a controller only.
  const auto mks = [&at](const analysis::Peaks& p) {
    return p.Mks ? fmt::format(", Mks {} at {}", workflow::FormatNumber(*p.Mks),
                               at(p.Mks_frequency_rad_per_s.value_or(0.0)))
                 : std::string();
  };
  fmt::format_to(out, "  Ms {} at {}, Mt {} at {}{}\n", workflow::FormatNumber(a.peaks.Ms),
                 at(a.peaks.Ms_frequency_rad_per_s), workflow::FormatNumber(a.peaks.Mt),
                 at(a.peaks.Mt_frequency_rad_per_s), mks(a.peaks));
  fmt::format_to(
      out,
      "  gain margin {} ({} dB) at {} rad/s; phase margin {} deg at {} rad/s; delay margin {}\n",
      workflow::FormatOrNone(a.margins.gain_margin),
      workflow::FormatOrNone(a.margins.gain_margin_db),
      workflow::FormatOrNone(a.margins.phase_crossover_rad_per_s),
      workflow::FormatOrNone(a.margins.phase_margin_deg),
      workflow::FormatOrNone(a.margins.gain_crossover_rad_per_s),
      workflow::FormatOrNone(a.margins.delay_margin_s, " s"));
  if (s.sampled) {
    const analysis::LoopAnalysis& d = *s.sampled;
    fmt::format_to(
        out,
        "sampled loop (Ts {} s, ZOH plant with fractional delay, controller without limits):\n",
        workflow::FormatNumber(s.Ts));
    fmt::format_to(
        out,
        "  Nyquist: {}; Ms {} at {}, Mt {} at {}{}; gain margin {}; phase margin {} deg; delay "
        "margin {}\n",
        d.nyquist.stable ? "stable" : "UNSTABLE", workflow::FormatNumber(d.peaks.Ms),
        at(d.peaks.Ms_frequency_rad_per_s), workflow::FormatNumber(d.peaks.Mt),
        at(d.peaks.Mt_frequency_rad_per_s), mks(d.peaks),
        workflow::FormatOrNone(d.margins.gain_margin),
        workflow::FormatOrNone(d.margins.phase_margin_deg),
        workflow::FormatOrNone(d.margins.delay_margin_s, " s"));
  }
  auto print_step = [&](const char* name, const design::ClosedLoopResponse& r) {
    if (workflow::Diverges(r)) {
      fmt::format_to(out, "  {}: diverges (unstable): no step characteristics\n", name);
      return;
    }
    fmt::format_to(out, "  {}: ISE {}, IAE {}", name, workflow::FormatNumber(r.ise),
                   workflow::FormatNumber(r.iae));
    if (r.step) {
      fmt::format_to(out, ", overshoot {} %, rise {}, settling {}",
                     workflow::FormatNumber(r.step->overshoot_percent),
                     workflow::FormatOrNone(r.step->rise_time_s, " s"),
                     workflow::FormatOrNone(r.step->settling_time_s, " s"));
    }
    fmt::format_to(out, "\n");
  };
  fmt::format_to(
      out, "{}, Ts {} s, {} s:\n",
      s.reference.empty() ? std::string("unit step") : "reference profile " + s.reference,
      workflow::FormatNumber(s.Ts), workflow::FormatNumber(s.horizon_s));
  if (s.closed) print_step("with controller", *s.closed);
  if (s.open) print_step("without controller (r/K fed in)", *s.open);
  if (s.load) {
    const workflow::LoadResponse& l = *s.load;
    if (workflow::Diverges(l.response)) {
      fmt::format_to(out, "  load step at the plant input: diverges (unstable)\n");
    } else {
      // IE -> -Ti/Kp over a long horizon with integral action.
      const double limit = -s.gains->Ti() / s.gains->Kp();
      fmt::format_to(
          out,
          "  load step at the plant input (1 from t = 0, r = 0): ISE {}, IAE {}, IE {}{}, "
          "peak |y| {} at {} s\n",
          workflow::FormatNumber(l.response.ise), workflow::FormatNumber(l.response.iae),
          workflow::FormatNumber(l.ie),
          std::isfinite(limit) ? " (-Ti/Kp " + workflow::FormatNumber(limit) + ")" : "",
          workflow::FormatNumber(l.peak_abs_y), workflow::FormatNumber(l.peak_time_s));
    }
  }
  return table;
}

}  // namespace identune::cli
