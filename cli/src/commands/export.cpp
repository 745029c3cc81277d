// identune export: tuned gains become what the firmware runs, a C99 header
// (design/firmware_header.h) or the same coefficients as JSON, with where the numbers came
// from: model, tuning settings, the loop's exact-deadtime analysis, Ts and the gains.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "files/gains_file.h"
#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/firmware_header.h"
#include "json_util.h"
#include "steps.h"
#include "text_format.h"

namespace identune::cli {
namespace {

using nlohmann::json;

std::string Or(const json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || object[key].is_null()) return "?";
  const json& v = object[key];
  return v.is_number() ? FormatNumber(v.get<double>()) : v.dump();
}

// A string member, or `fallback` when absent or not a string (provenance is informative:
// an odd value is shown as unknown, never an error).
std::string Text(const json& object, const char* key, const char* fallback) {
  if (object.is_object() && object.contains(key) && object[key].is_string()) {
    return object[key].get<std::string>();
  }
  return fallback;
}

// The provenance lines of the header comment, and the same as JSON. (clang-tidy flags its
// implicit noexcept move through nlohmann::json's invariant assertion, which cannot throw.)
// NOLINTNEXTLINE(bugprone-exception-escape)
struct Provenance {
  std::vector<std::string> lines;
  json object;
};

Provenance Describe(const json& file, const design::PidGains& g, double Ts,
                    const std::optional<analysis::TransferFunction>& model) {
  Provenance p;
  p.lines.push_back(
      fmt::format("exported by identune {}; gains {}", IDENTUNE_VERSION,
                  file.contains("identune") && file["identune"].is_string()
                      ? fmt::format("tuned by identune {}", file["identune"].get<std::string>())
                      : std::string("hand-written")));
  p.object["identune"] = IDENTUNE_VERSION;
  if (model) {
    const json& m = file["model"];
    const std::string fit = m.value("fit_percent", json()).is_number()
                                ? fmt::format("fit {} %", Or(m, "fit_percent"))
                                : std::string("fit % not recorded");
    p.lines.push_back(fmt::format("model: G(s) = {} (order {}, {})", FormatTransferFunction(*model),
                                  model->order(), fit));
    p.object["model"] = {{"num", model->num()},
                         {"den", model->den()},
                         {"delay_s", model->delay_s()},
                         {"order", model->order()},
                         {"fit_percent", m.value("fit_percent", json())}};
  } else {
    p.lines.push_back("model: not recorded in the gains file");
  }
  if (file.contains("ga") && file["ga"].is_object()) {
    const json& ga = file["ga"];
    const json objective = file.contains("objective") && file["objective"].is_object()
                               ? file["objective"]
                               : json::object();
    p.lines.push_back(fmt::format(
        "tuning: GA population {}, {} generations, crossover {}, mutation {}, selective "
        "pressure {}, seed {}; Ms <= {} ({} loop)",
        Or(ga, "population"), Or(ga, "generations"), Or(ga, "crossover"), Or(ga, "mutation"),
        Or(ga, "selective_pressure"), Or(ga, "seed"), Or(file, "ms_limit"),
        Text(file, "ms_loop", "continuous")));
    p.lines.push_back(fmt::format("objective: ISE {} over {} s ({})", Or(objective, "ise"),
                                  Or(objective, "horizon_s"),
                                  Text(objective, "reference", "step")));
    p.object["tuning"] = {{"ga", ga},
                          {"objective", objective},
                          {"ms_limit", file.contains("ms_limit") ? file["ms_limit"] : json()}};
  } else {
    p.lines.push_back("tuning: not recorded (gains not from identune tune)");
  }
  if (model) {
    const analysis::LoopAnalysis a = analysis::AnalyzeLoop(analysis::Series(g.Feedback(), *model));
    auto opt = [](const std::optional<double>& v) { return v ? FormatNumber(*v) : "none"; };
    p.lines.push_back(fmt::format(
        "analysis (continuous loop, exact deadtime): {}, Ms {}, gain margin {}, phase margin "
        "{} deg, delay margin {} s",
        a.nyquist.stable ? "stable" : "UNSTABLE", FormatNumber(a.peaks.Ms),
        opt(a.margins.gain_margin), opt(a.margins.phase_margin_deg),
        opt(a.margins.delay_margin_s)));
    p.object["analysis"] = {{"stable", a.nyquist.stable},
                            {"Ms", a.peaks.Ms},
                            {"gain_margin", FiniteOrNull(a.margins.gain_margin)},
                            {"phase_margin_deg", FiniteOrNull(a.margins.phase_margin_deg)},
                            {"delay_margin_s", FiniteOrNull(a.margins.delay_margin_s)}};
  }
  auto limit = [](double v) { return std::isfinite(v) ? FormatNumber(v) : std::string("none"); };
  p.lines.push_back(fmt::format(
      "Ts {} s; continuous gains Kp {}, Ti {} s, Td {} s, b {}, N {}, Tt {} s; limits umin {}, "
      "umax {}",
      FormatNumber(Ts), FormatNumber(g.Kp()), FormatNumber(g.Ti()), FormatNumber(g.Td()),
      FormatNumber(g.b()), FormatNumber(g.N()), FormatNumber(g.Tt()), limit(g.umin()),
      limit(g.umax())));
  return p;
}

}  // namespace

