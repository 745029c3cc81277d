// Options and checks shared by the subcommands (declared in commands.h).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include "commands.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

CLI::Validator NumberCheck(const workflow::NumberRule& rule) {
  return CLI::Validator(
      [rule](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        return workflow::Violation(rule, value, text);
      },
      // As --help shows it beside the type and default ("FLOAT:POSITIVE", CLI11's words;
      // a "= 0" there would read as the default).
      rule.lower == 0.0 && std::isinf(rule.upper) ? (rule.lower_open ? "POSITIVE" : "NONNEGATIVE")
                                                  : rule.Text());
}

}  // namespace

const CLI::Validator kPositive = NumberCheck(workflow::RuleOf("Ts"));
const CLI::Validator kNonNegative = NumberCheck(workflow::RuleOf("max_delay_s"));

CLI::Validator Rule(std::string_view field) { return NumberCheck(workflow::RuleOf(field)); }

const char* const kCandidatesHelp =
    "Candidates (--structures auto): every structure without a zero (P1D, P2D, P3D, P0DI,\n"
    "P1DI, P2DI), each also behind a dead zone when the input holds at least 20 samples\n"
    "within a fifth of its reach max |u| of 0 and as many beyond two fifths (--deadzone\n"
    "auto). A candidate the data cannot identify is left out, with the reason\n"
    "(models.json: screened_out). On records of more than 20000 estimation samples every\n"
    "candidate is first fitted on the first 5000, and only those that can still win are\n"
    "fitted on the whole record. The zero structures join when the chosen all-pole model's\n"
    "residuals still follow the input.";

void BeginGroup(CLI::App& command, const std::string& group) {
  command.option_defaults()->group(group);
}

CLI::Option* AddOutputOptions(CLI::App& command, std::string& out, bool& force,
                              const std::string& description) {
  BeginGroup(command, kOutputGroup);
  command.add_flag("--force", force, "Replace --out if it exists (atomically)");
  return command.add_option("--out", out, description);
}

void AddColumnOptions(CLI::App& command, ident::CsvOptions& options, const char* Ts_option) {
  BeginGroup(command, kInputGroup);
  command
      .add_option("--time", options.time_column,
                  "Time column (CSV) or variable (.mat: NAME, or NAME:K for column K of a matrix, "
                  "from 1) [s]")
      ->capture_default_str();
  command
      .add_option("--input", options.input_column,
                  "Input column or variable (.mat: NAME or NAME:K)")
      ->capture_default_str();
  command
      .add_option("--output", options.output_column,
                  "Output column or variable (.mat: NAME or NAME:K)")
      ->capture_default_str();
  command
      .add_option(
          Ts_option, options.Ts,
          "Sample time [s]; needed when the file has no time column or variable (a .mat file's "
          "variable Ts serves too)")
      ->check(Rule("Ts"));
}

CLI::Option* AddFitOptions(CLI::App& command, workflow::FitSettings& settings,
                           const char* Ts_option) {
  AddColumnOptions(command, settings.columns, Ts_option);
  AddStructureOptions(command, settings.structures);
  auto* fraction = command
                       .add_option("--validation-fraction", settings.validation_fraction,
                                   "Share of each record held out (its tail) for validation")
                       ->check(Rule("validation_fraction"))
                       ->capture_default_str();
  command
      .add_option("--max-delay-s", settings.max_delay_s,
                  "Largest deadtime scanned [s] (default 20 % of the record)")
      ->check(Rule("max_delay_s"));
  command
      .add_option("--robust-loss", settings.robust_loss,
                  "none, huber:SCALE or cauchy:SCALE (output units)")
      ->capture_default_str();
  AddChoice(command, "--initial", settings.initial, workflow::kInitialConditions,
            "Initial condition");
  AddFrfOption(command, settings.frf_segment);
  return fraction;
}

ident::ComparisonOptions ComparisonOptionsOf(const workflow::FitSettings& settings,
                                             bool validation_files, const std::string& command) {
  try {
    return workflow::ComparisonOptionsOf(settings, validation_files);
  } catch (const workflow::SettingError& e) {
    throw CLI::ValidationError(workflow::FlagOf(e.field()), e.rule());
  } catch (const InvalidInput& e) {
    throw CLI::ValidationError(command, workflow::InFlagTerms(e.what(), command));
  }
}

void AddAnalyzeOptions(CLI::App& command, workflow::AnalyzeOptions& a) {
  BeginGroup(command, "Loop simulation");
  command.add_option("--Ts", a.Ts, "Sample time [s] of the simulated loop (and of --sampled)")
      ->check(Rule("Ts"))
      ->capture_default_str();
  command.add_flag("--sampled", a.sampled,
                   "Also analyse the sampled loop at --Ts (discrete controller, exact ZOH "
                   "plant); needs --pid");
  command.add_option("--horizon-s", a.horizon_s, "Simulated time [s]")
      ->check(Rule("horizon_s"))
      ->capture_default_str();
  command.add_option("--reference", a.reference,
                     "Reference profile (CSV or .mat: time, r) at --Ts; default a unit step over "
                     "--horizon-s");
  command.add_option("--noise-sd", a.noise_sd, "Measurement noise on y in the simulated loop")
      ->check(Rule("noise_sd"));
  command.add_option("--seed", a.seed, "Seed of the measurement noise");
  command.add_option("--load-disturbance", a.load_disturbance,
                     "Step added to the plant input in the simulated loop [input unit]");
  command
      .add_option("--load-disturbance-time-s", a.load_disturbance_time_s,
                  "When the load disturbance starts [s]")
      ->check(Rule("load_disturbance_time_s"));
}

