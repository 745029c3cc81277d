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

namespace {

// r = R x with R^T R = J^T J: the same normal matrix as the output-error problem in a few
// rows instead of one per sample. ceres::Covariance on this problem computes exactly the
// covariance of the full one ((J^T J)^-1, through the same manifolds) while needing memory
// for a p x p matrix rather than the several dense copies of a 10^6-row Jacobian it would
// make there.
class NormalEquationResidual final : public ceres::CostFunction {
 public:
  NormalEquationResidual(Eigen::MatrixXd root, std::vector<int> block_sizes)
      : root_(std::move(root)) {
    set_num_residuals(static_cast<int>(root_.rows()));
    *mutable_parameter_block_sizes() = std::move(block_sizes);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const auto& sizes = parameter_block_sizes();
    Eigen::Index column = 0;
    Eigen::Map<Eigen::VectorXd> r(residuals, root_.rows());
    r.setZero();
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      const Eigen::Map<const Eigen::VectorXd> x(parameters[b], sizes[b]);
      r += root_.middleCols(column, sizes[b]) * x;
      if (jacobians != nullptr && jacobians[b] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            jacobians[b], root_.rows(), sizes[b]) = root_.middleCols(column, sizes[b]);
      }
      column += sizes[b];
    }
    return true;
  }

 private:
  Eigen::MatrixXd root_;
};

// The optimum's own test, for a solve that its iteration or work bound stopped: the
// Gauss-Newton step from the point, dx = -(J^T J)^-1 J^T r over the free columns, measured
// in standard deviations of the estimate, sqrt(dx' J^T J dx / s^2) = sqrt(g' H^-1 g / s^2)
// with s^2 = SSR / (N - p). Below kConvergedStepSd every parameter is within that share of
// its standard deviation of where the linearised problem puts the optimum: moving on
// changes nothing the data can tell, and the fit is converged. A parameter at a bound of
// its box (a deadtime at 0 or at the end of the range, a pole at its cap) is held there, not
// counted; a deadtime at a whole sample, where the fractional delay's derivative jumps (a
// kink: the one-sided derivative is not zero at the optimum), is held too when the test
// fails with it free. Sets the summary's termination and message.
void JudgeConvergence(const Eigen::MatrixXd& normal, const Eigen::VectorXd& gradient,
                      double squares, const std::vector<Eigen::Index>& free_columns,
                      const std::vector<structures::Bound>& bounds, int dynamics_size,
                      int delay_index, Refined& refined) {
  const std::vector<double>& dynamics = refined.parameters.dynamics;
  auto at_bound = [&](Eigen::Index c) {
    for (const structures::Bound& b : bounds) {
      if (b.index != c) continue;
      const double x = dynamics[static_cast<std::size_t>(c)];
      const double tolerance = 1e-9 * std::max(1.0, std::abs(x));
      if (std::abs(x - b.lower) <= tolerance || std::abs(x - b.upper) <= tolerance) return true;
    }
    return false;
  };
  auto step_sd = [&](bool hold_delay) {
    std::vector<Eigen::Index> used;
    for (const Eigen::Index c : free_columns) {
      if (c < dynamics_size && at_bound(c)) continue;
      if (hold_delay && c == delay_index) continue;
      used.push_back(c);
    }
    const Eigen::MatrixXd h = normal(used, used);
    const Eigen::VectorXd g = gradient(used);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> solve(h);
    return std::sqrt(std::max(0.0, g.dot(solve.solve(g))));
  };
  const double dof =
      std::max(1.0, refined.residual_count - static_cast<double>(free_columns.size()));
  const double sd = std::sqrt(squares / dof);
  if (!(sd > 0.0)) return;
  double length = step_sd(false) / sd;
  const double delay = dynamics[static_cast<std::size_t>(delay_index)];
  if (!(length < kConvergedStepSd) && std::abs(delay - std::round(delay)) < 1e-6) {
    length = step_sd(true) / sd;
  }
  if (length < kConvergedStepSd) {
    refined.summary.termination = FitTermination::kConvergence;
    refined.summary.message = fmt::format(
        "{} The point is an optimum: the Gauss-Newton step left is {:.2g} standard "
        "deviations.",
        refined.summary.message, length);
  } else {
    refined.summary.message = fmt::format(
        "{} The point is not an optimum yet: the Gauss-Newton step left is {:.2g} standard "
        "deviations (converged below {}).",
        refined.summary.message, length, kConvergedStepSd);
  }
}

