#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fit_structure.h"

namespace identune::ident::fitting {

double InitialLevel(InitialCondition initial, const IoData& data, double K, double offset) {
  switch (initial) {
    case InitialCondition::kRest:
      return 0.0;
    case InitialCondition::kSteady:
      return data.u().front();
    case InitialCondition::kEstimate: {
      // Whichever of rest and steady the first output samples agree with.
      const std::size_t head = std::min<std::size_t>(10, data.size());
      double y0 = 0.0;
      for (std::size_t k = 0; k < head; ++k) y0 += data.y()[k] / static_cast<double>(head);
      y0 -= offset;
      return std::abs(y0 - K * data.u().front()) < std::abs(y0) ? data.u().front() : 0.0;
    }
  }
  return 0.0;
}

std::vector<Start> ScanDelays(const std::vector<IoData>& experiments,
                              const std::vector<std::size_t>& counts, int max_delay_samples,
                              InitialCondition initial) {
  const int step = std::max(1, (max_delay_samples + kScanMaxCandidates - 1) / kScanMaxCandidates);
  const Eigen::Index columns = 2 + static_cast<Eigen::Index>(experiments.size());
  const double Ts = experiments.front().Ts();
  std::vector<Start> candidates;
  Eigen::MatrixXd normal(columns, columns);
  Eigen::VectorXd rhs(columns);
  for (int d = 0; d <= max_delay_samples; d += step) {
    normal.setZero();
    rhs.setZero();
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const auto& u = experiments[e].u();
      const auto& y = experiments[e].y();
      const Eigen::Index c = 2 + static_cast<Eigen::Index>(e);
      for (std::size_t k = 1; k < counts[e]; ++k) {
        const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) - 1 - d;
        const double yk1 = y[k - 1];
        const double uj = j < 0 ? u.front() : u[static_cast<std::size_t>(j)];
        normal(0, 0) += yk1 * yk1;
        normal(0, 1) += yk1 * uj;
        normal(1, 1) += uj * uj;
        normal(0, c) += yk1;
        normal(1, c) += uj;
        normal(c, c) += 1.0;
        rhs(0) += yk1 * y[k];
        rhs(1) += uj * y[k];
        rhs(c) += y[k];
      }
    }
    const Eigen::VectorXd theta = normal.selfadjointView<Eigen::Upper>().ldlt().solve(rhs);
    const double a = std::clamp(theta(0), 1e-6, 1.0 - 1e-6);
    const double tau = -Ts / std::log(a);
    const double K = theta(1) / (1.0 - a);
    if (!std::isfinite(K) || !std::isfinite(tau) || K == 0.0) continue;
    Start start;
    start.dynamics = structures::FirstOrderLag::Dynamics(K, tau, static_cast<double>(d));
    start.cost = 0.0;
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const double offset = theta(2 + static_cast<Eigen::Index>(e)) / (1.0 - a);
      std::array<double, kExperimentSize> block{};
      block[kLevel] = InitialLevel(initial, experiments[e], K, offset);
      block[kOffset] = offset;
      start.experiments.push_back(block);
      start.cost += SumSquares<structures::FirstOrderLag>(start.dynamics.data(), block.data(),
                                                          experiments[e], counts[e]);
    }
    if (std::isfinite(start.cost)) candidates.push_back(std::move(start));
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Start& x, const Start& y) { return x.cost < y.cost; });
  if (candidates.size() > kStartsRefined) candidates.resize(kStartsRefined);
  return candidates;
}

std::vector<std::array<double, kExperimentSize>> Blocks(const ProcessFit& fit) {
  std::vector<std::array<double, kExperimentSize>> blocks;
  for (const ExperimentFit& e : fit.experiments) {
    std::array<double, kExperimentSize> block{};
    block[kLevel] = e.initial_input_level;
    block[kOffset] = e.output_offset;
    blocks.push_back(block);
  }
  return blocks;
}

std::vector<Start> ScanIntegrating(const std::vector<IoData>& experiments,
                                   const std::vector<std::size_t>& counts, int max_delay_samples) {
  using Root = structures::IntegratorOnly;
  const int step = std::max(1, (max_delay_samples + kScanMaxCandidates - 1) / kScanMaxCandidates);
  const double Ts = experiments.front().Ts();
  std::vector<Start> candidates;
  for (int d = 0; d <= max_delay_samples; d += step) {
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const auto& u = experiments[e].u();
      const auto& y = experiments[e].y();
      for (std::size_t k = 1; k < counts[e]; ++k) {
        const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) - 1 - d;
        if (j < 0) continue;  // the pre-record input is u0 itself: no information
        const double uj = u[static_cast<std::size_t>(j)];
        const double dy = y[k] - y[k - 1];
        normal(0, 0) += uj * uj;
        normal(0, 1) += uj;
        normal(1, 1) += 1.0;
        rhs(0) += uj * dy;
        rhs(1) += dy;
      }
    }
    normal(1, 0) = normal(0, 1);
    const Eigen::Vector2d beta = normal.ldlt().solve(rhs);
    const double K = beta(0) / Ts;
    const double u0 = -beta(1) / beta(0);
    if (!std::isfinite(K) || !std::isfinite(u0) || K == 0.0) continue;
    Start start;
    start.dynamics = Root::Dynamics(K, static_cast<double>(d), u0);
    start.cost = 0.0;
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      double mean = 0.0;
      Root::Simulate(start.dynamics.data(), 0.0, 0.0, experiments[e].u().data(), counts[e], Ts,
                     [&](std::size_t k, double model) { mean += experiments[e].y()[k] - model; });
      std::array<double, kExperimentSize> block{};
      block[kLevel] = 0.0;
      block[kOffset] = mean / static_cast<double>(counts[e]);
      start.experiments.push_back(block);
      start.cost +=
          SumSquares<Root>(start.dynamics.data(), block.data(), experiments[e], counts[e]);
    }
    if (std::isfinite(start.cost)) candidates.push_back(std::move(start));
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Start& x, const Start& y) { return x.cost < y.cost; });
  if (candidates.size() > kStartsRefined) candidates.resize(kStartsRefined);
  return candidates;
}