ExportStep Export(const ExportOptions& o) {
  ExportStep step;
  const std::string text = ReadFile(o.gains);
  const design::PidGains read = ParseGains(text, o.gains);
  const json file = ParseJsonObject(text, o.gains);
  const std::optional<double> file_Ts =
      file.contains("Ts") ? std::optional<double>(RequireNumber(file, "Ts", o.gains))
                          : std::nullopt;
  if (!o.Ts && !file_Ts) {
    throw InvalidInput(fmt::format("{}: no 'Ts' in the gains file; give --Ts", o.gains));
  }
  const double Ts = o.Ts ? *o.Ts : *file_Ts;
  if (o.Ts && file_Ts && *o.Ts != *file_Ts) {
    step.note = fmt::format(
        "--Ts {} s differs from the gains file's {} s; the discrete "
        "coefficients are computed for {} s (the tuning and its ISE were for {} s)",
        FormatNumber(*o.Ts), FormatNumber(*file_Ts), FormatNumber(*o.Ts), FormatNumber(*file_Ts));
  }
  const auto umin =
      o.umin ? o.umin : (std::isfinite(read.umin()) ? std::optional(read.umin()) : std::nullopt);
  const auto umax =
      o.umax ? o.umax : (std::isfinite(read.umax()) ? std::optional(read.umax()) : std::nullopt);
  const std::optional<double> Tt =
      o.Tt ? o.Tt : (file.contains("Tt") ? std::optional(read.Tt()) : std::nullopt);
  const design::PidGains g = [&] {
    try {
      return design::PidGains(read.Kp(), read.Ti(), read.Td(), read.b(), read.N(), umin, umax, Tt);
    } catch (const InvalidInput& e) {
      throw InvalidInput(fmt::format("{} with the command's limits: {}", o.gains, e.what()));
    }
  }();
  // A sample time the discrete algorithm cannot represent sensibly.
  if (std::isfinite(g.Ti()) && Ts >= g.Ti()) {
    throw InvalidInput(fmt::format(
        "{}: Ts {} s is not below Ti {} s: the integral would act more than fully in one "
        "sample (bi = Kp Ts/Ti >= Kp)",
        o.gains, FormatNumber(Ts), FormatNumber(g.Ti())));
  }
  if (g.has_limits() && Ts >= g.Tt()) {
    throw InvalidInput(fmt::format(
        "{}: Ts {} s is not below the tracking time Tt {} s: anti-windup would over-correct "
        "(ao = Ts/Tt >= 1)",
        o.gains, FormatNumber(Ts), FormatNumber(g.Tt())));
  }
  const design::PidCoefficients c = design::Discretise(g, Ts);
  std::optional<analysis::TransferFunction> model;
  if (file.contains("model") && file["model"].is_object()) {
    const json& m = file["model"];
    try {
      model = analysis::TransferFunction(RequireNumberArray(m, "num", o.gains + ": model"),
                                         RequireNumberArray(m, "den", o.gains + ": model"),
                                         RequireNumber(m, "delay_s", o.gains + ": model"));
    } catch (const InvalidInput& e) {
      throw InvalidInput(fmt::format("{}: key 'model': {}", o.gains, e.what()));
    }
  }
  const Provenance provenance = Describe(file, g, Ts, model);
  const design::RealType type =
      o.type == "double" ? design::RealType::kDouble : design::RealType::kFloat;
  std::string output;
  if (o.format == "c") {
    design::HeaderOptions header;
    header.type = type;
    header.prefix = o.prefix;
    header.provenance = provenance.lines;
    output = design::FormatCHeader(c, header);
  } else {
    // Values as the firmware's type holds them: rounded to float for --type float.
    auto value = [&](double v) {
      if (!std::isfinite(v)) return json(nullptr);
      return type == design::RealType::kFloat ? json(static_cast<double>(static_cast<float>(v)))
                                              : json(v);
    };
    json root = {{"identune", IDENTUNE_VERSION},
                 {"type", o.type},
                 {"prefix", o.prefix},
                 {"Ts", Ts},
                 {"coefficients",
                  {{"Kp", value(c.Kp)},
                   {"b", value(c.b)},
                   {"bi", value(c.bi)},
                   {"ad", value(c.ad)},
                   {"bd", value(c.bd)},
                   {"ao", value(c.ao)},
                   {"umin", value(c.umin)},
                   {"umax", value(c.umax)}}},
                 {"gains",
                  {{"Kp", g.Kp()},
                   {"Ti", FiniteOrNull(g.Ti())},
                   {"Td", g.Td()},
                   {"b", g.b()},
                   {"N", g.N()},
                   {"Tt", FiniteOrNull(g.Tt())},
                   {"umin", FiniteOrNull(g.umin())},
                   {"umax", FiniteOrNull(g.umax())}}},
                 {"provenance", provenance.object}};
    root["provenance"]["lines"] = provenance.lines;
    output = FormatJson(root, 1) + "\n";
  }
  step.text = std::move(output);
  step.Ts = Ts;
  return step;
}

