// identune tune: the paper's GA for the refined PID under an Ms limit (design/pid_tuner.h),
// with the classical rules as baselines and, with --robust, one controller for several
// models. Writes gains.json (the file `analyze --pid` and `export` read).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tuning_rules.h"
#include "identune/ident/model_draws.h"
#include "json_util.h"
#include "model_file.h"
#include "progress_bar.h"
#include "reference_profile.h"
#include "steps.h"
#include "text_format.h"

namespace identune::cli {
namespace {

using nlohmann::json;

// The fitted parameters of a models.json entry as ident draws them: with the file's
// covariance when it has one, else each parameter independently from its stddev.
ident::FittedParameters Fitted(const ModelEntry& e, const std::string& file,
                               std::vector<std::string>* warnings) {
  ident::FittedParameters fitted;
  fitted.order = e.order;
  if (e.covariance.empty()) {
    warnings->push_back(fmt::format(
        "{}: order {} has no covariance (a models.json from an older identune, or a fit whose "
        "covariance could not be computed): its draws take each parameter independently from "
        "its standard deviation",
        file, e.order));
    for (const auto& [name, value] : e.parameters) {
      const auto s = e.stddev.find(name);
      fitted.parameters.push_back(
          {name, value, s == e.stddev.end() ? std::nullopt : std::optional<double>(s->second)});
    }
    return fitted;
  }
  for (const std::string& name : e.covariance_names) {
    const auto p = e.parameters.find(name);
    if (p == e.parameters.end()) {
      throw InvalidInput(fmt::format("{}: order {}: the covariance names {}, which has no value",
                                     file, e.order, name));
    }
    fitted.parameters.push_back({name, p->second, std::nullopt});
  }
  fitted.covariance = e.covariance;
  return fitted;
}

std::vector<analysis::TransferFunction> Models(const TuneOptions& o, std::vector<std::string>* names,
                                               std::vector<std::string>* warnings) {
  if (!o.robust) {
    names->push_back(o.order ? fmt::format("order {}", *o.order) : "nominal");
    return {ReadModelFile(o.model, o.order)};
  }
  std::vector<ModelEntry> entries = ReadModelSet(o.model);
  // The nominal model first: the requested or selected order sets the bounds.
  const analysis::TransferFunction nominal = ReadModelFile(o.model, o.order);
  std::stable_partition(entries.begin(), entries.end(),
                        [&](const ModelEntry& e) { return e.order == nominal.order(); });
  std::vector<analysis::TransferFunction> models;
  for (const ModelEntry& e : entries) {
    models.push_back(e.model);
    names->push_back(fmt::format("order {}", e.order));
  }
  analysis::Random random(o.tuning.ga.seed);
  for (const ModelEntry& e : entries) {
    if (o.robust_samples > 0 && e.parameters.empty()) {
      throw InvalidInput(fmt::format(
          "{}: --robust-samples needs fitted parameters with standard deviations (a models.json "
          "from identune fit)",
          o.model));
    }
    if (o.robust_samples == 0) continue;
    ident::ModelDraws draws;
    try {
      draws = ident::DrawModels(Fitted(e, o.model, warnings), o.robust_samples, random);
    } catch (const InvalidInput& error) {
      throw InvalidInput(fmt::format("{}: order {}: {}", o.model, e.order, error.what()));
    }
    for (std::size_t s = 0; s < draws.models.size(); ++s) {
      models.push_back(draws.models[s].ToTransferFunction());
      names->push_back(fmt::format("order {} draw {}", e.order, s + 1));
    }
  }
  return models;
}

// The fit % that models.json records for the nominal model's order, if any.
std::optional<double> NominalFit(const std::string& path, const analysis::TransferFunction& g) {
  for (const ModelEntry& e : ReadModelSet(path)) {
    if (e.order == g.order() && e.model.den() == g.den() && e.model.num() == g.num()) {
      return e.fit_percent;
    }
  }
  return std::nullopt;
}

json GainsJson(const design::PidGains& g) {
  return {{"Kp", g.Kp()}, {"Ti", g.Ti()}, {"Td", g.Td()}, {"b", g.b()}};
}

struct BaselineRow {
  std::string key, label;
  std::optional<design::PidGains> gains;
  std::string note;
  design::LoopPerformance performance;
};

std::vector<BaselineRow> Baselines(const analysis::TransferFunction& plant,
                                   const design::TuningResult& r, const TuneOptions& o) {
  const double N = o.tuning.N;
  std::vector<BaselineRow> rows;
  rows.push_back({"ziegler_nichols", "Ziegler-Nichols", std::nullopt, "", {}});
  const design::RuleResult zn = design::ZieglerNichols(r.bounds.Ku, r.bounds.Tu_s, N);
  rows.back().gains = zn.gains;
  rows.back().note = zn.note;
  try {
    const design::Fopdt f = design::ApproximateFopdt(plant);
    for (const auto& [key, label, rule] : {std::tuple{"amigo", "AMIGO", design::Amigo(f, N)},
                                           std::tuple{"simc", "SIMC (PI)", design::Simc(f, N)}}) {
      rows.push_back({key, label, rule.gains, rule.note, {}});
    }
  } catch (const InvalidInput& e) {
    rows.push_back({"amigo", "AMIGO", std::nullopt, e.what(), {}});
    rows.push_back({"simc", "SIMC (PI)", std::nullopt, e.what(), {}});
  }
  if (o.compare_paper) {
    rows.push_back({"paper_table3",
                    "paper Table 3",
                    design::PidGains(1.5396, 0.5203, 0.01808, 1.6685, N),
                    "Hsieh & Chang (2014), Table 3",
                    {}});
  }
  for (BaselineRow& row : rows) {
    if (row.gains) row.performance = design::EvaluateController(plant, *row.gains, o.tuning);
  }
  return rows;
}

std::string Fmt(double v) { return std::isfinite(v) ? FormatNumber(v) : std::string("inf"); }

}  // namespace

TuneStep Tune(TuneOptions o) {
  TuneStep step;
  o.tuning.polish = !o.no_polish;
  if (!o.Ts_given) {
    // A controller runs at the rate the plant was recorded at, unless told otherwise.
    if (const auto Ts = RecordedSampleTime(o.model)) o.tuning.Ts = *Ts;
  }
  o.tuning.ms_loop = o.ms_loop == "sampled" ? design::LoopScreen::Loop::kSampled
                                            : design::LoopScreen::Loop::kContinuous;
  o.tuning.objective = o.robust_objective == "mean" ? design::RobustObjective::kMean
                                                    : design::RobustObjective::kWorstCase;
  if (o.reference != "step") {
    o.tuning.reference = ReadReferenceProfile(o.reference, o.tuning.Ts);
    o.tuning.horizon_s = static_cast<double>(o.tuning.reference.size()) * o.tuning.Ts;
  }
  ThrowIfInvalid(o.tuning);
  std::vector<std::string> names;
  std::vector<std::string> warnings;
  const std::vector<analysis::TransferFunction> models = Models(o, &names, &warnings);

  const auto start = std::chrono::steady_clock::now();
  design::TuningResult r;
  {
    ProgressBar bar("tune", o.progress ? o.tuning.ga.generations : -1);
    r = design::TunePid(models, o.tuning, [&](int generation, double best) {
      bar.Update(generation, std::isfinite(best) ? "best ISE " + FormatNumber(best)
                                                 : std::string("no feasible candidate yet"));
    });
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  step.Ts = o.tuning.Ts;
  if (!r.feasible) {
    step.message = r.message;
    return step;
  }
  step.feasible = true;
  const design::PidGains& g = *r.gains;
  const std::vector<BaselineRow> baselines = Baselines(models.front(), r, o);

  json active = json::array();
  for (const auto& a : r.active_bounds) {
    const std::string option = a.parameter == "Kp"   ? "--kp-max"
                               : a.parameter == "Ti" ? "--ti-max"
                               : a.parameter == "Td" ? "--td-max"
                                                     : "--b-max";
    active.push_back(
        {{"parameter", a.parameter}, {"side", a.upper ? "upper" : "lower"}, {"bound", a.bound}});
    warnings.push_back(
        a.upper ? fmt::format("{} sits on its upper bound {}: the optimum may lie beyond it "
                              "(widen {})",
                              a.parameter, FormatNumber(a.bound), option)
                : fmt::format("{} sits on its lower bound 0", a.parameter));
  }
  json history = json::array();
  for (const double h : r.ga.history) history.push_back(FiniteOrNull(h));
  json per_model = json::array();
  for (std::size_t m = 0; m < r.per_model.size(); ++m) {
    per_model.push_back({{"model", names[m]},
                         {"ise", FiniteOrNull(r.per_model[m].ise)},
                         {"Ms", r.per_model[m].Ms},
                         {"stable", r.per_model[m].stable},
                         {"num", models[m].num()},
                         {"den", models[m].den()},
                         {"delay_s", models[m].delay_s()}});
  }
  json baseline_json = json::object();
  for (const BaselineRow& row : baselines) {
    if (!row.gains) {
      baseline_json[row.key] = {{"note", row.note}};
      continue;
    }
    json b = GainsJson(*row.gains);
    b["ise"] = FiniteOrNull(row.performance.ise);
    b["Ms"] = row.performance.Ms;
    b["stable"] = row.performance.stable;
    b["note"] = row.note;
    baseline_json[row.key] = b;
  }
  const auto& ga = o.tuning.ga;
  json root = GainsJson(g);
  root["N"] = g.N();
  root["Ts"] = o.tuning.Ts;
  root["identune"] = IDENTUNE_VERSION;
  root["objective"] = {{"ise", r.objective},
                       {"horizon_s", o.tuning.horizon_s},
                       {"reference", o.reference},
                       {"robust", o.robust ? json(o.robust_objective) : json(nullptr)}};
  root["Ms"] = r.Ms;
  root["ms_limit"] = o.tuning.ms_limit;
  root["ms_loop"] = o.ms_loop;
  root["stable"] = true;
  root["ga"] = {{"population", ga.population},
                {"generations", ga.generations},
                {"crossover", ga.crossover},
                {"mutation", ga.mutation},
                {"selective_pressure", ga.selective_pressure},
                {"seed", ga.seed},
                {"encoding", fmt::format("Gray-coded binary, {} bits per variable", ga.bits)},
                {"evaluations", r.ga.evaluations},
                {"ise", FiniteOrNull(r.ga_objective)},
                {"history", history}};
  root["polish"] = o.tuning.polish;
  root["bounds"] = {{"Kp", {0.0, r.bounds.kp_max}},    {"Ti", {0.0, r.bounds.ti_max}},
                    {"Td", {0.0, r.bounds.td_max}},    {"b", {0.0, r.bounds.b_max}},
                    {"Ku", FiniteOrNull(r.bounds.Ku)}, {"Tu_s", FiniteOrNull(r.bounds.Tu_s)}};
  root["active_bounds"] = active;
  root["baselines"] = baseline_json;
  root["model"] = {{"num", models.front().num()},
                   {"den", models.front().den()},
                   {"delay_s", models.front().delay_s()},
                   {"order", models.front().order()},
                   {"fit_percent", FiniteOrNull(NominalFit(o.model, models.front()))},
                   {"file", o.model_name.empty() ? o.model : o.model_name}};
  root["per_model"] = per_model;
  root["warnings"] = warnings;
  step.gains_json = FormatJson(root, 1) + "\n";
  std::string& table = step.table;
  fmt::format_to(std::back_inserter(table),
                 "tuned refined PID (GA {} x {}, seed {}, {} evaluations, {:.2f} s{}):\n",
                 ga.population, ga.generations, ga.seed, r.ga.evaluations, seconds,
                 o.tuning.polish ? ", polished" : "");
  fmt::format_to(std::back_inserter(table), "  Kp {}  Ti {} s  Td {} s  b {}  N {}  (Ts {} s)\n",
                 FormatNumber(g.Kp()), FormatNumber(g.Ti()), FormatNumber(g.Td()),
                 FormatNumber(g.b()), FormatNumber(g.N()), FormatNumber(o.tuning.Ts));
  fmt::format_to(std::back_inserter(table),
                 "  ISE {} over {} s ({}), Ms {} ({} loop, limit {}{}), stable\n",
                 FormatNumber(r.objective), FormatNumber(o.tuning.horizon_s),
                 o.reference == "step" ? "unit step" : o.reference, FormatNumber(r.Ms), o.ms_loop,
                 FormatNumber(o.tuning.ms_limit), r.ms_active ? ", active" : "");
  fmt::format_to(std::back_inserter(table),
                 "  bounds: Kp (0, {}), Ti (0, {} s), Td (0, {} s), b (0, {})\n",
                 FormatNumber(r.bounds.kp_max), FormatNumber(r.bounds.ti_max),
                 FormatNumber(r.bounds.td_max), FormatNumber(r.bounds.b_max));
  for (const auto& w : warnings) fmt::format_to(std::back_inserter(table), "  warning: {}\n", w);
  if (r.per_model.size() > 1) {
    fmt::format_to(std::back_inserter(table), "robust ({} over {} models):\n", o.robust_objective,
                   r.per_model.size());
    for (std::size_t m = 0; m < r.per_model.size(); ++m) {
      fmt::format_to(std::back_inserter(table), "  {:<20} ISE {:<12} Ms {}\n", names[m],
                     Fmt(r.per_model[m].ise), FormatNumber(r.per_model[m].Ms));
    }
  }
  fmt::format_to(std::back_inserter(table),
                 "baselines on the {} model (same objective, same Ms):\n", names.front());
  fmt::format_to(std::back_inserter(table), "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}\n",
                 "rule", "Kp", "Ti [s]", "Td [s]", "b", "ISE", "Ms");
  auto row = [&](const std::string& label, const design::PidGains& p, double ise, double ms,
                 bool stable) {
    fmt::format_to(std::back_inserter(table),
                   "  {:<16} {:>10} {:>10} {:>10} {:>8} {:>12} {:>7}{}\n", label,
                   FormatNumber(p.Kp()), FormatNumber(p.Ti()), FormatNumber(p.Td()),
                   FormatNumber(p.b()), Fmt(ise), FormatNumber(ms),
                   !stable ? "  unstable" : (ms > o.tuning.ms_limit ? "  > limit" : ""));
  };
  row("GA", g, r.per_model.front().ise, r.per_model.front().Ms, true);
  for (const BaselineRow& b : baselines) {
    if (b.gains) {
      row(b.label, *b.gains, b.performance.ise, b.performance.Ms, b.performance.stable);
    } else {
      fmt::format_to(std::back_inserter(table), "  {:<16} n/a: {}\n", b.label, b.note);
    }
  }
  return step;
}

namespace {

int RunTune(const TuneOptions& o) {
  RefuseToReplace(o.out, o.force);
  const TuneStep step = Tune(o);
  if (!step.feasible) {
    fmt::print(stderr, "identune: {}\n", step.message);
    return kNumericalFailure;
  }
  if (!o.out.empty()) WriteFileAtomically(o.out, step.gains_json);
  if (o.json) {
    fmt::print("{}", step.gains_json);
    return kSuccess;
  }
  fmt::print("{}", step.table);
  if (!o.out.empty()) fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

}  // namespace

void AddTuneCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* c = app.add_subcommand(
      "tune", "Tune the refined PID by the paper's genetic algorithm under an Ms limit");
  auto& t = o->tuning;
  auto& ga = t.ga;
  c->add_option("--model", o->model, "Plant: model file or models.json")->required();
  c->add_option("--order", o->order, "With a models.json: the order to use")
      ->check(CLI::Range(1, 3));
  c->add_option("--ms", t.ms_limit, "Largest allowed Ms = max |1/(1+L)| (Eq. 17)")
      ->check(CLI::Range(1.0001, 100.0))
      ->capture_default_str();
  c->add_option("--population", ga.population, "GA population (Table 2)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  c->add_option("--generations", ga.generations, "GA generations (Table 2)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  c->add_option("--crossover", ga.crossover, "Crossover probability per pair (Table 2)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--mutation", ga.mutation, "Mutation probability per bit (Table 2)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--selective-pressure", ga.selective_pressure,
                "Linear-ranking selective pressure in [1, 2]; our reading of the paper's "
                "'sensitivity 2.0' (Table 2)")
      ->check(CLI::Range(1.0, 2.0))
      ->capture_default_str();
  c->add_option("--seed", ga.seed, "GA seed (also of --robust-samples)")->capture_default_str();
  c->add_option("--Ts", t.Ts,
                "Sample time [s] of the simulated loop (default: the recording's, from a "
                "models.json; else 0.001)")
      ->check(kPositive)
      ->capture_default_str();
  c->add_option("--horizon-s", t.horizon_s, "Simulated time [s] of the objective")
      ->check(kPositive)
      ->capture_default_str();
  c->add_option("--reference", o->reference, "'step' or a CSV (time,r) at --Ts")
      ->capture_default_str();
  c->add_option("--N", t.N, "Derivative filter constant, fixed")
      ->check(kPositive)
      ->capture_default_str();
  c->add_option("--b-max", t.b_max, "Upper bound of the set-point weight b")
      ->check(kPositive)
      ->capture_default_str();
  c->add_option("--kp-max", t.kp_max, "Upper bound of Kp (default Ku, Eq. 15)")->check(kPositive);
  c->add_option("--ti-max", t.ti_max, "Upper bound of Ti [s] (default Tu, Eq. 15)")
      ->check(kPositive);
  c->add_option("--td-max", t.td_max, "Upper bound of Td [s] (default Tu, Eq. 15)")
      ->check(kPositive);
  c->add_option("--ms-loop", o->ms_loop, "Loop whose Ms is constrained")
      ->check(CLI::IsMember({"continuous", "sampled"}))
      ->capture_default_str();
  c->add_flag("--robust", o->robust, "Tune for every model of the models.json at once");
  c->add_option("--robust-samples", o->robust_samples,
                "With --robust: also this many parameter draws per model (from its standard "
                "deviations)")
      ->check(CLI::Range(0, 1000));
  c->add_option("--robust-objective", o->robust_objective, "Worst-case or mean ISE")
      ->check(CLI::IsMember({"max", "mean"}))
      ->capture_default_str();
  c->add_option("--threads", ga.threads,
                "Worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  c->add_flag("--no-polish", o->no_polish, "Skip the local polish after the GA");
  c->add_flag("--compare-paper", o->compare_paper,
              "Add the paper's Table 3 gains to the baselines");
  AddOutputOptions(*c, o->out, o->force, "Write gains.json here");
  c->add_flag("--json", o->json, "Print the JSON instead of the table");
  c->callback([&action, o, c] {
    o->Ts_given = c->count("--Ts") > 0;
    action = [o] { return RunTune(*o); };
  });
}

}  // namespace identune::cli