bool RankDeficient(const Eigen::MatrixXd& jacobian, double min_reciprocal_condition_number) {
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& singular = svd.singularValues();
  const double min_ratio = std::sqrt(min_reciprocal_condition_number);
  for (Eigen::Index i = 0; i < singular.size(); ++i) {
    if (singular[i] / singular[0] < min_ratio) return true;
  }
  return false;
}

std::pair<double, double> InputRange(const std::vector<IoData>& experiments,
                                     std::optional<std::size_t> samples) {
  double u_min = std::numeric_limits<double>::infinity();
  double u_max = -u_min;
  for (const IoData& data : experiments) {
    const std::size_t count = std::min(samples.value_or(data.size()), data.size());
    const auto [lo, hi] = std::minmax_element(data.u().begin(), data.u().begin() + count);
    u_min = std::min(u_min, *lo);
    u_max = std::max(u_max, *hi);
  }
  return {u_min, u_max};
}

const char* InitialName(InitialCondition initial) {
  switch (initial) {
    case InitialCondition::kEstimate:
      return "estimate";
    case InitialCondition::kSteady:
      return "steady";
    case InitialCondition::kRest:
      return "rest";
  }
  return "?";
}

double SlowestTimeConstant(const analysis::ProcessModel& model) {
  double slowest = 0.0;
  for (const auto& pole : model.ToTransferFunction().Poles()) {
    slowest = std::max(slowest, 1.0 / std::max(1e-300, -pole.real()));
  }
  return slowest;
}

std::string StartsSettled(const std::vector<IoData>& experiments, double tau_s) {
  double shortest_hold_s = std::numeric_limits<double>::infinity();
  for (const IoData& data : experiments) {
    const std::vector<double>& u = data.u();
    const std::vector<double>& y = data.y();
    const auto hold = static_cast<std::size_t>(
        std::find_if(u.begin(), u.end(), [&](double v) { return v != u.front(); }) - u.begin());
    const double hold_s = static_cast<double>(hold) * data.Ts();
    if (hold < kMinSettledSamples || hold_s < tau_s) return {};
    // Least-squares line over k = 0 .. hold-1.
    const auto n = static_cast<double>(hold);
    const double k_mean = (n - 1.0) / 2.0;
    double y_mean = 0.0;
    for (std::size_t k = 0; k < hold; ++k) y_mean += y[k] / n;
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t k = 0; k < hold; ++k) {
      sxx += (static_cast<double>(k) - k_mean) * (static_cast<double>(k) - k_mean);
      sxy += (static_cast<double>(k) - k_mean) * (y[k] - y_mean);
    }
    const double slope = sxy / sxx;
    double ssr = 0.0;
    for (std::size_t k = 0; k < hold; ++k) {
      const double r = y[k] - y_mean - slope * (static_cast<double>(k) - k_mean);
      ssr += r * r;
    }
    const double change = std::abs(slope) * (n - 1.0);
    const double change_se = std::sqrt(ssr / (n - 2.0) / sxx) * (n - 1.0);
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    if (change > kFlatStandardErrors * change_se && change > kFlatShareOfRange * (*hi - *lo)) {
      return {};
    }
    shortest_hold_s = std::min(shortest_hold_s, hold_s);
  }
  return fmt::format(
      "the record{} start{} settled: the input held and the output flat for the first {:.3g} s, "
      "at least the slowest time constant {:.3g} s",
      experiments.size() > 1 ? "s" : "", experiments.size() > 1 ? "" : "s", shortest_hold_s, tau_s);
}

std::string EstimateUnpaid(double ssr_estimate, double ssr_fixed, std::size_t samples,
                           std::size_t experiments) {
  const auto n = static_cast<double>(samples);
  const double penalty = static_cast<double>(experiments) * std::log(n);
  const double gain = ssr_estimate > 0.0 ? n * std::log(ssr_fixed / ssr_estimate)
                      : ssr_fixed > 0.0  ? std::numeric_limits<double>::infinity()
                                         : 0.0;
  if (gain > penalty) return {};
  return fmt::format(
      "the estimated level does not pay for its {} parameter{} (BIC gain {:.3g}, penalty {:.3g})",
      experiments, experiments > 1 ? "s" : "", gain, penalty);
}

FitTermination TerminationOf(ceres::TerminationType type) {
  switch (type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      return FitTermination::kConvergence;
    case ceres::NO_CONVERGENCE:
      return FitTermination::kNoConvergence;
    case ceres::FAILURE:
    case ceres::USER_FAILURE:
      return FitTermination::kFailure;
  }
  return FitTermination::kFailure;
}

ProcessFit NoStart() {
  ProcessFit fit;
  fit.termination = FitTermination::kNoStart;
  fit.message = "the deadtime scan found no usable start";
  return fit;
}

}  // namespace identune::ident::fitting