// Implausible estimated start: the slowest time constant longer than the record, or a
// pre-record level far outside the recorded input range.
std::string Implausibility(const Refined& refined, const Refined* fixed,
                           const std::vector<IoData>& experiments, const StructureView& structure) {
  const analysis::ProcessModel model = structure.model(refined.parameters.dynamics.data());
  const auto gain = static_cast<std::size_t>(structure.gain_index);
  const double K = refined.parameters.dynamics[gain];
  if (fixed != nullptr && K * fixed->parameters.dynamics[gain] < 0.0) {
    return fmt::format(
        "the estimated level needs a static gain of {:.3g}, of the opposite sign "
        "to the {:.3g} of the fixed hypothesis",
        K, fixed->parameters.dynamics[gain]);
  }
  const double slowest = SlowestTimeConstant(model);
  if (slowest > experiments.front().duration_s()) {
    return fmt::format(
        "the estimated level needs a time constant of {:.3g} s, longer than the record", slowest);
  }
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const auto [lo, hi] = std::minmax_element(experiments[e].u().begin(), experiments[e].u().end());
    const double range = *hi - *lo;
    const double level = refined.parameters.experiments[e][kLevel];
    if (level < *lo - range || level > *hi + range) {
      return fmt::format("the estimated pre-record level {:.3g} lies far outside the input range",
                         level);
    }
  }
  return {};
}

}  // namespace