namespace {

int RunExport(const ExportOptions& o) {
  RefuseToReplace(o.out, o.force);
  const ExportStep step = Export(o);
  if (!step.note.empty()) fmt::print(stderr, "identune: note: {}\n", step.note);
  WriteFileAtomically(o.out, step.text);
  fmt::print("wrote {} ({} {}, Ts {} s)\n", o.out, o.format == "c" ? "C header" : "JSON", o.type,
             FormatNumber(step.Ts));
  return kSuccess;
}

}  // namespace

void AddExportCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* c = app.add_subcommand(
      "export", "Write tuned gains as a C99 header (or JSON) that runs the simulated controller");
  c->add_option("GAINS", o->gains, "Gains file (gains.json from identune tune, or hand-written)")
      ->required();
  c->add_option("--Ts", o->Ts, "Sample time [s] (default: the gains file's Ts)")->check(kPositive);
  c->add_option("--format", o->format, "c: a header; json: the coefficients for run-time loading")
      ->check(CLI::IsMember({"c", "json"}))
      ->capture_default_str();
  c->add_option("--type", o->type, "Real type of the firmware")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  c->add_option("--prefix", o->prefix, "Identifier prefix (motor1 -> motor1_pid_step)")
      ->capture_default_str();
  c->add_option("--umin", o->umin, "Lower output limit (overrides the gains file)");
  c->add_option("--umax", o->umax, "Upper output limit (overrides the gains file)");
  c->add_option("--Tt", o->Tt, "Anti-windup tracking time [s] (default sqrt(Ti Td))")
      ->check(kPositive);
  AddOutputOptions(*c, o->out, o->force, "Output file")->required();
  c->callback([&action, o] { action = [o] { return RunExport(*o); }; });
}

}  // namespace identune::cli
