// The output-error fit of one structure (private to ident), written once against the
// structure interface of model_structures.h: the cost and its Jacobian, the starts (the
// root's deadtime scan, the lifts from a seed structure), the Ceres refinement with its
// covariance, and FitStructure, which runs them for the initial-condition hypotheses. The
// procedure is described in process_fit.h. Nothing here names a structure family: where
// the fit depends on the structure beyond its parameters and simulation (its starts, its
// deadtime search, its initial-condition hypotheses), it calls the structure's hooks.
//
// A template header so that the structures' instantiations can be spread over several
// translation units (process_fit.cpp: the nine linear structures; process_fit_deadzone*.cpp:
// the same behind a dead zone), which compile side by side, and so that a structure
// defined elsewhere (a test's) can be fitted. What does not depend on the structure is
// compiled once in fit_structure.cpp: the scans' regressions, the streamed
// Levenberg-Marquardt iteration (StreamedLevenbergMarquardt), the final stage's convergence
// test and covariance (FinalCovariance), the report (Report) and the choice of the initial
// condition (ChooseInitialCondition); the structure reaches them through callbacks.
#pragma once

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "fit_start.h"
#include "identune/analysis/error.h"
#include "identune/ident/io_data.h"
#include "identune/ident/process_fit.h"
#include "model_structures.h"

namespace identune::ident::fitting {

constexpr double kDefaultDelayFraction = 0.2;  // of the shortest estimation record
constexpr int kScanMaxCandidates = 200;        // delays scored per level of the scan
constexpr int kScanLevelRatio = 8;             // decimation factor between scan levels
constexpr std::size_t kScanLevelKept = 3;      // local minima a scan level passes on,
constexpr double kScanLevelRivalRatio = 2.0;   // those within this ratio of the best cost
// Starts and initial-condition hypotheses are compared on a prefix of each record of at
// least this many samples; only the winner is refined on the whole record. From a start
// that close the full problem converges in a few iterations, so a long record costs a few
// full Jacobians rather than dozens per start.
constexpr std::size_t kCoarseSamples = 5000;
constexpr double kPoleLimitOverNyquist = 10.0;
constexpr std::size_t kStageGrowth = 10;  // prefix growth between refinement stages
constexpr int kFinalMaxIterations = 50;   // from the coarse optimum, a few are usually enough
// The work bound of one solve: at most this many evaluations of its cost (each one
// simulation of the records it is solved on; with the Jacobian, one dual-number one).
// Levenberg-Marquardt needs one or two per iteration; the rest is a trial point that
// fails again and again (a flat valley, a projected line search along a bound). So a fit
// costs at most kMaxEvaluationsPerSolve simulations of its prefix per start and per
// biproper deadtime move, and as many of the whole record per stage: bounded by a
// multiple of the record's length whatever its start, however badly it goes.
constexpr std::size_t kMaxEvaluationsPerSolve = ident::kMaxEvaluationsPerSolve;
// The optimum's own test (ConvergedAt): a solve stopped by its iteration or evaluation
// limit is converged when the Gauss-Newton step that remains is shorter than this many
// standard deviations (the Mahalanobis length under the parameters' covariance).
constexpr double kConvergedStepSd = 0.1;
constexpr double kAdmissibleSlack = 1e6;  // Admissible: the caps' slack for derived coefficients
constexpr double kSlowestPoleOverNyquist = 1e-9;  // Admissible: the slowest stable pole

// ---------------------------------------------------------------------------------------
// Internal parameters: a dynamics block per structure (model_structures.h), one block
// per experiment [u_pre, offset] (fit_start.h).

struct LossShape {
  RobustLoss loss = RobustLoss::kNone;
  double scale = 1.0;
};

// r -> sign(r) sqrt(rho(r^2)), so that the sum of squares of the shaped residuals is the
// sum of rho: Ceres' loss functions act on whole residual blocks, and here one block is a
// whole simulated record.
template <typename T>
T Shape(const T& r, const LossShape& shape) {
  using std::abs;
  using std::log;
  using std::sqrt;
  const double delta = shape.scale;
  const double value = analysis::ScalarValue<T>::Of(r);
  switch (shape.loss) {
    case RobustLoss::kNone:
      return r;
    case RobustLoss::kHuber: {
      if (std::abs(value) <= delta) return r;
      const T shaped = sqrt(2.0 * delta * abs(r) - delta * delta);
      return value < 0 ? -shaped : shaped;
    }
    case RobustLoss::kCauchy: {
      if (std::abs(value) < 1e-8 * delta) return r;
      const T shaped = delta * sqrt(log(1.0 + (r * r) / (delta * delta)));
      return value < 0 ? -shaped : shaped;
    }
  }
  return r;
}

// Whether a trial point may be simulated: its parameters finite, its model formed, and
// every coefficient of its denominator within kAdmissibleSlack times the caps that the
// structures put on their raw coefficients (CoefficientCaps: those of N poles at
// kPoleLimitOverNyquist times the Nyquist frequency), also the coefficients the raw ones
// derive (the third order's a1 = a0/a2 + e^p grows without bound as a2 falls). Far beyond
// them the exponential of the discretisation needs hundreds of squarings of underflowing
// numbers (minutes per evaluation), and the response is that of no plant the data can
// show: such a point is a rejected step (the cost returns false to Ceres, an infinite
// criterion to the streamed solver), never a NaN residual. The slack costs at most 20
// squarings more and leaves every point the raw box admits, and its neighbours, alone.
template <typename Structure>
bool Admissible(const double* dynamics, double Ts) {
  for (int i = 0; i < Structure::kSize; ++i) {
    if (!std::isfinite(dynamics[i])) return false;
  }
  const double w_max = kPoleLimitOverNyquist * std::numbers::pi / Ts;
  try {
    const analysis::TransferFunction g = Structure::Model(dynamics, Ts).ToTransferFunction();
    const std::vector<double>& den = g.den();
    const int n = g.order();
    for (int i = 1; i <= n; ++i) {
      const double cap = kAdmissibleSlack * structures::Binomial(n, i) * std::pow(w_max, i);
      if (!(std::abs(den[static_cast<std::size_t>(i)]) <= cap)) return false;
    }
    // Started at a steady state: the slowest pole, at least den[n] / den[n - 1] (Sum 1/p_i =
    // den[n - 1] / den[n] for real poles), no slower than kSlowestPoleOverNyquist times the
    // Nyquist frequency. A slower one is an integrator within any record of fewer than 10^8
    // samples (the integrating structures describe it), and its steady state, which the
    // model's simulation from a held level needs, is singular in double precision.
    if (Structure::kStartsAtSteadyState &&
        !(den[static_cast<std::size_t>(n)] >=
          kSlowestPoleOverNyquist * std::numbers::pi / Ts * den[static_cast<std::size_t>(n - 1)])) {
      return false;
    }
    for (const double b : g.num()) {
      if (!std::isfinite(b)) return false;
    }
  } catch (const std::exception&) {
    return false;  // no model at this point (a parameter out of its domain)
  }
  return true;
}

// The output-error residuals of one experiment, r[k] = shape(y[k] - y_model[k]), with the
// Jacobian by forward-mode automatic differentiation (ceres::Jet) through the simulation.
// Written as a CostFunction rather than an AutoDiffCostFunction because that one would
// allocate an array of Jets the size of the record at every evaluation; here each sample's
// Jet goes straight into Ceres' own (reused) residual and Jacobian buffers.
template <typename Structure>
class OutputErrorCost final : public ceres::CostFunction {
 public:
  static constexpr int P = Structure::kSize;
  static constexpr int kBlocks = P + kExperimentSize;  // dual components: both blocks
  using Dual = ceres::Jet<double, kBlocks>;