SolveSummary StreamedLevenbergMarquardt(const StreamedCriterion& criterion, Start& parameters,
                                        const std::vector<InitialCondition>& initial,
                                        const std::vector<structures::Bound>& bounds,
                                        int max_iterations) {
  const int P = criterion.dynamics_size;
  // The free columns: the dynamics, each offset, the estimated levels.
  std::vector<Eigen::Index> free;
  for (Eigen::Index c = 0; c < P; ++c) free.push_back(c);
  for (std::size_t e = 0; e < initial.size(); ++e) {
    const Eigen::Index at = P + kExperimentSize * static_cast<Eigen::Index>(e);
    if (initial[e] == InitialCondition::kEstimate) free.push_back(at + kLevel);
    free.push_back(at + kOffset);
  }
  const auto n = static_cast<Eigen::Index>(free.size());
  auto value = [&](Start& start, Eigen::Index column) -> double& {
    if (column < P) return start.dynamics[static_cast<std::size_t>(column)];
    const auto e = static_cast<std::size_t>((column - P) / kExperimentSize);
    return start.experiments[e][static_cast<std::size_t>((column - P) % kExperimentSize)];
  };
  const Eigen::Index columns = P + kExperimentSize * static_cast<Eigen::Index>(initial.size());
  Eigen::VectorXd lower =
      Eigen::VectorXd::Constant(columns, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd upper =
      Eigen::VectorXd::Constant(columns, std::numeric_limits<double>::infinity());
  for (const structures::Bound& bound : bounds) {
    lower(bound.index) = std::max(lower(bound.index), bound.lower);
    upper(bound.index) = std::min(upper(bound.index), bound.upper);
  }
  SolveSummary summary;
  summary.termination = FitTermination::kNoConvergence;
  summary.message = "Maximum number of iterations reached.";
  // Ceres' Levenberg-Marquardt strategy and its defaults: the trust region radius mu (the
  // damping is 1/mu), a step kept when the criterion falls by at least kMinRelativeDecrease
  // of what the linearised model predicts (a kink of the cost, where the model promises
  // more than the cost gives, shrinks the region instead of crawling along it).
  constexpr double kMinRelativeDecrease = 1e-3;
  constexpr double kMinRadius = 1e-32;
  double radius = 1e4;
  double decrease_factor = 2.0;
  Eigen::VectorXd gradient;
  double cost = 0.0;
  Eigen::MatrixXd normal = criterion.normal(parameters, &gradient, &cost);
  summary.iterations = 1;
  if (!std::isfinite(cost)) {
    summary.termination = FitTermination::kFailure;
    summary.message = "The criterion is not finite at the start.";
    summary.final_cost = 0.5 * cost;
    summary.evaluations = 1;
    return summary;
  }
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n), x(n);
  auto gather = [&] {
    for (Eigen::Index i = 0; i < n; ++i) {
      g(i) = gradient(free[static_cast<std::size_t>(i)]);
      x(i) = value(parameters, free[static_cast<std::size_t>(i)]);
      for (Eigen::Index j = 0; j < n; ++j) {
        A(i, j) = normal(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)]);
      }
    }
  };
  gather();
  const Eigen::VectorXd low = lower(free), high = upper(free);
  auto gradient_converged = [&] {
    // The projected gradient: the change the box lets a unit step of -g make.
    const Eigen::VectorXd moved = (x - g).cwiseMax(low).cwiseMin(high);
    return (moved - x).lpNorm<Eigen::Infinity>() <= kGradientTolerance;
  };
  if (gradient_converged()) {
    summary.termination = FitTermination::kConvergence;
    summary.message = "Gradient tolerance reached.";
  }
  std::size_t evaluations = 1;
  while (summary.termination == FitTermination::kNoConvergence &&
         summary.iterations < max_iterations) {
    if (evaluations >= kMaxEvaluationsPerSolve) {
      summary.message =
          fmt::format("Work bound reached ({} evaluations of the cost).", evaluations);
      break;
    }
    Eigen::MatrixXd damped = A;
    for (Eigen::Index i = 0; i < n; ++i) damped(i, i) += std::clamp(A(i, i), 1e-6, 1e32) / radius;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(damped);
    Eigen::VectorXd step = ldlt.solve(-g);
    ++summary.iterations;
    bool kept = false;
    if (ldlt.info() == Eigen::Success && step.allFinite()) {
      const Eigen::VectorXd target = (x + step).cwiseMax(low).cwiseMin(high);
      step = target - x;
      if (step.norm() <= kParameterTolerance * (x.norm() + kParameterTolerance)) {
        summary.termination = FitTermination::kConvergence;
        summary.message = "Parameter tolerance reached.";
        break;
      }
      // The criterion is sum r^2: its linearisation falls by -(2 g.step + step' A step).
      const double predicted = -(2.0 * g.dot(step) + step.dot(A * step));
      Start trial = parameters;
      for (Eigen::Index i = 0; i < n; ++i) {
        value(trial, free[static_cast<std::size_t>(i)]) = target(i);
      }
      const double trial_cost = criterion.squares(trial);
      ++evaluations;
      const double rho = predicted > 0.0 ? (cost - trial_cost) / predicted : -1.0;
      if (std::isfinite(trial_cost) && rho > kMinRelativeDecrease) {
        kept = true;
        const double decrease = (cost - trial_cost) / cost;
        parameters = std::move(trial);
        radius /= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        decrease_factor = 2.0;
        if (decrease <= kFunctionTolerance) {
          cost = trial_cost;
          summary.termination = FitTermination::kConvergence;
          summary.message = "Function tolerance reached.";
          break;
        }
        normal = criterion.normal(parameters, &gradient, &cost);
        ++evaluations;
        gather();
        if (gradient_converged()) {
          summary.termination = FitTermination::kConvergence;
          summary.message = "Gradient tolerance reached.";
        }
      }
    }
    if (!kept) {
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      if (radius < kMinRadius) {
        summary.termination = FitTermination::kConvergence;
        summary.message = "Minimum trust region radius reached.";
      }
    }
  }
  summary.final_cost = 0.5 * cost;
  summary.evaluations = evaluations;
  return summary;
}

