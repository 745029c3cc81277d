#include "render/analysis_printer.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "identune/design/input_compensator.h"
#include "text_format.h"

namespace identune::cli {

std::string FormatAnalysis(const AnalyzeStep& s) {
  std::string table;
  const auto out = std::back_inserter(table);
  const analysis::LoopAnalysis& a = s.loop;
  fmt::format_to(out, "plant: G(s) = {}\n", FormatTransferFunction(s.plant));
  if (!s.input.IsIdentity()) {
    fmt::format_to(out, "  input characteristic: v = dz(u - {}), dead zone {}\n",
                   FormatNumber(s.input.offset),
                   s.input.deadzone ? fmt::format("[{}, {}]", FormatNumber(s.input.deadzone->lower),
                                                  FormatNumber(s.input.deadzone->upper))
                                    : std::string("none"));
    fmt::format_to(out, "  note: {}\n", design::kLinearPartNote);
  }
  if (const auto& k = s.compensator) {
    fmt::format_to(out,
                   "  simulated with the dead-zone compensator: u0 {}, dead zone [{}, {}], band w "
                   "{}\n",
                   FormatNumber(k->u0), FormatNumber(k->lower), FormatNumber(k->upper),
                   FormatNumber(k->w));
  }
  fmt::format_to(out, "  ultimate gain Ku {}, w180 {} rad/s, Tu {}\n", FormatOrNone(s.ultimate.Ku),
                 FormatOrNone(s.ultimate.w180_rad_per_s), FormatOrNone(s.ultimate.Tu_s, " s"));
  if (s.gains) {
    fmt::format_to(out, "controller: Kp {} Ti {} s Td {} s b {} N {}\n",
                   FormatNumber(s.gains->Kp()), FormatNumber(s.gains->Ti()),
                   FormatNumber(s.gains->Td()), FormatNumber(s.gains->b()),
                   FormatNumber(s.gains->N()));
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
    return std::isfinite(w) ? FormatNumber(w) + " rad/s" : std::string("w -> inf");
  };
  fmt::format_to(out, "  Ms {} at {}, Mt {} at {}{}\n", FormatNumber(a.peaks.Ms),
                 at(a.peaks.Ms_frequency_rad_per_s), FormatNumber(a.peaks.Mt),
                 at(a.peaks.Mt_frequency_rad_per_s),
                 a.peaks.noise_to_control_peak
                     ? ", noise-to-control peak " + FormatNumber(*a.peaks.noise_to_control_peak)
                     : "");
  fmt::format_to(
      out,
      "  gain margin {} ({} dB) at {} rad/s; phase margin {} deg at {} rad/s; delay margin {}\n",
      FormatOrNone(a.margins.gain_margin), FormatOrNone(a.margins.gain_margin_db),
      FormatOrNone(a.margins.phase_crossover_rad_per_s), FormatOrNone(a.margins.phase_margin_deg),
      FormatOrNone(a.margins.gain_crossover_rad_per_s),
      FormatOrNone(a.margins.delay_margin_s, " s"));
  if (s.sampled) {
    const analysis::LoopAnalysis& d = *s.sampled;
    fmt::format_to(
        out,
        "sampled loop (Ts {} s, ZOH plant with fractional delay, controller without limits):\n",
        FormatNumber(s.Ts));
    fmt::format_to(
        out,
        "  Nyquist: {}; Ms {} at {} rad/s; gain margin {}; phase margin {} deg; delay margin {}\n",
        d.nyquist.stable ? "stable" : "UNSTABLE", FormatNumber(d.peaks.Ms),
        FormatNumber(d.peaks.Ms_frequency_rad_per_s), FormatOrNone(d.margins.gain_margin),
        FormatOrNone(d.margins.phase_margin_deg), FormatOrNone(d.margins.delay_margin_s, " s"));
  }
  auto print_step = [&](const char* name, const design::ClosedLoopResponse& r) {
    if (Diverges(r)) {
      fmt::format_to(out, "  {}: diverges (unstable): no step characteristics\n", name);
      return;
    }
    fmt::format_to(out, "  {}: ISE {}, IAE {}", name, FormatNumber(r.ise), FormatNumber(r.iae));
    if (r.step) {
      fmt::format_to(
          out, ", overshoot {} %, rise {}, settling {}", FormatNumber(r.step->overshoot_percent),
          FormatOrNone(r.step->rise_time_s, " s"), FormatOrNone(r.step->settling_time_s, " s"));
    }
    fmt::format_to(out, "\n");
  };
  fmt::format_to(
      out, "{}, Ts {} s, {} s:\n",
      s.reference.empty() ? std::string("unit step") : "reference profile " + s.reference,
      FormatNumber(s.Ts), FormatNumber(s.horizon_s));
  if (s.closed) print_step("with controller", *s.closed);
  if (s.open) print_step("without controller (r/K fed in)", *s.open);
  return table;
}

}  // namespace identune::cli