  /// `evaluations`, when given, counts the evaluations (the solve's work bound); once it
  /// reaches kMaxEvaluationsPerSolve every evaluation fails unsimulated, which ends any inner
  /// search, and the solve's callback ends the solve.
  OutputErrorCost(const double* u, const double* y, std::size_t count, double Ts, LossShape shape,
                  std::size_t* evaluations = nullptr)
      : u_(u), y_(y), count_(count), Ts_(Ts), shape_(shape), evaluations_(evaluations) {
    set_num_residuals(static_cast<int>(count));
    mutable_parameter_block_sizes()->push_back(P);
    mutable_parameter_block_sizes()->push_back(kExperimentSize);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* dynamics_in = parameters[0];
    const double* experiment_in = parameters[1];
    if (evaluations_ != nullptr) {
      if (*evaluations_ >= kMaxEvaluationsPerSolve) return false;
      ++*evaluations_;
    }
    if (!Admissible<Structure>(dynamics_in, Ts_) || !std::isfinite(experiment_in[kLevel]) ||
        !std::isfinite(experiment_in[kOffset])) {
      return false;
    }
    bool finite = true;
    if (jacobians == nullptr) {
      Structure::Simulate(dynamics_in, experiment_in[kLevel], experiment_in[kOffset], u_, count_,
                          Ts_, [&](std::size_t k, double model) {
                            residuals[k] = Shape(y_[k] - model, shape_);
                            finite = finite && std::isfinite(residuals[k]);
                          });
      return finite;
    }
    SimulateDual(dynamics_in, experiment_in, [&](std::size_t k, const Dual& model) {
      const Dual r = Shape(Dual(y_[k]) - model, shape_);
      residuals[k] = r.a;
      finite = finite && std::isfinite(r.a) && r.v.allFinite();
      if (jacobians[0] != nullptr) {
        for (int i = 0; i < P; ++i) jacobians[0][k * P + i] = r.v[i];
      }
      if (jacobians[1] != nullptr) {
        for (int i = 0; i < kExperimentSize; ++i) {
          jacobians[1][k * kExperimentSize + i] = r.v[P + i];
        }
      }
    });
    return finite;
  }

  /// Adds this block's J^T J into `normal` without storing J: rows [0, P) and the
  /// experiment's two rows at `experiment_row` (the column order of the compact problem);
  /// and, when given, J^T r into `gradient` (same rows) and the sum of r^2 into `squares`.
  void Accumulate(const double* dynamics_in, const double* experiment_in, Eigen::MatrixXd& normal,
                  Eigen::Index experiment_row, Eigen::VectorXd* gradient, double* squares) const {
    // The Jacobian rows gathered kChunk at a time, each chunk's J^T J one matrix product.
    constexpr Eigen::Index kChunk = 256;
    Eigen::Matrix<double, kBlocks, kChunk> rows;
    Eigen::Matrix<double, kChunk, 1> residuals;
    Eigen::Matrix<double, kBlocks, kBlocks> sum = Eigen::Matrix<double, kBlocks, kBlocks>::Zero();
    Eigen::Matrix<double, kBlocks, 1> g = Eigen::Matrix<double, kBlocks, 1>::Zero();
    double rr = 0.0;
    Eigen::Index filled = 0;
    auto flush = [&] {
      sum.noalias() += rows.leftCols(filled) * rows.leftCols(filled).transpose();
      g.noalias() += rows.leftCols(filled) * residuals.head(filled);
      rr += residuals.head(filled).squaredNorm();
      filled = 0;
    };
    SimulateDual(dynamics_in, experiment_in, [&](std::size_t k, const Dual& model) {
      const Dual r = Shape(Dual(y_[k]) - model, shape_);
      rows.col(filled) = r.v;
      residuals(filled) = r.a;
      if (++filled == kChunk) flush();
    });
    if (filled > 0) flush();
    std::array<Eigen::Index, kBlocks> row{};
    for (int i = 0; i < P; ++i) row[i] = i;
    for (int i = 0; i < kExperimentSize; ++i) row[P + i] = experiment_row + i;
    for (int i = 0; i < kBlocks; ++i) {
      for (int j = 0; j < kBlocks; ++j) normal(row[i], row[j]) += sum(i, j);
      if (gradient != nullptr) (*gradient)(row[i]) += g(i);
    }
    if (squares != nullptr) *squares += rr;
  }