void AddExportSampleTime(CLI::App& c, workflow::ExportOptions& e) {
  BeginGroup(c, kExportGroup);
  c.add_option("--Ts", e.Ts, "Sample time [s] (default: the gains file's Ts)")->check(Rule("Ts"));
}

void AddExportOptions(CLI::App& c, workflow::ExportOptions& e) {
  BeginGroup(c, kExportGroup);
  c.add_option("--type", e.real_type, "Real type of the firmware")
      ->transform(Choice(workflow::kRealTypes))
      ->default_str("float");
  c.add_option("--prefix", e.prefix, "Identifier prefix (motor1 -> motor1_pid_step)")
      ->capture_default_str();
  c.add_option("--umin", e.umin, "Lower output limit (overrides the gains file)");
  c.add_option("--umax", e.umax, "Upper output limit (overrides the gains file)");
  c.add_option("--Tt", e.Tt, "Anti-windup tracking time [s] (default sqrt(Ti Td))")
      ->check(Rule("Tt"));
}

void AddTuningOptions(CLI::App& c, workflow::TuningSettings& s) {
  design::TuningOptions& t = s.tuning;
  design::GeneticOptions& ga = t.ga;
  BeginGroup(c, "Tuning");
  c.add_option("--ms", t.ms_limit, "Largest allowed Ms = max |1/(1+L)| (Eq. 17)")
      ->check(Rule("ms_limit"))
      ->capture_default_str();
  c.add_option("--mt", t.mt_limit, "Largest allowed Mt = max |L/(1+L)| (default: none)")
      ->check(Rule("mt_limit"));
  c.add_option("--mks", t.mks_limit,
               "Largest allowed Mks = max |C/(1+L)|, the peak gain from measurement noise to the "
               "control [u per unit of y] (default: none)")
      ->check(Rule("mks_limit"));
  AddChoice(c, "--objective", t.objective, workflow::kObjectives,
            "What the GA minimises: the ISE (Eq. 14) or IAE of the set-point step, the IAE or ISE "
            "of a unit load step at the plant input, or load-ie = Ti/Kp (the load's integrated "
            "error); with a load objective b is not tuned (min(1, --b-max))");
  c.add_option("--population", ga.population, "GA population (Table 2)")
      ->check(Rule("population"))
      ->capture_default_str();
  c.add_option("--generations", ga.generations, "GA generations (Table 2)")
      ->check(Rule("generations"))
      ->capture_default_str();
  c.add_option("--crossover", ga.crossover, "Crossover probability per pair (Table 2)")
      ->check(Rule("crossover"))
      ->capture_default_str();
  c.add_option("--mutation", ga.mutation, "Mutation probability per bit (Table 2)")
      ->check(Rule("mutation"))
      ->capture_default_str();
  c.add_option("--selective-pressure", ga.selective_pressure,
               "Linear-ranking selective pressure in [1, 2]; our reading of the paper's "
               "'sensitivity 2.0' (Table 2)")
      ->check(Rule("selective_pressure"))
      ->capture_default_str();
  c.add_option("--seed", ga.seed, "GA seed (also of --robust-samples)")->capture_default_str();
  c.add_option("--Ts", t.closed_loop.Ts,
               "Controller sample time [s] of the simulated loop (default: the recording's, "
               "from a models.json; else 0.001)")
      ->check(Rule("Ts"));
  c.add_option("--horizon-s", t.closed_loop.horizon_s, "Simulated time [s] of the objective")
      ->check(Rule("horizon_s"))
      ->capture_default_str();
  c.add_option("--reference", s.reference, "'step' or a recording (CSV or .mat: time, r) at --Ts")
      ->capture_default_str();
  c.add_option_function<std::string>(
       "--N",
       [&t](const std::string& text) {
         t.tune_N = text == workflow::kTuneN;
         if (!t.tune_N) CLI::detail::lexical_cast(text, t.N);  // a number: checked below
       },
       "Derivative filter constant, fixed, or 'tune': tuned with the gains in (2, 100) "
       "(without --filter; set --mks too, or the fastest filter wins)")
      ->check(CLI::Validator(
          [number = Rule("N")](std::string& text) {
            if (text == workflow::kTuneN) return std::string();
            double value = 0.0;
            if (!CLI::detail::lexical_cast(text, value)) {
              return "'" + text + "' is neither a number nor 'tune'";
            }
            return number(text);
          },
          "NUMBER|tune"))
      ->default_str(workflow::FormatNumber(t.N));
  c.add_option("--b-max", t.b_max, "Upper bound of the set-point weight b")
      ->check(Rule("b_max"))
      ->capture_default_str();
  c.add_option("--kp-max", t.kp_max, "Upper bound of Kp (default Ku, Eq. 15)")
      ->check(Rule("kp_max"));
  c.add_option("--ti-max", t.ti_max, "Upper bound of Ti [s] (default Tu, Eq. 15)")
      ->check(Rule("ti_max"));
  c.add_option("--td-max", t.td_max, "Upper bound of Td [s] (default Tu, Eq. 15)")
      ->check(Rule("td_max"));
  AddChoice(c, "--filter", t.filter_order, workflow::kFilterOrders,
            "Measurement filter in front of the controller, order 1: 1/(Tf s + 1), or 2: "
            "1/((Tf s)^2 + sqrt(2) Tf s + 1); the derivative's N then no longer acts");
  c.add_option("--tf", t.Tf,
               "The filter's time constant Tf [s], fixed; needs --filter 1 or 2 (default: tuned "
               "in (Ts, --tf-max))")
      ->check(Rule("Tf"));
  c.add_option("--tf-max", t.tf_max, "Upper bound of the tuned Tf [s] (default: Td's upper bound)")
      ->check(Rule("tf_max"));
  AddChoice(c, "--ms-loop", t.ms_loop, workflow::kLoops, "Loop whose Ms is constrained");
  c.add_flag("--robust", s.robust,
             "Tune for every model of the models.json (every fitted order) at once");
  c.add_option("--robust-samples", s.robust_samples,
               "With --robust: also this many parameter draws per model (from its standard "
               "deviations)")
      ->check(Rule("robust_samples"));
  AddChoice(c, "--robust-objective", t.robust_objective, workflow::kRobustObjectives,
            "With --robust: worst-case or mean of the objective over the models");
  c.add_option("--threads", ga.threads,
               "Worker threads (0: all cores); results do not depend on it")
      ->check(Rule("threads"))
      ->capture_default_str();
  c.add_flag("--no-polish", s.no_polish, "Skip the local polish after the GA");
  c.add_flag("--compare-paper", s.compare_paper, "Add the paper's Table 3 gains to the baselines");
  AddChoice(c, "--tradeoff", s.tradeoff, workflow::kTradeoffs,
            "After the tuning, the front of the best objective against the Ms or the Mks limit: "
            "--tradeoff-points tunings, the limit spaced a factor 4 below and above the "
            "tuning's own (for mks without --mks, the tuned Mks); written to gains.json");
  c.add_option("--tradeoff-points", s.tradeoff_points, "Tunings on the trade-off front")
      ->check(Rule("tradeoff_points"))
      ->capture_default_str();
}