void FinalCovariance(const Eigen::MatrixXd& normal, const Eigen::VectorXd& gradient, double squares,
                     int P, int delay_index, const std::vector<InitialCondition>& initial,
                     const std::vector<structures::Bound>& bounds, Refined& refined) {
  std::vector<double>& dynamics = refined.parameters.dynamics;
  // R = Lambda^(1/2) V^T (symmetric eigendecomposition: defined for a singular matrix too,
  // which ceres::Covariance then reports as rank deficient).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const Eigen::VectorXd roots = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  Eigen::MatrixXd root = roots.asDiagonal() * eigen.eigenvectors().transpose();
  // One parameter block holding every parameter: Ceres orders blocks by address, and a
  // single block keeps the arithmetic, and so the result, the same from run to run.
  std::vector<double> all(dynamics.begin(), dynamics.end());
  std::vector<int> fixed;
  std::vector<Eigen::Index> free_columns;
  for (Eigen::Index c = 0; c < P; ++c) free_columns.push_back(c);
  for (std::size_t e = 0; e < initial.size(); ++e) {
    const auto& block = refined.parameters.experiments[e];
    const auto at = static_cast<Eigen::Index>(all.size());
    for (int i = 0; i < kExperimentSize; ++i) {
      const bool is_fixed = i == kLevel && initial[e] != InitialCondition::kEstimate;
      if (is_fixed) {
        fixed.push_back(static_cast<int>(at + i));
      } else {
        free_columns.push_back(at + i);
      }
    }
    all.insert(all.end(), block.begin(), block.end());
  }
  if (refined.summary.termination == FitTermination::kNoConvergence) {
    JudgeConvergence(normal, gradient, squares, free_columns, bounds, P, delay_index, refined);
  }
  refined.experiment_covariance.resize(initial.size());
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = 1;
  // Ceres' test in tangent space (the fixed levels' columns dropped), made here first; a
  // matrix that passes it is never truncated (null_space_rank -1 only silences the test).
  if (RankDeficient(root(Eigen::all, free_columns),
                    covariance_options.min_reciprocal_condition_number)) {
    return;
  }
  covariance_options.null_space_rank = -1;
  ceres::Problem compact;
  compact.AddResidualBlock(
      new NormalEquationResidual(std::move(root), {static_cast<int>(all.size())}), nullptr,
      all.data());
  if (!fixed.empty()) {
    compact.SetManifold(all.data(), new ceres::SubsetManifold(static_cast<int>(all.size()), fixed));
  }

  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{all.data(), all.data()}};
  if (covariance.Compute(blocks, &compact)) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(all.size(),
                                                                             all.size());
    covariance.GetCovarianceBlock(all.data(), all.data(), c.data());
    refined.dynamics_covariance = c.topLeftCorner(P, P);
    for (std::size_t e = 0; e < initial.size(); ++e) {
      const Eigen::Index at = P + kExperimentSize * static_cast<Eigen::Index>(e);
      refined.experiment_covariance[e] = c.block<kExperimentSize, kExperimentSize>(at, at);
    }
  }
}

void Report(const structures::Reported& reported, std::span<const std::string_view> names,
            const std::optional<Eigen::MatrixXd>& covariance, double variance, ProcessFit& fit) {
  const auto count = static_cast<Eigen::Index>(reported.values.size());
  for (Eigen::Index i = 0; i < count; ++i) {
    fit.parameters.push_back({std::string(names[static_cast<std::size_t>(i)]),
                              reported.values[static_cast<std::size_t>(i)],
                              {}});
  }
  if (!covariance) return;
  const Eigen::MatrixXd& jacobian = reported.jacobian;
  const Eigen::MatrixXd matrix = jacobian * *covariance * jacobian.transpose() * variance;
  for (Eigen::Index i = 0; i < count; ++i) {
    const double v = matrix(i, i);
    if (std::isfinite(v) && v >= 0.0) {
      fit.parameters[static_cast<std::size_t>(i)].stddev = std::sqrt(v);
    }
  }
  if (!matrix.allFinite()) return;
  fit.covariance.assign(static_cast<std::size_t>(count), {});
  for (Eigen::Index i = 0; i < count; ++i) {
    for (Eigen::Index j = 0; j < count; ++j) {
      fit.covariance[static_cast<std::size_t>(i)].push_back(matrix(i, j));
    }
  }
}