 private:
  // The simulation in dual numbers, one component per parameter of both blocks.
  template <typename Sink>
  void SimulateDual(const double* dynamics_in, const double* experiment_in, Sink&& sink) const {
    std::array<Dual, P> dynamics;
    std::array<Dual, kExperimentSize> experiment;
    for (int i = 0; i < P; ++i) dynamics[i] = Dual(dynamics_in[i], i);
    for (int i = 0; i < kExperimentSize; ++i) experiment[i] = Dual(experiment_in[i], P + i);
    Structure::Simulate(dynamics.data(), experiment[kLevel], experiment[kOffset], u_, count_, Ts_,
                        sink);
  }

  const double* u_;
  const double* y_;
  std::size_t count_;
  double Ts_;
  LossShape shape_;
  std::size_t* evaluations_;
};

// The SSR of one experiment's first `count` samples for given parameters (double path), of
// the residuals shaped by `shape` (the robust loss; the default: plain residuals).
template <typename Structure>
double SumSquares(const double* dynamics, const double* experiment, const IoData& data,
                  std::size_t count, const LossShape& shape = {}) {
  if (!Admissible<Structure>(dynamics, data.Ts())) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  Structure::Simulate(dynamics, experiment[kLevel], experiment[kOffset], data.u().data(), count,
                      data.Ts(), [&](std::size_t k, double model) {
                        const double r = Shape(data.y()[k] - model, shape);
                        sum += r * r;
                      });
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------------------------------

// The initial level of a hypothesis for one experiment, given a first-order guess of the
// static gain K and the output offset.
double InitialLevel(InitialCondition initial, const IoData& data, double K, double offset);

// The kStartsRefined best starts over the windows' delays: the best of each window (each
// window a basin the coarse levels found: a start from each, as a first-order start can
// rank a basin poorly that a richer structure prefers), then the best of the rest; by cost,
// ties in the order of the delays.
std::vector<Start> BestStarts(const std::vector<std::vector<int>>& windows,
                              const std::function<std::optional<Start>(int)>& start_at);

// Starts of a structure from a fitted model of the structure below it (its Lower), with
// that fit's experiment blocks.
template <typename Structure>
std::vector<Start> StartsFromLower(const analysis::ProcessModel& lower,
                                   const std::vector<std::array<double, kExperimentSize>>& blocks,
                                   double Ts) {
  std::vector<Start> starts;
  for (std::vector<double>& dynamics : Structure::StartsFrom(lower, Ts)) {
    Start start;
    start.dynamics = std::move(dynamics);
    start.experiments = blocks;
    starts.push_back(std::move(start));
  }
  return starts;
}

// A start with its gain K and gain terms (Structure::kGainTerms, a zero's Tz) replaced by
// the linear least-squares ones for its poles, deadtime, dead zone and experiment levels:
// the output is K r0 + K t1 r1 + ... + offset_e, r0 the response with K = 1 and every term
// 0, r_i that with term i at 1 less r0; the offsets come with them, and the start's cost is
// its simulation error. Left as it is (cost infinite) when the problem is singular.
template <typename Structure>
void FitGains(Start& start, const std::vector<IoData>& experiments,
              const std::vector<std::size_t>& counts) {
  constexpr auto& kTerms = Structure::kGainTerms;
  constexpr Eigen::Index G = 1 + static_cast<Eigen::Index>(kTerms.size());  // gain columns
  const auto E = static_cast<Eigen::Index>(experiments.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(G + E, G + E);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(G + E);
  std::vector<double> unit = start.dynamics;
  unit[Structure::kGain] = 1.0;
  std::array<std::vector<double>, G> r;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const double level = start.experiments[e][kLevel];
    const IoData& data = experiments[e];
    for (std::vector<double>& response : r) response.assign(counts[e], 0.0);
    for (const int t : kTerms) unit[static_cast<std::size_t>(t)] = 0.0;
    Structure::Simulate(unit.data(), level, 0.0, data.u().data(), counts[e], data.Ts(),
                        [&](std::size_t k, double y) { r[0][k] = y; });
    for (std::size_t i = 0; i < kTerms.size(); ++i) {
      unit[static_cast<std::size_t>(kTerms[i])] = 1.0;
      Structure::Simulate(unit.data(), level, 0.0, data.u().data(), counts[e], data.Ts(),
                          [&](std::size_t k, double y) { r[i + 1][k] = y - r[0][k]; });
      unit[static_cast<std::size_t>(kTerms[i])] = 0.0;
    }
    const Eigen::Index c = G + static_cast<Eigen::Index>(e);
    for (std::size_t k = 0; k < counts[e]; ++k) {
      const double y = data.y()[k];
      for (Eigen::Index i = 0; i < G; ++i) {
        const double ri = r[static_cast<std::size_t>(i)][k];
        for (Eigen::Index j = i; j < G; ++j) normal(i, j) += ri * r[static_cast<std::size_t>(j)][k];
        normal(i, c) += ri;
        rhs(i) += ri * y;
      }
      normal(c, c) += 1.0;
      rhs(c) += y;
    }
  }
  const Eigen::LDLT<Eigen::MatrixXd, Eigen::Upper> ldlt =
      normal.selfadjointView<Eigen::Upper>().ldlt();
  if (ldlt.info() != Eigen::Success) return;
  const Eigen::VectorXd beta = ldlt.solve(rhs);
  start.cost = std::numeric_limits<double>::infinity();
  if (!beta.allFinite() || beta(0) == 0.0) return;
  start.dynamics[Structure::kGain] = beta(0);
  for (std::size_t i = 0; i < kTerms.size(); ++i) {
    start.dynamics[static_cast<std::size_t>(kTerms[i])] =
        beta(static_cast<Eigen::Index>(i) + 1) / beta(0);
  }
  start.cost = 0.0;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    start.experiments[e][kOffset] = beta(G + static_cast<Eigen::Index>(e));
    start.cost += SumSquares<Structure>(start.dynamics.data(), start.experiments[e].data(),
                                        experiments[e], counts[e]);
  }
}

std::vector<std::array<double, kExperimentSize>> Blocks(const ProcessFit& fit);

// Starts of the deadtime scan (at the root of Structure's seed chain, P1D or P0DI) lifted
// to Structure through every structure between: the first lift keeps all its starts (the
// deadtime shift), later lifts the structure's kLiftedStartsKept (the first: they keep the
// deadtime; a zero structure keeps its zero guesses, either half plane).
template <typename Structure>
std::vector<Start> LiftScanStart(const Start& scanned, double Ts) {
  using Lower = typename Structure::Lower;
  if constexpr (std::is_void_v<typename Lower::Lower>) {
    return StartsFromLower<Structure>(Lower::Model(scanned.dynamics.data(), Ts),
                                      scanned.experiments, Ts);
  } else {
    std::vector<Start> lifted;
    for (const Start& below : LiftScanStart<Lower>(scanned, Ts)) {
      std::vector<Start> up = StartsFromLower<Structure>(Lower::Model(below.dynamics.data(), Ts),
                                                         below.experiments, Ts);
      if (up.size() > Structure::kLiftedStartsKept) up.resize(Structure::kLiftedStartsKept);
      for (Start& start : up) lifted.push_back(std::move(start));
    }
    return lifted;
  }
}

FitTermination TerminationOf(ceres::TerminationType type);

// How a solve ended (Ceres' summary, or the streamed solver's).
struct SolveSummary {
  FitTermination termination = FitTermination::kFailure;
  std::string message;
  int iterations = 0;       // including the evaluation at the start, as Ceres counts them
  double final_cost = 0.0;  // half the shaped sum of squares, as Ceres reports it
  std::size_t evaluations = 0;  // of the cost, at most kMaxEvaluationsPerSolve (+ the last)
};

struct Refined {
  Start parameters;
  SolveSummary summary;
  double residual_count = 0.0;                         // samples the final stage was solved on
  std::optional<Eigen::MatrixXd> dynamics_covariance;  // unscaled (J^T J)^-1
  std::vector<std::optional<Eigen::Matrix2d>> experiment_covariance;
};

// The smallest and largest estimation input over the experiments (the first `samples` of
// each, unset: all).
std::pair<double, double> InputRange(const std::vector<IoData>& experiments,
                                     std::optional<std::size_t> samples);

// What bounds a refinement besides the structure's own bounds: the deadtime's range, and
// the range of the estimation inputs, which bounds a dead zone's thresholds.
struct Limits {
  double max_delay_samples = 0.0;
  double u_min = 0.0;
  double u_max = 0.0;
};

// The box of the dynamics parameters: the deadtime's range (the structure's DelayInterval
// about its start: for a biproper structure, the interval (L - 1, L] of the input sample
// its feedthrough holds), the structure's bounds on its poles, for poles up to ten times
// the Nyquist frequency, and its InputBounds (a dead zone's thresholds within the input
// range). `dynamics` is moved into it.
template <typename Structure>
std::vector<structures::Bound> DynamicsBox(std::vector<double>& dynamics, double Ts,
                                           const Limits& limits) {
  constexpr int kDelay = Structure::kDelaySamples;
  dynamics[kDelay] = std::clamp(dynamics[kDelay], 0.0, limits.max_delay_samples);
  const auto [delay_lower, delay_upper] =
      Structure::DelayInterval(dynamics[kDelay], limits.max_delay_samples);
  const double w_max = kPoleLimitOverNyquist * std::numbers::pi / Ts;
  std::vector<structures::Bound> bounds = {{kDelay, delay_lower, delay_upper}};
  for (const structures::Bound& bound : Structure::Bounds(w_max)) bounds.push_back(bound);
  for (const structures::Bound& bound : Structure::InputBounds(limits.u_min, limits.u_max)) {
    bounds.push_back(bound);
  }
  for (const structures::Bound& bound : bounds) {
    double& p = dynamics[static_cast<std::size_t>(bound.index)];
    if (std::isfinite(bound.lower)) p = std::max(p, bound.lower);
    if (std::isfinite(bound.upper)) p = std::min(p, bound.upper);
  }
  return bounds;
}

// Ceres' settings of every solve. Tight enough for 1e-6 relative parameters on noise-free
// data (where the cost falls by orders of magnitude per iteration), loose enough not to
// polish noise; the streamed solver stops by the same rules.
constexpr double kFunctionTolerance = 1e-10;
constexpr double kParameterTolerance = 1e-10;
constexpr double kGradientTolerance = 1e-14;

// Each experiment's pre-record level: estimated, or fixed at rest (0) or at u[0].
inline void FixLevels(const std::vector<IoData>& experiments,
                      const std::vector<InitialCondition>& initial, Start& parameters) {
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    if (initial[e] == InitialCondition::kEstimate) continue;
    parameters.experiments[e][kLevel] =
        initial[e] == InitialCondition::kRest ? 0.0 : experiments[e].u().front();
  }
}

