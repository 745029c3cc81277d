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
// the same behind a dead zone), which compile side by side. The functions that do not
// depend on the structure are in fit_structure.cpp.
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

// Ceres' DENSE_SVD covariance refuses a Jacobian whose smallest singular value is below
// sqrt(min_reciprocal_condition_number) of its largest, and says so through glog. The same
// test on the same matrix, made first, keeps that message off the user's terminal without
// touching glog's process-wide flags: a refused matrix is not handed to Ceres at all.
bool RankDeficient(const Eigen::MatrixXd& jacobian, double min_reciprocal_condition_number);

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
template <typename Structure>
SolveSummary SolveStreamed(const std::vector<IoData>& experiments,
                           const std::vector<std::size_t>& counts, Start& parameters,
                           const std::vector<InitialCondition>& initial,
                           const ProcessFitOptions& options,
                           const std::vector<structures::Bound>& bounds, int max_iterations) {
  constexpr int P = Structure::kSize;
  const LossShape shape{options.loss, options.loss_scale};
  // The free columns: the dynamics, each offset, the estimated levels.
  std::vector<Eigen::Index> free;
  for (Eigen::Index c = 0; c < P; ++c) free.push_back(c);
  for (std::size_t e = 0; e < experiments.size(); ++e) {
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
  const Eigen::Index columns = P + kExperimentSize * static_cast<Eigen::Index>(experiments.size());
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
  Eigen::MatrixXd normal =
      NormalMatrix<Structure>(experiments, counts, parameters, shape, &gradient, &cost);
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
      const double trial_cost = ShapedSumSquares<Structure>(experiments, counts, trial, shape);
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
        normal = NormalMatrix<Structure>(experiments, counts, parameters, shape, &gradient, &cost);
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
template <typename Structure>
void JudgeConvergence(const Eigen::MatrixXd& normal, const Eigen::VectorXd& gradient,
                      double squares, const std::vector<Eigen::Index>& free_columns,
                      const std::vector<structures::Bound>& bounds, Refined& refined) {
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
      if (c < Structure::kSize && at_bound(c)) continue;
      if (hold_delay && c == Structure::kDelaySamples) continue;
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
  const double delay = dynamics[static_cast<std::size_t>(Structure::kDelaySamples)];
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
  for (std::size_t e = 0; e < experiments.size(); ++e) {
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
    JudgeConvergence<Structure>(normal, gradient, squares, free_columns, bounds, refined);
  }
  refined.experiment_covariance.resize(experiments.size());
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = 1;
  // Ceres' test in tangent space (the fixed levels' columns dropped), made here first; a
  // matrix that passes it is never truncated (null_space_rank -1 only silences the test).
  if (RankDeficient(root(Eigen::all, free_columns),
                    covariance_options.min_reciprocal_condition_number)) {
    return refined;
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
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const Eigen::Index at = P + kExperimentSize * static_cast<Eigen::Index>(e);
      refined.experiment_covariance[e] = c.block<kExperimentSize, kExperimentSize>(at, at);
    }
  }
  return refined;
}

// The reported parameters with their covariance (the structure's Jacobian carries the raw
// covariance over: delta method) and standard deviations.
template <typename Structure>
void Report(const std::vector<double>& dynamics, double Ts,
            const std::optional<Eigen::MatrixXd>& covariance, double variance, ProcessFit& fit) {
  const structures::Reported reported = Structure::Report(dynamics.data(), Ts);
  const auto count = static_cast<Eigen::Index>(reported.values.size());
  for (Eigen::Index i = 0; i < count; ++i) {
    fit.parameters.push_back({std::string(Structure::kNames[static_cast<std::size_t>(i)]),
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

const char* InitialName(InitialCondition initial);

// The slowest time constant of a model [s] (1 / the smallest |Re p| of its poles).
double SlowestTimeConstant(const analysis::ProcessModel& model);

// Implausible estimated start: the slowest time constant longer than the record, or a
// pre-record level far outside the recorded input range.
template <typename Structure>
std::string Implausibility(const Refined& refined, const Refined* fixed,
                           const std::vector<IoData>& experiments) {
  const analysis::ProcessModel model =
      Structure::Model(refined.parameters.dynamics.data(), experiments.front().Ts());
  const double K = refined.parameters.dynamics[Structure::kGain];
  if (fixed != nullptr && K * fixed->parameters.dynamics[Structure::kGain] < 0.0) {
    return fmt::format(
        "the estimated level needs a static gain of {:.3g}, of the opposite sign "
        "to the {:.3g} of the fixed hypothesis",
        K, fixed->parameters.dynamics[Structure::kGain]);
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

  struct Outcome {
    bool valid = false;
    Refined refined;
    std::vector<InitialCondition> initial;
    int iterations = 0;
    std::size_t evaluations = 0;
    int solves = 0;
  };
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
      const analysis::ProcessModel model =
          Structure::Model(fixed_fit->parameters.dynamics.data(), Ts);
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
                            ? Implausibility<Structure>(outcomes[0].refined, fixed_fit, experiments)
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
            *tail += SumSquares<Structure>(dynamics, block, experiments[e], all) -
                     SumSquares<Structure>(dynamics, block, experiments[e], counts[e]);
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
  Report<Structure>(dynamics, Ts, refined.dynamics_covariance, variance, fit);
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