void RefuseTuningCombination(const workflow::TuningSettings& settings) {
  try {
    workflow::CheckTuningCombination(settings);
  } catch (const workflow::SettingError& e) {
    throw CLI::ValidationError(workflow::FlagOf(e.field()), workflow::InFlagTerms(e.rule()));
  }
}

void AddStructureOptions(CLI::App& command, workflow::StructureSettings& settings) {
  BeginGroup(command, kModelGroup);
  const CLI::Validator code(
      [](std::string& text) -> std::string { return workflow::StructureViolation(text); },
      "STRUCTURE");
  auto* structures =
      command
          .add_option("--structures", settings.structures,
                      "Structures to fit, MATLAB's process-model codes: P + poles + D (deadtime) "
                      "+ Z (a zero) + I (an integrator), e.g. P2DZ,P1DI; or auto (see "
                      "'Candidates' below)")
          ->delimiter(',')
          ->check(code)
          ->capture_default_str();
  command.add_option("--orders", settings.orders, "Shorthand for --structures P{N}D, e.g. 1,2,3")
      ->delimiter(',')
      ->check(Rule("orders"))
      ->excludes(structures);
  AddChoice(command, "--deadzone", settings.deadzone, workflow::kDeadZoneChoices,
            "Input dead zone (static friction: no motion for c_lo <= u - u0 <= c_hi) in front of "
            "the candidates: auto: with and without one, when the input holds levels inside and "
            "beyond one (see 'Candidates' below); symmetric: c_lo = -c_hi; asymmetric: both "
            "estimated, symmetric assumed (and said) where the data reach one side only, and "
            "about u0 behind an integrator; none");
}

void AddFrfOption(CLI::App& command, int& segment_samples) {
  command
      .add_option("--frf-segment", segment_samples,
                  "Empirical frequency response (Welch, Hann, 50 % overlap): segment length L "
                  "[samples]. 0: the smallest power of two >= 8 response lengths of the "
                  "recommended model and >= N/32, at most N/8 (at least 15 averages)")
      ->check(Rule("frf_segment"))
      ->capture_default_str();
}

}  // namespace identune::cli