// The normal matrix J^T J of the shaped residuals over the first counts[e] samples, in the
// column order dynamics, then [u_pre, offset] per experiment; and the gradient J^T r and the
// shaped sum of squares when asked for. Streamed sample by sample: no Jacobian is stored.
template <typename Structure>
Eigen::MatrixXd NormalMatrix(const std::vector<IoData>& experiments,
                             const std::vector<std::size_t>& counts, const Start& parameters,
                             const LossShape& shape, Eigen::VectorXd* gradient = nullptr,
                             double* shaped_squares = nullptr) {
  constexpr int P = Structure::kSize;
  const Eigen::Index columns = P + kExperimentSize * static_cast<Eigen::Index>(experiments.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(columns, columns);
  if (gradient != nullptr) *gradient = Eigen::VectorXd::Zero(columns);
  if (shaped_squares != nullptr) *shaped_squares = 0.0;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const OutputErrorCost<Structure> cost(experiments[e].u().data(), experiments[e].y().data(),
                                          counts[e], experiments[e].Ts(), shape);
    cost.Accumulate(parameters.dynamics.data(), parameters.experiments[e].data(), normal,
                    P + kExperimentSize * static_cast<Eigen::Index>(e), gradient, shaped_squares);
  }
  return normal;
}

// The shaped sum of squares (the criterion, robust loss included) of a start over the first
// counts[e] samples of each experiment; with the default shape, the plain SSR.
template <typename Structure>
double ShapedSumSquares(const std::vector<IoData>& experiments,
                        const std::vector<std::size_t>& counts, const Start& parameters,
                        const LossShape& shape = {}) {
  double sum = 0.0;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    sum += SumSquares<Structure>(parameters.dynamics.data(), parameters.experiments[e].data(),
                                 experiments[e], counts[e], shape);
  }
  return sum;
}

