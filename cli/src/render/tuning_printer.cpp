#include "render/tuning_printer.h"

#include <fmt/format.h>

#include <iterator>
#include <optional>
#include <string>

#include "identune/workflow/choices.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

// Whether the tuning used any option beyond the paper's (an objective, a filter, an Mt or
// Mks limit, a trade-off): only then are the lines about them printed, so that the paper's
// tuning prints as it always has.
bool BeyondThePaper(const workflow::TuneStep& step) {
  const design::TuningOptions& t = step.tuning;
  return t.objective != design::TuningObjective::kSetpointIse || t.filter_order != 0 || t.tune_N ||
         t.mt_limit || t.mks_limit || step.settings.tradeoff != workflow::TradeoffChoice::kNone;
}

// What the objective's value is of: "over 2 s (unit step)", "over 2 s (unit load step at the
// plant input)", "= Ti/Kp".
std::string ObjectiveOf(const workflow::TuneStep& step) {
  const design::TuningObjective o = step.tuning.objective;
  if (o == design::TuningObjective::kLoadIe) return "= Ti/Kp";
  const std::string& reference = step.settings.reference;
  return fmt::format("over {} s ({})", workflow::FormatNumber(step.tuning.closed_loop.horizon_s),
                     design::IsLoadObjective(o) ? "unit load step at the plant input"
                     : reference == "step"      ? "unit step"
                                                : reference);
}

// "limit 10, active", "no limit".
std::string LimitText(const std::optional<double>& limit, bool active) {
  if (!limit) return "no limit";
  return fmt::format("limit {}{}", workflow::FormatNumber(*limit), active ? ", active" : "");
}

void FormatTradeoff(const workflow::TuneStep& step, std::back_insert_iterator<std::string> out) {
  const design::TradeoffFront& front = *step.tradeoff;
  const bool ms = front.limit == design::TradeoffLimit::kMs;
  const std::string objective = workflow::ObjectiveLabel(step.tuning.objective);
  const bool below = !ms && !step.tuning.mks_limit;  // up to the tuned Mks (SweepFront)
  fmt::format_to(out, "trade-off front ({} limit, {} points {} {}):\n", ms ? "Ms" : "Mks",
                 front.points.size(), below ? "up to the tuned Mks" : "around",
                 workflow::FormatNumber(step.tradeoff_center));
  fmt::format_to(out, "  {:>10} {:>12} {:>7} {:>10}  {}\n", ms ? "Ms limit" : "Mks limit",
                 objective, "Ms", "Mks", "feasible");
  for (const design::TradeoffPoint& p : front.points) {
    if (!p.feasible) {
      fmt::format_to(out, "  {:>10} {:>12} {:>7} {:>10}  no\n", workflow::FormatNumber(p.limit),
                     "-", "-", "-");
      continue;
    }
    fmt::format_to(out, "  {:>10} {:>12} {:>7} {:>10}  yes\n", workflow::FormatNumber(p.limit),
                   workflow::FormatFinite(p.objective, "inf"), workflow::FormatNumber(p.Ms),
                   p.Mks ? workflow::FormatNumber(*p.Mks) : std::string("-"));
  }
}

}  // namespace