InitialChoice ChooseInitialCondition(const std::vector<IoData>& experiments,
                                     const std::vector<std::size_t>& counts,
                                     const std::vector<std::size_t>& coarse,
                                     const std::vector<InitialCondition>& hypotheses,
                                     const std::vector<Outcome>& outcomes,
                                     const StructureView& structure) {
  std::size_t chosen = 0;
  const auto cost = [&](std::size_t i) {
    return outcomes[i].valid ? outcomes[i].refined.parameters.cost
                             : std::numeric_limits<double>::infinity();
  };
  std::string initial_condition_note;
  if (hypotheses.size() > 1) {
    // Slots: estimate, rest, steady (ChooseInitialCondition).
    std::size_t samples = 0;
    for (const std::size_t c : coarse) samples += c;
    const std::size_t fixed = cost(2) < cost(1) ? 2 : 1;
    const Refined* fixed_fit = outcomes[fixed].valid ? &outcomes[fixed].refined : nullptr;
    const std::string ssr =
        fmt::format("SSR estimate {:.4g}, rest {:.4g}, steady {:.4g} on {} samples", cost(0),
                    cost(1), cost(2), samples);
    std::string settled;
    if (fixed_fit != nullptr) {
      const analysis::ProcessModel model = structure.model(fixed_fit->parameters.dynamics.data());
      settled = StartsSettled(experiments, SlowestTimeConstant(model));
    }
    // Settled, the start is rest or the steady state of u[0], whichever fits: a flat start
    // under a non-zero u[0] is a steady state, or rest with the input still in the deadtime.
    if (!settled.empty() && fixed_fit != nullptr) {
      chosen = fixed;
      initial_condition_note = fmt::format("initial condition '{}' used: {} ({})",
                                           InitialName(hypotheses[fixed]), settled, ssr);
    } else {
      std::string why = outcomes[0].valid
                            ? Implausibility(outcomes[0].refined, fixed_fit, experiments, structure)
                            : std::string("the scan found no start for it");
      if (why.empty() && fixed_fit != nullptr) {
        why = EstimateUnpaid(cost(0), cost(fixed), samples, experiments.size());
      }
      // Confirmed on the validation data (the samples after the estimation part), when
      // there are any: the estimate's model must not predict them worse than the fixed
      // hypothesis's. Both are the prefix solutions, simulated through the whole record.
      std::string validation;
      if (why.empty() && fixed_fit != nullptr) {
        double tail_estimate = 0.0, tail_fixed = 0.0;
        std::size_t tail_samples = 0;
        for (std::size_t e = 0; e < experiments.size(); ++e) {
          const std::size_t all = experiments[e].size();
          if (all == counts[e]) continue;
          tail_samples += all - counts[e];
          for (const auto& [tail, outcome] :
               {std::pair<double*, const Refined*>{&tail_estimate, &outcomes[0].refined},
                std::pair<double*, const Refined*>{&tail_fixed, fixed_fit}}) {
            const double* dynamics = outcome->parameters.dynamics.data();
            const double* block = outcome->parameters.experiments[e].data();
            *tail += structure.sum_squares(dynamics, block, experiments[e], all) -
                     structure.sum_squares(dynamics, block, experiments[e], counts[e]);
          }
        }
        if (tail_samples > 0) {
          validation =
              fmt::format("; validation SSR estimate {:.4g}, {} {:.4g} on {} samples",
                          tail_estimate, InitialName(hypotheses[fixed]), tail_fixed, tail_samples);
          if (!(tail_estimate <= tail_fixed)) {
            why = "the estimated level predicts the validation data worse" + validation;
            validation.clear();
          }
        }
      }
      if (why.empty()) {
        initial_condition_note =
            fmt::format("initial condition estimated: its BIC beats the fixed hypotheses' ({}{})",
                        ssr, validation);
      } else {
        chosen = fixed;
        initial_condition_note = fmt::format("initial condition '{}' used: {} ({})",
                                             InitialName(hypotheses[fixed]), why, ssr);
      }
    }
  } else {
    initial_condition_note =
        fmt::format("initial condition '{}'", InitialName(outcomes[0].initial.front()));
  }
  return {chosen, std::move(initial_condition_note)};
}

}  // namespace identune::ident::fitting