// The refinement by Ceres (Levenberg-Marquardt, dense normal Cholesky, one residual block
// per experiment holding its whole simulated record): for the starts and hypotheses, on a
// prefix, where the Jacobian is small.
template <typename Structure>
SolveSummary SolveWithCeres(const std::vector<IoData>& experiments,
                            const std::vector<std::size_t>& counts, Start& parameters,
                            const std::vector<InitialCondition>& initial,
                            const ProcessFitOptions& options,
                            const std::vector<structures::Bound>& bounds, int max_iterations) {
  std::vector<double>& dynamics = parameters.dynamics;
  ceres::Problem problem;
  const LossShape shape{options.loss, options.loss_scale};
  // Evaluations of the first block's cost: one per evaluation of the problem.
  std::size_t evaluations = 0;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    auto* cost = new OutputErrorCost<Structure>(
        experiments[e].u().data(), experiments[e].y().data(), counts[e], experiments[e].Ts(), shape,
        e == 0 ? &evaluations : nullptr);
    double* block = parameters.experiments[e].data();
    problem.AddResidualBlock(cost, nullptr, dynamics.data(), block);
    if (initial[e] != InitialCondition::kEstimate) {
      problem.SetManifold(block, new ceres::SubsetManifold(kExperimentSize, {kLevel}));
    }
  }
  for (const structures::Bound& bound : bounds) {
    if (std::isfinite(bound.lower)) {
      problem.SetParameterLowerBound(dynamics.data(), bound.index, bound.lower);
    }
    if (std::isfinite(bound.upper)) {
      problem.SetParameterUpperBound(dynamics.data(), bound.index, bound.upper);
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type =
      experiments.size() > 1 ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = max_iterations;
  solver.function_tolerance = kFunctionTolerance;
  solver.parameter_tolerance = kParameterTolerance;
  solver.gradient_tolerance = kGradientTolerance;
  // One thread per solve: the hypotheses run side by side instead (FitStructure).
  solver.num_threads = 1;
  // Per solve, nothing printed: no progress lines, no per-iteration log.
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  // The work bound (kMaxEvaluationsPerSolve), checked after every iteration; the cost
  // itself refuses to be evaluated beyond it, which ends a runaway inner search.
  struct WorkBound final : ceres::IterationCallback {
    explicit WorkBound(const std::size_t& count) : count_(count) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return count_ >= kMaxEvaluationsPerSolve ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                               : ceres::SOLVER_CONTINUE;
    }
    const std::size_t& count_;
  } bound(evaluations);
  solver.callbacks.push_back(&bound);
  // Ceres keeps the last accepted point in the parameter blocks, whatever ends the solve.
  solver.update_state_every_iteration = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  SolveSummary result{TerminationOf(summary.termination_type), summary.message,
                      static_cast<int>(summary.iterations.size()), summary.final_cost, evaluations};
  if (evaluations >= kMaxEvaluationsPerSolve) {
    result.termination = FitTermination::kNoConvergence;
    result.message = fmt::format("Work bound reached ({} evaluations of the cost).", evaluations);
  }
  if (!std::isfinite(summary.final_cost)) {
    result.termination = FitTermination::kFailure;
    result.message = "The criterion is not finite.";
  }
  return result;
}

// The criterion a streamed solve minimises, at a point: its normal matrix J^T J in the
// column order dynamics, then [u_pre, offset] per experiment, with the gradient J^T r and
// the shaped sum of squares (NormalMatrix); and the shaped sum of squares alone
// (ShapedSumSquares).
struct StreamedCriterion {
  int dynamics_size = 0;  // the structure's kSize
  std::function<Eigen::MatrixXd(const Start&, Eigen::VectorXd* gradient, double* squares)> normal;
  std::function<double(const Start&)> squares;
};

// The same Levenberg-Marquardt iteration with the normal equations streamed (NormalMatrix):
// memory for a few p x p matrices instead of Ceres' dense N x p Jacobian (for a 10^7-sample
// record, 400 MB per solve), and none of its per-residual bookkeeping. Used where the record
// is long and the start close: the stages after the prefix (FitStructure). Each iteration
// solves (J^T J + D / mu) dx = -J^T r, D the diagonal of J^T J (Marquardt's scaling) and mu
// the trust region radius, projects the step onto the box, and keeps it or shrinks the
// region by the ratio of actual to predicted decrease, as Ceres' Levenberg-Marquardt
// strategy does with its defaults. It stops by Ceres' rules: the relative decrease of the
// criterion below kFunctionTolerance, the step below kParameterTolerance of the
// parameters, the projected gradient below kGradientTolerance, or max_iterations.
// Compiled once (fit_structure.cpp); the structure enters through the criterion.
SolveSummary StreamedLevenbergMarquardt(const StreamedCriterion& criterion, Start& parameters,
                                        const std::vector<InitialCondition>& initial,
                                        const std::vector<structures::Bound>& bounds,
                                        int max_iterations);

template <typename Structure>
SolveSummary SolveStreamed(const std::vector<IoData>& experiments,
                           const std::vector<std::size_t>& counts, Start& parameters,
                           const std::vector<InitialCondition>& initial,
                           const ProcessFitOptions& options,
                           const std::vector<structures::Bound>& bounds, int max_iterations) {
  const LossShape shape{options.loss, options.loss_scale};
  const StreamedCriterion criterion{
      Structure::kSize,
      [&](const Start& at, Eigen::VectorXd* gradient, double* squares) {
        return NormalMatrix<Structure>(experiments, counts, at, shape, gradient, squares);
      },
      [&](const Start& at) { return ShapedSumSquares<Structure>(experiments, counts, at, shape); }};
  return StreamedLevenbergMarquardt(criterion, parameters, initial, bounds, max_iterations);
}

