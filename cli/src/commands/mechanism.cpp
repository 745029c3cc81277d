// identune mechanism: the paper's ball-screw drive (design/mechanism.h). analyze: the screw's
// motion over one input revolution; synthesize: dimensions from specified screw speeds
// (Eq. 4-5); track: how precisely the screw follows when the servo runs the controller
// (the paper's Fig. 16).
#include "identune/design/mechanism.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/design/closed_loop.h"
#include "identune/design/mechanism_drive.h"
#include "identune/design/mechanism_synthesis.h"
#include "identune/workflow/csv_writer.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/mechanism_files.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRpmToRadPerS = 2.0 * kPi / 60.0;

void RequireAssembly(const design::MechanismDimensions& m, const std::string& source) {
  const design::AssemblyCheck a = design::CheckAssembly(m);
  if (!a.assembles) {
    throw InvalidInput(fmt::format(
        "{}: the linkage cannot be assembled at the input angle {} rad ({} deg); it is a {}",
        source, workflow::FormatNumber(*a.first_failing_angle),
        workflow::FormatNumber(*a.first_failing_angle * 180 / kPi), a.type));
  }
}

// --branch: which assembly branch, or the dimensions file's when not given.
enum class Branch { kFromFile, kLeading, kOther };
const workflow::ChoiceTable<Branch> kBranches = {{"leading", Branch::kLeading},
                                                 {"other", Branch::kOther}};

design::MechanismDimensions ReadDims(const std::string& path, Branch branch) {
  design::MechanismDimensions m = workflow::ReadDimensionsFile(path);
  if (branch != Branch::kFromFile) m.other_branch = branch == Branch::kOther;
  return m;
}

void AddBranchOption(CLI::App& command, Branch& branch) {
  command
      .add_option("--branch", branch,
                  "Assembly branch: leading (output link leads the input at q = 0) or other; "
                  "default the dimensions file's")
      ->transform(Choice(kBranches));
}

struct AnalyzeMechanismOptions {
  std::string dims, out;
  Branch branch = Branch::kFromFile;
  bool force = false;
  double input_rpm = 60.0;
  int points = 360;
};

