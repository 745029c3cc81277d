#include "render/tuning_printer.h"

#include <fmt/format.h>

#include <iterator>

#include "identune/workflow/choices.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {

std::string FormatTuning(const workflow::TuneStep& step) {
  const design::TuningResult& r = step.result;
  const design::TuningOptions& t = step.tuning;
  const design::PidGains& g = *r.gains;
  const auto& ga = t.ga;
  std::string table;
  const auto out = std::back_inserter(table);
  fmt::format_to(out, "tuned refined PID (GA {} x {}, seed {}, {} evaluations, {:.2f} s{}):\n",
                 ga.population, ga.generations, ga.seed, r.ga.evaluations, step.seconds,
                 t.polish ? ", polished" : "");
  fmt::format_to(out, "  Kp {}  Ti {} s  Td {} s  b {}  N {}  (Ts {} s)\n",
                 workflow::FormatNumber(g.Kp()), workflow::FormatNumber(g.Ti()),
                 workflow::FormatNumber(g.Td()), workflow::FormatNumber(g.b()),
                 workflow::FormatNumber(g.N()), workflow::FormatNumber(t.closed_loop.Ts));
  const std::string& reference = step.settings.reference;
  fmt::format_to(out, "  ISE {} over {} s ({}), Ms {} ({} loop, limit {}{}), stable\n",
                 workflow::FormatNumber(r.objective),
                 workflow::FormatNumber(t.closed_loop.horizon_s),
                 reference == "step" ? "unit step" : reference, workflow::FormatNumber(r.Ms),
                 workflow::LoopName(t.ms_loop), workflow::FormatNumber(t.ms_limit),
                 r.ms_active ? ", active" : "");
  fmt::format_to(out, "  bounds: Kp (0, {}), Ti (0, {} s), Td (0, {} s), b (0, {})\n",
                 workflow::FormatNumber(r.bounds.kp_max), workflow::FormatNumber(r.bounds.ti_max),
                 workflow::FormatNumber(r.bounds.td_max), workflow::FormatNumber(r.bounds.b_max));
  if (!r.bounds.explanation.empty()) {
    fmt::format_to(out, "  bounds note: {}\n", r.bounds.explanation);
  }
  if (const auto& k = t.closed_loop.compensator) {
    fmt::format_to(out,
                   "  dead-zone compensator: u0 {}, dead zone [{}, {}], band w {} (limits on "
                   "the applied u, after it)\n",
                   workflow::FormatNumber(k->u0), workflow::FormatNumber(k->lower),
                   workflow::FormatNumber(k->upper), workflow::FormatNumber(k->w));
  }
  if (!r.note.empty()) fmt::format_to(out, "  note: {}\n", r.note);
  for (const auto& w : step.warnings) {
    fmt::format_to(out, "  warning: {}\n", workflow::InFlagTerms(w));
  }
  if (r.per_model.size() > 1) {
    fmt::format_to(out, "robust ({} over {} models):\n",
                   workflow::RobustObjectiveName(t.robust_objective), r.per_model.size());
    for (std::size_t m = 0; m < r.per_model.size(); ++m) {
      fmt::format_to(out, "  {:<20} ISE {:<12} Ms {}\n", step.names[m],
                     workflow::FormatFinite(r.per_model[m].ise, "inf"),
                     workflow::FormatNumber(r.per_model[m].Ms));
    }
  }
  fmt::format_to(out, "baselines on the {} model (same objective, same Ms):\n", step.names.front());
  fmt::format_to(out, "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}\n", "rule", "Kp", "Ti [s]",
                 "Td [s]", "b", "ISE", "Ms");
  auto row = [&](const std::string& label, const design::PidGains& p, double ise, double ms,
                 bool stable) {
    fmt::format_to(out, "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}{}\n", label,
                   workflow::FormatNumber(p.Kp()), workflow::FormatNumber(p.Ti()),
                   workflow::FormatNumber(p.Td()), workflow::FormatNumber(p.b()),
                   workflow::FormatFinite(ise, "inf"), workflow::FormatNumber(ms),
                   !stable ? "  unstable" : (ms > t.ms_limit ? "  > limit" : ""));
  };
  row("GA", g, r.per_model.front().ise, r.per_model.front().Ms, true);
  for (const workflow::BaselineRow& b : step.baselines) {
    if (b.gains) {
      row(b.label, *b.gains, b.performance.ise, b.performance.Ms, b.performance.stable);
    } else {
      fmt::format_to(out, "  {:<16} n/a: {}\n", b.label, b.note);
    }
  }
  return table;
}

}  // namespace identune::cli