// The final stage's judgement and covariance (Refine), from the normal matrix J^T J of the
// solved problem (the dynamics' P columns, then [u_pre, offset] per experiment), its
// gradient J^T r and shaped sum of squares: a solve its iteration or work bound stopped is
// judged by the optimum's own test (the Gauss-Newton step left, in standard deviations,
// below kConvergedStepSd: converged; a parameter at a bound of its box, a deadtime
// `delay_index` at a whole sample where the test fails with it free, held), and the
// covariance (J^T J)^-1 of the dynamics and of each experiment block is Ceres' (DENSE_SVD,
// none for a rank-deficient matrix) on a compact problem of the same normal matrix.
void FinalCovariance(const Eigen::MatrixXd& normal, const Eigen::VectorXd& gradient, double squares,
                     int P, int delay_index, const std::vector<InitialCondition>& initial,
                     const std::vector<structures::Bound>& bounds, Refined& refined);

// Where a refinement runs and what it returns: on the prefix of the starts (Ceres); on a
// longer stage, warm from the stage before (streamed); on the whole record, streamed when
// the record is longer than the prefix, with the covariance.
enum class Stage { kStart, kGrowing, kFinal };

template <typename Structure>
Refined Refine(const std::vector<IoData>& experiments, const std::vector<std::size_t>& counts,
               Start start, const std::vector<InitialCondition>& initial,
               const ProcessFitOptions& options, const Limits& limits, Stage stage,
               bool streamed = false) {
  constexpr int P = Structure::kSize;
  Refined refined;
  refined.parameters = std::move(start);
  FixLevels(experiments, initial, refined.parameters);
  const std::vector<structures::Bound> bounds =
      DynamicsBox<Structure>(refined.parameters.dynamics, experiments.front().Ts(), limits);
  const int max_iterations = stage == Stage::kStart
                                 ? options.max_iterations
                                 : std::min(options.max_iterations, kFinalMaxIterations);
  refined.summary = streamed ? SolveStreamed<Structure>(experiments, counts, refined.parameters,
                                                        initial, options, bounds, max_iterations)
                             : SolveWithCeres<Structure>(experiments, counts, refined.parameters,
                                                         initial, options, bounds, max_iterations);
  refined.parameters.cost = ShapedSumSquares<Structure>(experiments, counts, refined.parameters);
  if (stage != Stage::kFinal) return refined;
  for (const std::size_t c : counts) refined.residual_count += static_cast<double>(c);

  // The normal matrix of the solved problem, streamed sample by sample, then factored.
  Eigen::VectorXd gradient;
  double squares = 0.0;
  const Eigen::MatrixXd normal =
      NormalMatrix<Structure>(experiments, counts, refined.parameters,
                              LossShape{options.loss, options.loss_scale}, &gradient, &squares);
  FinalCovariance(normal, gradient, squares, P, Structure::kDelaySamples, initial, bounds, refined);
  return refined;
}

// The reported parameters with their covariance (the structure's Jacobian carries the raw
// covariance over: delta method) and standard deviations.
// `reported`: the structure's Report of the dynamics, `names` its kNames.
void Report(const structures::Reported& reported, std::span<const std::string_view> names,
            const std::optional<Eigen::MatrixXd>& covariance, double variance, ProcessFit& fit);

const char* InitialName(InitialCondition initial);

// The slowest time constant of a model [s] (1 / the smallest |Re p| of its poles).
double SlowestTimeConstant(const analysis::ProcessModel& model);

// Samples a record must hold its first input for before its start counts as visibly settled.
constexpr std::size_t kMinSettledSamples = 10;
// Output change over the leading hold, as a share of the record's output range, below
// which the output counts as flat whatever the noise.
constexpr double kFlatShareOfRange = 0.01;
// A change within this many standard errors of the line fit is no visible transient.
constexpr double kFlatStandardErrors = 3.0;

// Whether every record starts visibly settled: its input held at u[0] for at least the
// slowest time constant `tau_s` (of a fit from a fixed start) and kMinSettledSamples, and its
// output flat over that hold: a straight-line fit changes by less than kFlatStandardErrors
// of its standard error or less than kFlatShareOfRange of the output range. A transient from
// another pre-record level would show in that window, so the estimated level has nothing to
// explain there. Returns the reason in words, empty when some record does not start settled.
std::string StartsSettled(const std::vector<IoData>& experiments, double tau_s);

// The estimated pre-record level costs one parameter per experiment; BIC charges ln N each
// (N the samples the hypotheses were compared on). Returns why the estimate does not pay for
// them, or empty when N ln(SSR_fixed / SSR_estimate) exceeds experiments ln N.
std::string EstimateUnpaid(double ssr_estimate, double ssr_fixed, std::size_t samples,
                           std::size_t experiments);

ProcessFit NoStart();

// The fit of one initial-condition hypothesis (FitStructure): its best refined start, the
// initial condition per experiment, and the work spent.
struct Outcome {
  bool valid = false;
  Refined refined;
  std::vector<InitialCondition> initial;
  int iterations = 0;
  std::size_t evaluations = 0;
  int solves = 0;
};

// What choosing the initial condition asks of the structure: the raw index of its gain, its
// model of a dynamics block, and the SSR of one experiment's first `count` samples
// (SumSquares).
struct StructureView {
  int gain_index = 0;
  std::function<analysis::ProcessModel(const double* dynamics)> model;
  std::function<double(const double* dynamics, const double* experiment, const IoData& data,
                       std::size_t count)>
      sum_squares;
};

struct InitialChoice {
  std::size_t chosen = 0;  // the slot of the hypothesis kept
  std::string note;        // ProcessFit::initial_condition_note
};

