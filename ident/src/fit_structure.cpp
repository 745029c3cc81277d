#include "fit_structure.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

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

std::optional<Start> DelayStart(const std::vector<IoData>& experiments,
                                const std::vector<std::size_t>& counts, int d,
                                InitialCondition initial) {
  const Eigen::Index columns = 2 + static_cast<Eigen::Index>(experiments.size());
  const double Ts = experiments.front().Ts();
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(columns, columns);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(columns);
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
  if (!std::isfinite(K) || !std::isfinite(tau) || K == 0.0) return std::nullopt;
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
  if (!std::isfinite(start.cost)) return std::nullopt;
  return start;
}

std::optional<Start> IntegratorStart(const std::vector<IoData>& experiments,
                                     const std::vector<std::size_t>& counts, int d) {
  using Root = structures::IntegratorOnly;
  const double Ts = experiments.front().Ts();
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
  if (!std::isfinite(K) || !std::isfinite(u0) || K == 0.0) return std::nullopt;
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
    start.cost += SumSquares<Root>(start.dynamics.data(), block.data(), experiments[e], counts[e]);
  }
  if (!std::isfinite(start.cost)) return std::nullopt;
  return start;
}

namespace {

// The first `blocks` means of `factor` consecutive samples of each signal: an anti-alias
// filter (the mean's response has its first null at the new sampling rate) and a resampling
// in one, under which a delay of d samples becomes d / factor.
void BlockMeans(const IoData& data, std::size_t blocks, int factor, std::vector<double>& u,
                std::vector<double>& y) {
  const auto q = static_cast<std::size_t>(factor);
  u.assign(blocks, 0.0);
  y.assign(blocks, 0.0);
  for (std::size_t b = 0; b < blocks; ++b) {
    double su = 0.0, sy = 0.0;
    for (std::size_t k = b * q; k < (b + 1) * q; ++k) {
      su += data.u()[k];
      sy += data.y()[k];
    }
    u[b] = su / static_cast<double>(q);
    y[b] = sy / static_cast<double>(q);
  }
}

struct BlockRecord {
  std::vector<double> u, y;
};

// The simulation error of the first-order ARX y[k] = a y[k-1] + b0 u[k-d] + b1 u[k-1-d] + c_e
// (with an integrator: y[k] - y[k-1] = b0 u[k-d] + b1 u[k-1-d] + c_e) fitted to block means,
// simulated from each record's first value. Unlike the ZOH model of the full-rate scan, the
// term in u[k-d] lets the output follow its own block: a plant whose deadtime and time
// constants are shorter than a block responds within it, and the ZOH model's own sample of
// delay would then be a whole block. b0 and b1 share a fractional delay between them.
double BlockDelayCost(const std::vector<BlockRecord>& records, int d, bool integrating) {
  const Eigen::Index lagged = integrating ? 0 : 1;
  const Eigen::Index columns = lagged + 2 + static_cast<Eigen::Index>(records.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(columns, columns);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(columns);
  Eigen::VectorXd phi(columns);
  auto input = [d](const std::vector<double>& u, std::size_t k, int extra) {
    const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) - d - extra;
    return j < 0 ? u.front() : u[static_cast<std::size_t>(j)];
  };
  for (std::size_t e = 0; e < records.size(); ++e) {
    const auto& [u, y] = records[e];
    for (std::size_t k = 1; k < y.size(); ++k) {
      phi.setZero();
      if (!integrating) phi(0) = y[k - 1];
      phi(lagged) = input(u, k, 0);
      phi(lagged + 1) = input(u, k, 1);
      phi(lagged + 2 + static_cast<Eigen::Index>(e)) = 1.0;
      const double target = integrating ? y[k] - y[k - 1] : y[k];
      normal.selfadjointView<Eigen::Upper>().rankUpdate(phi);
      rhs += phi * target;
    }
  }
  const Eigen::VectorXd beta = normal.selfadjointView<Eigen::Upper>().ldlt().solve(rhs);
  const double a = integrating ? 1.0 : beta(0);
  if (!beta.allFinite() || (!integrating && std::abs(a) >= 1.0)) {
    return std::numeric_limits<double>::infinity();
  }
  double cost = 0.0;
  for (std::size_t e = 0; e < records.size(); ++e) {
    const auto& [u, y] = records[e];
    const double c = beta(lagged + 2 + static_cast<Eigen::Index>(e));
    double model = y.front();
    for (std::size_t k = 1; k < y.size(); ++k) {
      model = a * model + beta(lagged) * input(u, k, 0) + beta(lagged + 1) * input(u, k, 1) + c;
      cost += (y[k] - model) * (y[k] - model);
    }
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

}  // namespace

std::vector<std::vector<int>> CandidateDelays(const std::vector<IoData>& experiments,
                                              const std::vector<std::size_t>& counts,
                                              int max_delay_samples, bool integrating) {
  std::vector<int> delays;
  auto every_delay = [&] {
    std::vector<int> all(static_cast<std::size_t>(max_delay_samples) + 1);
    std::iota(all.begin(), all.end(), 0);
    return std::vector<std::vector<int>>{std::move(all)};
  };
  if (max_delay_samples <= kScanMaxCandidates) return every_delay();
  int factor = (max_delay_samples + kScanMaxCandidates - 1) / kScanMaxCandidates;
  for (int d = 0; d <= max_delay_samples; d += factor) delays.push_back(d);
  std::vector<BlockRecord> records(experiments.size());
  while (true) {
    // This level's delays (multiples of `factor`) scored on the records' block means.
    const int reach = delays.back() / factor + 1;
    bool scored = true;
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const std::size_t blocks =
          std::min(counts[e] / static_cast<std::size_t>(factor),
                   std::max(kCoarseSamples, 4 * static_cast<std::size_t>(reach)));
      scored = scored && blocks >= IoData::kMinSamples + static_cast<std::size_t>(reach);
      BlockMeans(experiments[e], blocks, factor, records[e].u, records[e].y);
    }
    std::vector<double> costs(delays.size(), std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < delays.size() && scored; ++i) {
      costs[i] = BlockDelayCost(records, delays[i] / factor, integrating);
    }
    // The kScanLevelKept best local minima (over the scanned delays, in order) go on.
    std::vector<std::size_t> minima;
    for (std::size_t i = 0; i < delays.size(); ++i) {
      const bool left = i == 0 || costs[i] <= costs[i - 1];
      const bool right = i + 1 == delays.size() || costs[i] <= costs[i + 1];
      if (std::isfinite(costs[i]) && left && right) minima.push_back(i);
    }
    std::stable_sort(minima.begin(), minima.end(),
                     [&](std::size_t x, std::size_t y) { return costs[x] < costs[y]; });
    if (minima.size() > kScanLevelKept) minima.resize(kScanLevelKept);
    // A minimum far worse than the best is no rival (and a far one would lengthen the
    // records the next levels are scored on).
    if (!minima.empty()) {
      const double limit = kScanLevelRivalRatio * costs[minima.front()];
      std::erase_if(minima, [&](std::size_t i) { return costs[i] > limit; });
    }
    // Nothing scored (too short a record at this rate): every whole delay is scanned.
    if (minima.empty()) return every_delay();
    // The next level: every multiple of the finer factor within a step of each kept delay;
    // at the last, each kept delay's window stays apart (BestStarts takes one from each).
    const int finer =
        factor > kScanLevelRatio ? (factor + kScanLevelRatio - 1) / kScanLevelRatio : 1;
    std::vector<std::vector<int>> windows;
    std::vector<int> next;
    for (const std::size_t i : minima) {
      const int low = std::max(0, delays[i] - factor);
      const int high = std::min(max_delay_samples, delays[i] + factor);
      std::vector<int> window;
      for (int d = (low + finer - 1) / finer * finer; d <= high; d += finer) window.push_back(d);
      next.insert(next.end(), window.begin(), window.end());
      windows.push_back(std::move(window));
    }
    if (finer == 1) return windows;
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    delays = std::move(next);
    factor = finer;
  }
}

std::vector<Start> BestStarts(const std::vector<std::vector<int>>& windows,
                              const std::function<std::optional<Start>(int)>& start_at) {
  // Every delay once (windows may overlap), in order; each window's best, by cost; then the
  // best of the rest until kStartsRefined.
  std::map<int, std::optional<Start>> scored;
  for (const std::vector<int>& window : windows) {
    for (const int d : window) {
      if (!scored.contains(d)) scored.emplace(d, start_at(d));
    }
  }
  auto cheaper = [](const Start& x, const Start& y) { return x.cost < y.cost; };
  std::vector<Start> best;
  std::set<int> taken;
  for (const std::vector<int>& window : windows) {
    const Start* in_window = nullptr;
    int at = 0;
    for (const int d : window) {
      const std::optional<Start>& start = scored.at(d);
      if (start && (in_window == nullptr || cheaper(*start, *in_window))) {
        in_window = &*start;
        at = d;
      }
    }
    if (in_window != nullptr && taken.insert(at).second) best.push_back(*in_window);
  }
  std::stable_sort(best.begin(), best.end(), cheaper);
  if (best.size() > kStartsRefined) best.resize(kStartsRefined);
  std::vector<Start> rest;
  for (auto& [d, start] : scored) {
    if (start && !taken.contains(d)) rest.push_back(std::move(*start));
  }
  std::stable_sort(rest.begin(), rest.end(), cheaper);
  for (Start& start : rest) {
    if (best.size() >= kStartsRefined) break;
    best.push_back(std::move(start));
  }
  std::stable_sort(best.begin(), best.end(), cheaper);
  return best;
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