std::string FilterText(const design::PidGains& g, bool tuned_N) {
  const design::MeasurementFilter& f = g.filter();
  if (f.order == 0) return "N " + workflow::FormatNumber(g.N()) + (tuned_N ? " (tuned)" : "");
  return fmt::format("filter order {}, Tf {} s", f.order, workflow::FormatNumber(f.Tf));
}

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
  const design::MeasurementFilter& filter = g.filter();
  fmt::format_to(out, "  Kp {}  Ti {} s  Td {} s  b {}  {}  (Ts {} s)\n",
                 workflow::FormatNumber(g.Kp()), workflow::FormatNumber(g.Ti()),
                 workflow::FormatNumber(g.Td()), workflow::FormatNumber(g.b()),
                 FilterText(g, t.tune_N), workflow::FormatNumber(t.closed_loop.Ts));
  const std::string objective = workflow::ObjectiveLabel(t.objective);
  fmt::format_to(out, "  {} {} {}, Ms {} ({} loop, limit {}{}), stable\n", objective,
                 workflow::FormatNumber(r.objective), ObjectiveOf(step),
                 workflow::FormatNumber(r.Ms), workflow::LoopName(t.ms_loop),
                 workflow::FormatNumber(t.ms_limit), r.ms_active ? ", active" : "");
  const bool beyond = BeyondThePaper(step);
  if (beyond) {
    const design::ObjectiveValues& v = r.per_model.front().values;
    fmt::format_to(
        out,
        "  every objective ({} model): setpoint-ise {}, setpoint-iae {}, load-iae {}, "
        "load-ise {}, load-ie {}\n",
        step.names.front(), workflow::FormatFinite(v.setpoint_ise, "inf"),
        workflow::FormatFinite(v.setpoint_iae, "inf"), workflow::FormatFinite(v.load_iae, "inf"),
        workflow::FormatFinite(v.load_ise, "inf"), workflow::FormatFinite(v.load_ie, "inf"));
  }
  if (t.mt_limit || t.mks_limit || filter.order != 0 || t.tune_N) {
    fmt::format_to(out, "  Mt {} ({}), Mks {} ({})\n", workflow::FormatNumber(r.Mt),
                   LimitText(t.mt_limit, r.mt_active),
                   r.Mks ? workflow::FormatNumber(*r.Mks) : std::string("none"),
                   LimitText(t.mks_limit, r.mks_active));
  }
  fmt::format_to(out, "  bounds: Kp (0, {}), Ti (0, {} s), Td (0, {} s), b (0, {}){}\n",
                 workflow::FormatNumber(r.bounds.kp_max), workflow::FormatNumber(r.bounds.ti_max),
                 workflow::FormatNumber(r.bounds.td_max), workflow::FormatNumber(r.bounds.b_max),
                 r.bounds.tf_max > 0.0
                     ? fmt::format(", Tf ({} s, {} s)", workflow::FormatNumber(r.bounds.tf_min),
                                   workflow::FormatNumber(r.bounds.tf_max))
                 : r.bounds.n_max > 0.0
                     ? fmt::format(", N ({}, {})", workflow::FormatNumber(r.bounds.n_min),
                                   workflow::FormatNumber(r.bounds.n_max))
                     : std::string());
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
      fmt::format_to(out, "  {:<20} {} {:<12} Ms {}\n", step.names[m], objective,
                     workflow::FormatFinite(r.per_model[m].values.Of(t.objective), "inf"),
                     workflow::FormatNumber(r.per_model[m].Ms));
    }
  }
  fmt::format_to(out, "baselines on the {} model (same objective, same Ms):\n", step.names.front());
  fmt::format_to(out, "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}\n", "rule", "Kp", "Ti [s]",
                 "Td [s]", "b", objective, "Ms");
  auto row = [&](const std::string& label, const design::PidGains& p,
                 const design::LoopPerformance& performance, bool stable) {
    const double ms = performance.Ms;
    fmt::format_to(out, "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}{}\n", label,
                   workflow::FormatNumber(p.Kp()), workflow::FormatNumber(p.Ti()),
                   workflow::FormatNumber(p.Td()), workflow::FormatNumber(p.b()),
                   workflow::FormatFinite(performance.values.Of(t.objective), "inf"),
                   workflow::FormatNumber(ms),
                   !stable ? "  unstable" : (ms > t.ms_limit ? "  > limit" : ""));
  };
  row("GA", g, r.per_model.front(), true);
  for (const workflow::BaselineRow& b : step.baselines) {
    if (b.gains) {
      row(b.label, *b.gains, b.performance, b.performance.stable);
    } else {
      fmt::format_to(out, "  {:<16} n/a: {}\n", b.label, b.note);
    }
  }
  if (step.tradeoff) FormatTradeoff(step, out);
  return table;
}

}  // namespace identune::cli