int RunAnalyzeMechanism(const AnalyzeMechanismOptions& o) {
  RefuseToReplace(o.out, o.force);
  const design::MechanismDimensions m = ReadDims(o.dims, o.branch);
  RequireAssembly(m, o.dims);
  const double w = o.input_rpm * kRpmToRadPerS;
  std::vector<double> q, r7, phi, phi_dot, phi_ddot;
  double peak_speed = 0.0, peak_acceleration = 0.0;
  for (int i = 0; i < o.points; ++i) {
    const double angle = 2.0 * kPi * i / o.points;
    const auto s = design::EvaluateMechanism(m, angle, w);
    if (!s) throw InvalidInput(fmt::format("{}: cannot be assembled at {} rad", o.dims, angle));
    q.push_back(angle);
    r7.push_back(s->r7);
    phi.push_back(s->phi);
    phi_dot.push_back(s->phi_dot);
    phi_ddot.push_back(s->phi_ddot);
    peak_speed = std::max(peak_speed, std::abs(s->phi_dot));
    peak_acceleration = std::max(peak_acceleration, std::abs(s->phi_ddot));
  }
  WriteFileAtomically(o.out, workflow::FormatCsv({{"q_rad", q},
                                                  {"r7_mm", r7},
                                                  {"phi_rad", phi},
                                                  {"dphi_dt_rad_per_s", phi_dot},
                                                  {"d2phi_dt2_rad_per_s2", phi_ddot}}));
  const design::AssemblyCheck a = design::CheckAssembly(m);
  fmt::print("mechanism {}: {}\n", o.dims, a.type);
  fmt::print(
      "at {} rpm input: slider stroke {} mm, peak screw speed {} rad/s ({} rpm), peak "
      "screw acceleration {} rad/s^2\n",
      workflow::FormatNumber(o.input_rpm),
      workflow::FormatNumber(*std::max_element(r7.begin(), r7.end()) -
                             *std::min_element(r7.begin(), r7.end())),
      workflow::FormatNumber(peak_speed), workflow::FormatNumber(peak_speed / kRpmToRadPerS),
      workflow::FormatNumber(peak_acceleration));
  fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

struct SynthesizeOptions {
  std::string targets, bounds, out;
  bool force = false;
  int starts = 32;
  std::uint64_t seed = 1;
  bool other_branch = false;
};

int RunSynthesize(const SynthesizeOptions& o) {
  RefuseToReplace(o.out, o.force);
  const std::vector<design::SpeedTarget> targets = workflow::ReadTargetsFile(o.targets);
  design::SynthesisOptions options;
  if (!o.bounds.empty()) workflow::ReadBoundsFile(o.bounds, options);
  options.starts = o.starts;
  options.seed = o.seed;
  options.other_branch = o.other_branch;
  design::SynthesisResult r;
  try {
    r = design::SynthesizeMechanism(targets, options);
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", o.targets, e.what()));
  }
  if (!r.found) {
    fmt::print(stderr, "identune: {}\n", r.message);
    return kNumericalFailure;
  }
  WriteFileAtomically(o.out, workflow::FormatDimensions(r.dimensions));
  const auto& m = r.dimensions;
  fmt::print("synthesised from {} targets ({} of {} starts could be assembled):\n", targets.size(),
             r.feasible_starts, o.starts);
  fmt::print("  r1 {} r2 {} r3 {} r4 {} r5 {} r6 {} mm, gamma {} rad, pitch {} mm\n",
             workflow::FormatNumber(m.r1), workflow::FormatNumber(m.r2),
             workflow::FormatNumber(m.r3), workflow::FormatNumber(m.r4),
             workflow::FormatNumber(m.r5), workflow::FormatNumber(m.r6),
             workflow::FormatNumber(m.gamma_rad), workflow::FormatNumber(m.pitch_mm));
  fmt::print("  Eq. 4 residual {} rpm^2 (largest relative speed error {})\n",
             workflow::FormatNumber(r.sum_squared_rpm),
             workflow::FormatNumber(r.max_relative_error));
  fmt::print("  {}\n", r.assembly.type);
  for (const auto& b : r.active_bounds) fmt::print("  active bound: {}\n", b);
  fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

struct TrackOptions {
  std::string dims, model, pid, out;
  Branch branch = Branch::kFromFile;
  bool force = false;
  std::optional<int> order;
  double input_rpm = 60.0, gear_ratio = 10.0, Ts = 0.001, speed_scale = 1.0;
  int cycles = 2;
};

// The screw speed [rpm] that a motor-speed history [rpm] gives (design/mechanism_drive.h).
std::vector<double> ScrewSpeed(const design::MechanismDimensions& m,
                               const std::vector<double>& motor_rpm, double gear_ratio, double Ts) {
  std::vector<double> motor(motor_rpm.size());
  for (std::size_t k = 0; k < motor.size(); ++k) motor[k] = motor_rpm[k] * kRpmToRadPerS;
  std::vector<double> screw = design::ScrewSpeedHistory(m, motor, gear_ratio, Ts);
  for (double& v : screw) v /= kRpmToRadPerS;
  return screw;
}

int RunTrack(const TrackOptions& o) {
  RefuseToReplace(o.out, o.force);
  const design::MechanismDimensions m = ReadDims(o.dims, o.branch);
  RequireAssembly(m, o.dims);
  const analysis::TransferFunction plant = workflow::ReadModelFile(o.model, o.order);
  const design::PidGains gains = workflow::ReadGainsFile(o.pid);
  const double motor_rpm = o.input_rpm * o.gear_ratio;
  design::ClosedLoopOptions loop;
  loop.Ts = o.Ts;
  loop.horizon_s = o.cycles * 60.0 / o.input_rpm;
  loop.reference.assign(loop.samples(), motor_rpm / o.speed_scale);
  const design::ClosedLoopResponse with = design::SimulateClosedLoop(plant, gains, loop);
  const design::ClosedLoopResponse without = design::SimulateWithoutController(plant, loop);
  auto scaled = [&](const std::vector<double>& y) {
    std::vector<double> rpm(y.size());
    for (std::size_t k = 0; k < y.size(); ++k) rpm[k] = y[k] * o.speed_scale;
    return rpm;
  };
  const std::vector<double> motor_with = scaled(with.y), motor_without = scaled(without.y);
  const std::vector<double> command(with.y.size(), motor_rpm);
  const std::vector<double> theory = ScrewSpeed(m, command, o.gear_ratio, o.Ts);
  const std::vector<double> screw_with = ScrewSpeed(m, motor_with, o.gear_ratio, o.Ts);
  const std::vector<double> screw_without = ScrewSpeed(m, motor_without, o.gear_ratio, o.Ts);
  double sse_with = 0.0, sse_without = 0.0;
  for (std::size_t k = 0; k < theory.size(); ++k) {
    sse_with += (screw_with[k] - theory[k]) * (screw_with[k] - theory[k]);
    sse_without += (screw_without[k] - theory[k]) * (screw_without[k] - theory[k]);
  }
  if (!o.out.empty()) {
    WriteFileAtomically(o.out,
                        workflow::FormatCsv({{"time_s", with.time},
                                             {"motor_rpm_command", command},
                                             {"motor_rpm_with_controller", motor_with},
                                             {"motor_rpm_without_controller", motor_without},
                                             {"screw_rpm_theoretical", theory},
                                             {"screw_rpm_with_controller", screw_with},
                                             {"screw_rpm_without_controller", screw_without}}));
  }
  fmt::print("motor speed {} rpm ({} rpm input x gear ratio {}), {} cycles at Ts {} s\n",
             workflow::FormatNumber(motor_rpm), workflow::FormatNumber(o.input_rpm),
             workflow::FormatNumber(o.gear_ratio), o.cycles, workflow::FormatNumber(o.Ts));
  fmt::print("screw speed error (sum of squares): with controller {} rpm^2, without {} rpm^2\n",
             workflow::FormatNumber(sse_with), workflow::FormatNumber(sse_without));
  if (sse_without > 0.0) {
    fmt::print("reduction by the controller: {} % (the paper reports 92 % on its hardware)\n",
               workflow::FormatNumber(100.0 * (1.0 - sse_with / sse_without)));
  }
  if (!o.out.empty()) fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

}  // namespace

void AddMechanismCommand(CLI::App& app, Action& action) {
  CLI::App* mechanism = app.add_subcommand(
      "mechanism", "The paper's ball-screw mechanism: analyze, synthesize, track");
  mechanism->footer(workflow::Wrap(
      "Examples:\n"
      "  identune mechanism analyze --dims datasets/paper-table1/dims.json --out profile.csv\n"
      "  identune mechanism synthesize --targets targets.csv --out dims.json\n"
      "  identune mechanism track --dims datasets/paper-table1/dims.json --model models.json "
      "--pid gains.json --out track.csv"));
  mechanism->require_subcommand(1);

  auto a = std::make_shared<AnalyzeMechanismOptions>();
  CLI::App* analyze = mechanism->add_subcommand(
      "analyze", "Screw position, speed and acceleration over one input revolution");
  analyze->footer(
      "Example:\n"
      "  identune mechanism analyze --dims datasets/paper-table1/dims.json --out profile.csv");
  BeginGroup(*analyze, kInputGroup);
  analyze->add_option("--dims", a->dims, "Dimensions file (JSON)")->required();
  analyze->add_option("--input-rpm", a->input_rpm, "Constant input speed [rpm]")
      ->check(kPositive)
      ->capture_default_str();
  analyze->add_option("--points", a->points, "Input angles per revolution")
      ->check(CLI::Range(4, 1000000))
      ->capture_default_str();
  AddBranchOption(*analyze, a->branch);
  AddOutputOptions(*analyze, a->out, a->force, "PROFILE.csv")->required();
  analyze->callback([&action, a] { action = [a] { return RunAnalyzeMechanism(*a); }; });

  auto s = std::make_shared<SynthesizeOptions>();
  CLI::App* synthesize = mechanism->add_subcommand(
      "synthesize", "Dimensions r1..r6 (and gamma) from screw speeds at input angles (Eq. 4-5)");
  synthesize->footer(
      "Example (the README's: Table 1 back from every 4th point of its own profile):\n"
      "  identune mechanism synthesize --targets targets.csv --bounds bounds.json --out dims.json");
  BeginGroup(*synthesize, kInputGroup);
  synthesize->add_option("--targets", s->targets, "CSV q_rad,screw_rpm")->required();
  synthesize->add_option("--bounds", s->bounds, "Bounds JSON (default Eq. 18)");
  synthesize->add_option("--starts", s->starts, "Starts inside the bounds")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  synthesize->add_option("--seed", s->seed, "Seed of the starts")->capture_default_str();
  synthesize->add_flag("--other-branch", s->other_branch,
                       "Synthesise on the other assembly branch (not the leading one)");
  AddOutputOptions(*synthesize, s->out, s->force, "DIMS.json")->required();
  synthesize->callback([&action, s] { action = [s] { return RunSynthesize(*s); }; });

  auto t = std::make_shared<TrackOptions>();
  CLI::App* track = mechanism->add_subcommand(
      "track", "Screw speed under the tuned controller vs without it (the paper's Fig. 16)");
  track->footer(
      "Example:\n"
      "  identune mechanism track --dims datasets/paper-table1/dims.json --model models.json "
      "--pid gains.json --out track.csv");
  BeginGroup(*track, kInputGroup);
  track->add_option("--dims", t->dims, "Dimensions file (JSON)")->required();
  track->add_option("--model", t->model, "Motor model (voltage to speed)")->required();
  track->add_option("--order", t->order, "With a models.json: the order")->check(CLI::Range(1, 3));
  track->add_option("--pid", t->pid, "Gains file")->required();
  track->add_option("--input-rpm", t->input_rpm, "Input link speed [rpm]")
      ->check(kPositive)
      ->capture_default_str();
  track->add_option("--gear-ratio", t->gear_ratio, "Motor turns per input turn")
      ->check(kPositive)
      ->capture_default_str();
  track->add_option("--cycles", t->cycles, "Input revolutions simulated")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  track->add_option("--Ts", t->Ts, "Sample time [s]")->check(kPositive)->capture_default_str();
  track->add_option("--speed-scale", t->speed_scale, "Motor rpm per model output unit")
      ->check(kPositive)
      ->capture_default_str();
  AddBranchOption(*track, t->branch);
  AddOutputOptions(*track, t->out, t->force, "TRACK.csv");
  track->callback([&action, t] { action = [t] { return RunTrack(*t); }; });
}

}  // namespace identune::cli
