#include "identune/workflow/gains_json.h"

#include <fmt/format.h>

#include "identune/workflow/choices.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/setting_rules.h"

namespace identune::workflow {
namespace {

using nlohmann::json;

json GainsJson(const design::PidGains& g) {
  return {{"Kp", g.Kp()}, {"Ti", g.Ti()}, {"Td", g.Td()}, {"b", g.b()}};
}

// The measurement filter's keys of a tuned controller (Tf null without a filter).
void AddFilter(json& object, const design::PidGains& g) {
  const design::MeasurementFilter& f = g.filter();
  object["filter_order"] = f.order;
  object["Tf"] = f.order == 0 ? json(nullptr) : json(f.Tf);
}

json ValuesJson(const design::ObjectiveValues& v) {
  return {{"setpoint_ise", FiniteOrNull(v.setpoint_ise)},
          {"setpoint_iae", FiniteOrNull(v.setpoint_iae)},
          {"load_iae", FiniteOrNull(v.load_iae)},
          {"load_ise", FiniteOrNull(v.load_ise)},
          {"load_ie", FiniteOrNull(v.load_ie)}};
}

// Mt, Mks and every objective's value of one loop.
void AddPerformance(json& object, const design::LoopPerformance& p) {
  object["Mt"] = FiniteOrNull(p.Mt);
  object["Mks"] = FiniteOrNull(p.Mks);
  object["values"] = ValuesJson(p.values);
}

json TradeoffJson(const TuneStep& step) {
  const design::TradeoffFront& front = *step.tradeoff;
  const design::TuningResult& r = step.result;
  const bool ms = front.limit == design::TradeoffLimit::kMs;
  json points = json::array();
  for (const design::TradeoffPoint& p : front.points) {
    json point = {{"limit", p.limit}, {"feasible", p.feasible}};
    for (const char* key :
         {"objective", "Ms", "Mt", "Mks", "Kp", "Ti", "Td", "b", "N", "filter_order", "Tf"}) {
      point[key] = nullptr;
    }
    if (p.gains) {
      point["objective"] = FiniteOrNull(p.objective);
      point["Ms"] = FiniteOrNull(p.Ms);
      point["Mt"] = FiniteOrNull(p.Mt);
      point["Mks"] = FiniteOrNull(p.Mks);
      point.update(GainsJson(*p.gains));
      point["N"] = p.gains->N();
      AddFilter(point, *p.gains);
    }
    points.push_back(point);
  }
  const std::optional<double> own =
      ms ? std::optional(step.tuning.ms_limit) : step.tuning.mks_limit;
  return {{"limit", ms ? "ms" : "mks"},
          {"points", points},
          {"chosen",
           {{"limit", FiniteOrNull(own)},
            {"value", ms ? FiniteOrNull(r.Ms) : FiniteOrNull(r.Mks)},
            {"objective", FiniteOrNull(r.objective)}}}};
}

json ModelJson(const analysis::TransferFunction& g) {
  return {{"num", g.num()}, {"den", g.den()}, {"delay_s", g.delay_s()}};
}

}  // namespace

json GainsObject(const TuneStep& step) {
  const design::TuningResult& r = step.result;
  const design::TuningOptions& t = step.tuning;
  const design::PidGains& g = *r.gains;
  json active = json::array();
  for (const auto& a : r.active_bounds) {
    active.push_back(
        {{"parameter", a.parameter}, {"side", a.upper ? "upper" : "lower"}, {"bound", a.bound}});
  }
  json history = json::array();
  for (const double h : r.ga.history) history.push_back(FiniteOrNull(h));
  json per_model = json::array();
  for (std::size_t m = 0; m < r.per_model.size(); ++m) {
    json entry = {{"model", step.names[m]},
                  {"ise", FiniteOrNull(r.per_model[m].ise)},
                  {"Ms", r.per_model[m].Ms},
                  {"stable", r.per_model[m].stable}};
    AddPerformance(entry, r.per_model[m]);
    entry.update(ModelJson(step.models[m]));
    per_model.push_back(entry);
  }
  json baselines = json::object();
  for (const BaselineRow& row : step.baselines) {
    if (!row.gains) {
      baselines[row.key] = {{"note", row.note}};
      continue;
    }
    json b = GainsJson(*row.gains);
    b["ise"] = FiniteOrNull(row.performance.ise);
    b["Ms"] = row.performance.Ms;
    b["stable"] = row.performance.stable;
    b["note"] = row.note;
    AddPerformance(b, row.performance);
    b["objective_value"] = FiniteOrNull(row.performance.values.Of(t.objective));
    baselines[row.key] = b;
  }
  const design::GeneticOptions& ga = t.ga;
  json root = GainsJson(g);
  root["N"] = g.N();
  root["N_tuned"] = t.tune_N;
  AddFilter(root, g);
  root["Ts"] = t.closed_loop.Ts;
  root["identune"] = IDENTUNE_VERSION;
  // "ise" is the set-point ISE whatever the objective (the tuning's objective itself when it
  // is that ISE); "value" is the objective's, "values" every objective's on the nominal model.
  root["objective"] = {
      {"ise", SetpointIse(step)},
      {"horizon_s", t.closed_loop.horizon_s},
      {"reference", step.settings.reference},
      {"robust",
       step.settings.robust ? json(RobustObjectiveName(t.robust_objective)) : json(nullptr)},
      {"name", ObjectiveName(t.objective)},
      {"value", FiniteOrNull(r.objective)},
      {"values", ValuesJson(r.per_model.front().values)}};
  root["Ms"] = r.Ms;
  root["ms_limit"] = t.ms_limit;
  root["Mt"] = FiniteOrNull(r.Mt);
  root["Mks"] = FiniteOrNull(r.Mks);
  root["mt_limit"] = FiniteOrNull(t.mt_limit);
  root["mks_limit"] = FiniteOrNull(t.mks_limit);
  root["ms_loop"] = LoopName(t.ms_loop);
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
  root["polish"] = t.polish;
  root["bounds"] = {{"Kp", {0.0, r.bounds.kp_max}},    {"Ti", {0.0, r.bounds.ti_max}},
                    {"Td", {0.0, r.bounds.td_max}},    {"b", {0.0, r.bounds.b_max}},
                    {"Ku", FiniteOrNull(r.bounds.Ku)}, {"Tu_s", FiniteOrNull(r.bounds.Tu_s)}};
  if (r.bounds.tf_max > 0.0) root["bounds"]["Tf"] = {r.bounds.tf_min, r.bounds.tf_max};
  if (r.bounds.n_max > 0.0) root["bounds"]["N"] = {r.bounds.n_min, r.bounds.n_max};
  root["active_bounds"] = active;
  root["baselines"] = baselines;
  const analysis::TransferFunction& nominal = step.models.front();
  json model = ModelJson(nominal);
  model["order"] = nominal.order();
  model["fit_percent"] = FiniteOrNull(step.nominal_fit_percent);
  model["file"] = step.model_name;
  const analysis::InputMap& input = t.closed_loop.plant_input;
  if (!input.IsIdentity()) {
    model["input"] = {{"offset", input.offset}};
    if (input.deadzone) {
      model["input"]["deadzone"] = {{"lower", input.deadzone->lower},
                                    {"upper", input.deadzone->upper}};
    }
  }
  root["model"] = model;
  root["per_model"] = per_model;
  json warnings = json::array();
  for (const std::string& w : step.warnings) warnings.push_back(InSettingTerms(w));
  root["warnings"] = warnings;
  if (const auto& k = t.closed_loop.compensator) {
    root["compensator"] = {{"u0", k->u0}, {"lower", k->lower}, {"upper", k->upper}, {"w", k->w}};
  }
  json notes = json::array();
  for (const std::string* note : {&r.note, &r.bounds.explanation}) {
    if (!note->empty()) notes.push_back(*note);
  }
  if (!notes.empty()) root["notes"] = notes;
  if (step.tradeoff) root["tradeoff"] = TradeoffJson(step);
  return root;
}

std::string FormatGainsFile(const TuneStep& step) {
  return FormatJson(GainsObject(step), 1) + "\n";
}

GainsDocument GainsDocumentOf(const TuneStep& step, std::string_view source) {
  return GainsDocumentOf(GainsObject(step), source);
}

}  // namespace identune::workflow
