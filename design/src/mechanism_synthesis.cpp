#include "identune/design/mechanism_synthesis.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>

#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "mechanism_kinematics.h"

namespace identune::design {
namespace {

constexpr std::array<const char*, 7> kNames = {"r1", "r2", "r3", "r4", "r5", "r6", "gamma_rad"};

// Eq. 4's residuals: the screw speed dphi/dq * input_rpm minus the target [rpm]. Returns
// false (Ceres refuses the step) where the linkage cannot be assembled.
struct SpeedResidual {
  const std::vector<SpeedTarget>* targets;
  double pitch_mm, input_rpm, sign;

  template <typename J>
  bool operator()(const J* x, J* residuals) const {
    const detail::Dimensions<J> m{x[0], x[1], x[2], x[3], x[4], x[5], x[6], pitch_mm};
    for (std::size_t i = 0; i < targets->size(); ++i) {
      const auto q = detail::Taylor2<J>::Variable(static_cast<J>((*targets)[i].q_rad));
      detail::Pose<detail::Taylor2<J>> pose{};
      if (!detail::SolvePose(m, q, sign, pose)) return false;
      residuals[i] =
          pose.phi.d * static_cast<J>(input_rpm) - static_cast<J>((*targets)[i].screw_rpm);
    }
    return true;
  }
};

MechanismDimensions FromVector(const std::array<double, 7>& x, const SynthesisOptions& o) {
  MechanismDimensions m;
  m.r1 = x[0];
  m.r2 = x[1];
  m.r3 = x[2];
  m.r4 = x[3];
  m.r5 = x[4];
  m.r6 = x[5];
  m.gamma_rad = x[6];
  m.pitch_mm = o.pitch_mm;
  m.other_branch = o.other_branch;
  return m;
}

}  // namespace

SynthesisResult SynthesizeMechanism(const std::vector<SpeedTarget>& targets,
                                    const SynthesisOptions& o) {
  ThrowIfInvalid(o);
  const std::size_t unknowns = o.gamma_bounds ? 7 : 6;
  if (targets.size() < unknowns) {
    throw InvalidInput(fmt::format("{} targets are fewer than the {} unknowns (r1..r6{})",
                                   targets.size(), unknowns, o.gamma_bounds ? ", gamma" : ""));
  }
  for (const SpeedTarget& t : targets) {
    if (!std::isfinite(t.q_rad) || !std::isfinite(t.screw_rpm)) {
      throw InvalidInput("a target angle or speed is not finite");
    }
  }
  std::array<double, 7> lower{}, upper{};
  for (std::size_t i = 0; i < 6; ++i) {
    lower[i] = o.bounds[i].lower;
    upper[i] = o.bounds[i].upper;
  }
  lower[6] = o.gamma_bounds ? o.gamma_bounds->lower : o.gamma_rad;
  upper[6] = o.gamma_bounds ? o.gamma_bounds->upper : o.gamma_rad;

  SynthesisResult best;
  best.sum_squared_rpm = std::numeric_limits<double>::infinity();
  analysis::Random random(o.seed);
  for (int start = 0; start < o.starts; ++start) {
    std::array<double, 7> x{};
    for (std::size_t i = 0; i < 7; ++i) x[i] = lower[i] + (upper[i] - lower[i]) * random.Uniform();
    const MechanismDimensions initial = FromVector(x, o);
    const double sign = detail::BranchSign(initial);
    SpeedResidual probe{&targets, o.pitch_mm, o.input_rpm, sign};
    std::vector<double> r(targets.size());
    if (!probe(x.data(), r.data())) continue;  // the start cannot be assembled: rejected

    ceres::Problem problem;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SpeedResidual, ceres::DYNAMIC, 7>(
                                 new SpeedResidual{&targets, o.pitch_mm, o.input_rpm, sign},
                                 static_cast<int>(targets.size())),
                             nullptr, x.data());
    for (int i = 0; i < 6; ++i) {
      problem.SetParameterLowerBound(x.data(), i, lower[static_cast<std::size_t>(i)]);
      problem.SetParameterUpperBound(x.data(), i, upper[static_cast<std::size_t>(i)]);
    }
    if (o.gamma_bounds) {
      problem.SetParameterLowerBound(x.data(), 6, lower[6]);
      problem.SetParameterUpperBound(x.data(), 6, upper[6]);
    } else {
      problem.SetManifold(x.data(), new ceres::SubsetManifold(7, {6}));
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 300;
    options.function_tolerance = 1e-15;
    options.gradient_tolerance = 1e-15;
    options.parameter_tolerance = 1e-15;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    ++best.feasible_starts;

    const MechanismDimensions m = FromVector(x, o);
    if (detail::BranchSign(m) != sign) continue;  // it slid onto the other branch
    const AssemblyCheck assembly = CheckAssembly(m);
    if (!assembly.assembles) continue;
    const double cost = 2.0 * summary.final_cost;
    if (cost < best.sum_squared_rpm) {
      best.found = true;
      best.dimensions = m;
      best.sum_squared_rpm = cost;
      best.assembly = assembly;
    }
  }
  if (!best.found) {
    best.message = fmt::format(
        "no start of {} gave a linkage that assembles over the whole revolution ({} could be "
        "assembled at the target angles); widen the bounds or check the targets",
        o.starts, best.feasible_starts);
    return best;
  }
  const MechanismDimensions& m = best.dimensions;
  const std::array<double, 7> x = {m.r1, m.r2, m.r3, m.r4, m.r5, m.r6, m.gamma_rad};
  for (std::size_t i = 0; i < unknowns; ++i) {
    const double tolerance = 1e-6 * (upper[i] - lower[i]);
    if (x[i] <= lower[i] + tolerance) {
      best.active_bounds.push_back(fmt::format("{} at its lower bound {}", kNames[i], lower[i]));
    }
    if (x[i] >= upper[i] - tolerance) {
      best.active_bounds.push_back(fmt::format("{} at its upper bound {}", kNames[i], upper[i]));
    }
  }
  for (const SpeedTarget& t : targets) {
    const auto s = EvaluateMechanism(m, t.q_rad, 1.0);
    const double rpm = s->dphi_dq * o.input_rpm;
    const double scale = std::max(std::abs(t.screw_rpm), 1e-300);
    best.max_relative_error =
        std::max(best.max_relative_error, std::abs(rpm - t.screw_rpm) / scale);
  }
  return best;
}

}  // namespace identune::design