// The initial condition a fit keeps among its hypotheses' outcomes (slots: estimate, rest,
// steady when there are three; each fitted on the first coarse[e] samples of the estimation
// records counts[e]), and why: settled records keep the better fixed hypothesis; otherwise
// the estimate is kept unless it is implausible (a gain of the fixed fit's opposite sign, a
// time constant longer than the record, a pre-record level far outside the input range),
// does not pay for its parameters (BIC), or predicts the validation samples worse. Compiled
// once (fit_structure.cpp); the structure enters through `structure`.
InitialChoice ChooseInitialCondition(const std::vector<IoData>& experiments,
                                     const std::vector<std::size_t>& counts,
                                     const std::vector<std::size_t>& coarse,
                                     const std::vector<InitialCondition>& hypotheses,
                                     const std::vector<Outcome>& outcomes,
                                     const StructureView& structure);

template <typename Structure>
ProcessFit FitStructure(const std::vector<IoData>& experiments, const ProcessFitOptions& options,
                        const FitRequest& request) {
  constexpr int P = Structure::kSize;
  const double Ts = experiments.front().Ts();
  std::vector<std::size_t> counts;
  std::size_t shortest = std::numeric_limits<std::size_t>::max();
  for (const IoData& data : experiments) {
    const std::size_t count =
        std::min(request.estimation_samples.value_or(data.size()), data.size());
    counts.push_back(count);
    shortest = std::min(shortest, count);
  }
  const double max_delay_s =
      options.max_delay_s.value_or(kDefaultDelayFraction * static_cast<double>(shortest) * Ts);
  const double max_delay_samples = max_delay_s / Ts;
  if (static_cast<double>(shortest) < max_delay_samples + 10.0 * P) {
    throw InvalidInput(
        fmt::format("the estimation record ({} samples) is too short for a deadtime scan up to "
                    "{:.4g} s ({:.4g} "
                    "samples)",
                    shortest, max_delay_s, max_delay_samples));
  }

  const auto [u_min, u_max] = InputRange(experiments, request.estimation_samples);
  const Limits limits{max_delay_samples, u_min, u_max};

  const ProcessFit* seed = request.seed;
  // The root of the seed chain, whose scan starts the fit when no seed does.
  using Root = typename structures::RootOf<Structure>::type;
  // The whole delays the scan tries (when there is one: no seed, or a seed the structure
  // does not lift from), found over the whole range at a cost independent of its width.
  std::vector<std::vector<int>> delays;
  // The deadtime the prefix must cover [samples]: the starts and the initial-condition
  // hypotheses are compared on kCoarseSamples, or four times that deadtime if longer.
  double reach = 0.0;
  if (seed != nullptr && seed->model) reach = seed->model->theta() / Ts;
  if (seed == nullptr || std::is_void_v<typename Structure::Lower>) {
    delays = Root::ScanDelays(experiments, counts, static_cast<int>(std::floor(max_delay_samples)));
    for (const std::vector<int>& window : delays) {
      if (!window.empty()) reach = std::max(reach, static_cast<double>(window.back()));
    }
  }
  const auto coarse_length =
      static_cast<std::size_t>(std::max<double>(kCoarseSamples, 4.0 * std::ceil(reach)));
  std::vector<std::size_t> coarse(counts.size());
  for (std::size_t e = 0; e < counts.size(); ++e) coarse[e] = std::min(counts[e], coarse_length);
  // Hypotheses for the initial condition: the structure's for the one asked for (with
  // kEstimate, also the two fixed ones; an integrator's single one, model_structures.h).
  const std::vector<InitialCondition> hypotheses =
      Structure::InitialHypotheses(options.initial, seed != nullptr);

  // Each hypothesis is an independent problem: solve them on separate threads. Results go
  // to fixed slots, so the outcome does not depend on the scheduling.
  std::vector<Outcome> outcomes(hypotheses.size());
  auto solve_hypothesis = [&](std::size_t index) {
    const InitialCondition hypothesis = hypotheses[index];
    std::vector<InitialCondition> initial(experiments.size(), hypothesis);
    std::vector<Start> starts;
    if (seed != nullptr) {
      for (std::size_t e = 0; e < experiments.size(); ++e) {
        if (Structure::kInitialFromSeed) initial[e] = seed->experiments[e].initial;
      }
      if constexpr (!std::is_void_v<typename Structure::Lower>) {
        starts = StartsFromLower<Structure>(*seed->model, Blocks(*seed), Ts);
      }
    }
    if (starts.empty()) {
      starts = BestStarts(
          delays, [&](int d) { return Root::ScanStart(experiments, coarse, d, hypothesis); });
      if constexpr (!std::is_void_v<typename Structure::Lower>) {
        std::vector<Start> lifted;
        for (const Start& s : starts) {
          for (Start& l : LiftScanStart<Structure>(s, Ts)) lifted.push_back(std::move(l));
        }
        starts = std::move(lifted);
      }
    }
    if (starts.empty()) return;
    // The structure's choice among them (a zero's guesses and best grid candidate, a dead
    // zone's best thresholds).
    Structure::SelectStarts(starts, StartContext{experiments, coarse, limits.u_min, limits.u_max});
    Outcome best;
    best.valid = true;
    best.refined.parameters.cost = std::numeric_limits<double>::infinity();
    best.initial = initial;
    for (Start& start : starts) {
      Refined refined = Refine<Structure>(experiments, coarse, std::move(start), initial, options,
                                          limits, Stage::kStart);
      best.iterations += refined.summary.iterations;
      best.evaluations += refined.summary.evaluations;
      ++best.solves;
      if (refined.parameters.cost < best.refined.parameters.cost) best.refined = std::move(refined);
    }
    // Every start rejected (no admissible point, Admissible): this hypothesis has no fit.
    if (!std::isfinite(best.refined.parameters.cost)) return;
    {
      // The structure's deadtime search (NextDelay; a biproper structure's over the input
      // sample its feedthrough holds), from the best start: moves while the structure names
      // a next deadtime, keeps the best, and stops after kPatience moves without
      // improvement (a bump on the way).
      constexpr int kMaxSampleMoves = 200;
      constexpr int kPatience = 3;
      Refined last = best.refined;
      int without_improvement = 0;
      for (int move = 0; move < kMaxSampleMoves && without_improvement < kPatience; ++move) {
        const std::optional<double> next = Structure::NextDelay(
            last.parameters.dynamics[Structure::kDelaySamples], max_delay_samples);
        if (!next) break;
        Start moved = last.parameters;
        moved.dynamics[Structure::kDelaySamples] = *next;
        last = Refine<Structure>(experiments, coarse, std::move(moved), initial, options, limits,
                                 Stage::kStart);
        best.iterations += last.summary.iterations;
        best.evaluations += last.summary.evaluations;
        ++best.solves;
        if (last.parameters.cost < best.refined.parameters.cost) {
          best.refined = last;
          without_improvement = 0;
        } else {
          ++without_improvement;
        }
      }
    }
    outcomes[index] = std::move(best);
  };
  {
    // Worker t solves hypotheses t, t + threads, ...; the calling thread is worker 0.
    const std::size_t threads =
        std::min(hypotheses.size(), static_cast<std::size_t>(options.num_threads));
    auto work = [&](std::size_t worker) {
      for (std::size_t i = worker; i < hypotheses.size(); i += threads) solve_hypothesis(i);
    };
    std::vector<std::jthread> workers;
    for (std::size_t t = 1; t < threads; ++t) workers.emplace_back(work, t);
    work(0);
  }

  if (std::none_of(outcomes.begin(), outcomes.end(), [](const Outcome& o) { return o.valid; })) {
    return NoStart();
  }
  const StructureView view{
      Structure::kGain, [&](const double* dynamics) { return Structure::Model(dynamics, Ts); },
      [](const double* dynamics, const double* experiment, const IoData& data, std::size_t count) {
        return SumSquares<Structure>(dynamics, experiment, data, count);
      }};
  auto [chosen, initial_condition_note] =
      ChooseInitialCondition(experiments, counts, coarse, hypotheses, outcomes, view);
  if (!Structure::kInitialConditionNote.empty()) {
    initial_condition_note = std::string(Structure::kInitialConditionNote);
  }
  if (!outcomes[chosen].valid) {
    ProcessFit fit = NoStart();
    fit.initial_condition_note = std::move(initial_condition_note);
    return fit;
  }
  Outcome& outcome = outcomes[chosen];
  // The winner, refined on prefixes ten times longer each until the whole estimation
  // record, the last time with its covariance: each stage starts close to its optimum.
  Start parameters = outcome.refined.parameters;
  for (std::size_t length = coarse_length * kStageGrowth;; length *= kStageGrowth) {
    // A stage is worth its cost while the next one is at least twice as long.
    std::vector<std::size_t> stage(counts.size());
    bool whole = true;
    for (std::size_t e = 0; e < counts.size(); ++e) {
      stage[e] = 2 * length > counts[e] ? counts[e] : length;
      whole = whole && stage[e] == counts[e];
    }
    if (whole) break;
    Refined step = Refine<Structure>(experiments, stage, parameters, outcome.initial, options,
                                     limits, Stage::kGrowing, /*streamed=*/true);
    outcome.iterations += step.summary.iterations;
    outcome.evaluations += step.summary.evaluations;
    ++outcome.solves;
    parameters = std::move(step.parameters);
  }
  bool longer = false;  // than the prefix the starts were refined on
  for (std::size_t e = 0; e < counts.size(); ++e) longer = longer || counts[e] > coarse[e];
  const Refined refined = Refine<Structure>(experiments, counts, std::move(parameters),
                                            outcome.initial, options, limits, Stage::kFinal,
                                            /*streamed=*/longer);
  outcome.iterations += refined.summary.iterations;
  outcome.evaluations += refined.summary.evaluations;
  ++outcome.solves;
  const std::vector<double>& dynamics = refined.parameters.dynamics;

  ProcessFit fit;
  fit.initial_condition_note = std::move(initial_condition_note);
  fit.max_delay_s = max_delay_s;
  const SolveSummary& summary = refined.summary;
  fit.termination = summary.termination;
  fit.message = summary.message;
  fit.iterations = 0;
  for (const Outcome& o : outcomes) {
    fit.iterations += o.iterations;
    fit.evaluations += o.evaluations;
    fit.solves += o.solves;
  }
  fit.final_cost = summary.final_cost;
  fit.estimation_samples = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
  int free_parameters = P;
  for (const InitialCondition c : outcome.initial) {
    free_parameters += c == InitialCondition::kEstimate ? 2 : 1;
  }
  fit.free_parameters = free_parameters;
  fit.sum_squared_residuals = refined.parameters.cost;
  if (!fit.IsSolutionUsable()) return fit;  // a failed solve: no model

  fit.model = Structure::Model(dynamics.data(), Ts);
  const double dof = static_cast<double>(fit.estimation_samples) - free_parameters;
  const double variance = dof > 0 ? fit.sum_squared_residuals / dof : 0.0;
  Report(Structure::Report(dynamics.data(), Ts), Structure::kNames, refined.dynamics_covariance,
         variance, fit);
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    ExperimentFit experiment;
    // The structure's reading of it (an integrating model's pre-record input is u0).
    experiment.initial_input_level =
        Structure::PreRecordInput(dynamics.data(), refined.parameters.experiments[e][kLevel]);
    experiment.output_offset = refined.parameters.experiments[e][kOffset];
    experiment.initial = outcome.initial[e];
    if (refined.experiment_covariance[e]) {
      const Eigen::Matrix2d c = *refined.experiment_covariance[e] * variance;
      if (c(kOffset, kOffset) >= 0) {
        experiment.output_offset_stddev = std::sqrt(c(kOffset, kOffset));
      }
      if (outcome.initial[e] == InitialCondition::kEstimate && c(kLevel, kLevel) >= 0) {
        experiment.initial_input_level_stddev = std::sqrt(c(kLevel, kLevel));
      }
    }
    fit.experiments.push_back(experiment);
  }
  return fit;
}

/// FitStructure for options.structure (not integrating) behind a dead zone, symmetric or
/// not (process_fit_deadzone.cpp); request.seed is the structure's linear fit.
ProcessFit FitBehindDeadZone(const std::vector<IoData>& experiments,
                             const ProcessFitOptions& options, const FitRequest& request,
                             bool symmetric);

}  // namespace identune::ident::fitting
