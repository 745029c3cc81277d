#include "identune/ident/process_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <thread>
#include <utility>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/plant_step.h"
#include "identune/analysis/simulation.h"
#include "identune/analysis/zoh_kernel.h"

namespace identune::analysis {
// Dual numbers pass through the generic ZOH kernel; their value is the real part.
template <typename T, int N>
struct ScalarValue<ceres::Jet<T, N>> {
  static double Of(const ceres::Jet<T, N>& value) { return value.a; }
};
}  // namespace identune::analysis

namespace identune::ident {
namespace {

constexpr double kDefaultDelayFraction = 0.2;  // of the shortest estimation record
constexpr int kScanMaxCandidates = 200;        // delays tried by the scan
constexpr int kStartsRefined = 3;              // best scan candidates refined by Ceres
// Starts and initial-condition hypotheses are compared on a prefix of each record of at
// least this many samples; only the winner is refined on the whole record. From a start
// that close the full problem converges in a few iterations, so a long record costs a few
// full Jacobians rather than dozens per start.
constexpr std::size_t kCoarseSamples = 5000;
constexpr double kPoleLimitOverNyquist = 10.0;
constexpr std::size_t kStageGrowth = 10;  // prefix growth between refinement stages
constexpr int kFinalMaxIterations = 50;   // from the coarse optimum, a few are usually enough

// ---------------------------------------------------------------------------------------
// Internal parameters. Dynamics block (size N + 2): [K, p1..pN, theta in samples].
// Experiment block (size 2): [u_pre, offset].

template <int N>
constexpr int DynamicsSize() {
  return N + 2;
}

// Monic denominator a1..aN from the internal p1..pN (see the header: stable by construction).
template <typename T, int N>
std::array<T, N> Denominator(const T* p) {
  using std::exp;
  std::array<T, N> a{};
  if constexpr (N == 1) {
    a[0] = exp(-p[0]);  // 1/tau, tau = e^p1
  } else if constexpr (N == 2) {
    a[0] = exp(p[0]);
    a[1] = exp(p[1]);
  } else {
    a[0] = exp(p[0]);
    a[2] = exp(p[2]);
    a[1] = a[2] / a[0] + exp(p[1]);
  }
  return a;
}

// The inverse map, for starts given as coefficients. Requires a stable denominator.
template <int N>
std::array<double, N> InternalFromDenominator(const std::array<double, N>& a) {
  std::array<double, N> p{};
  if constexpr (N == 1) {
    p[0] = -std::log(a[0]);
  } else if constexpr (N == 2) {
    p[0] = std::log(a[0]);
    p[1] = std::log(a[1]);
  } else {
    p[0] = std::log(a[0]);
    p[2] = std::log(a[2]);
    p[1] = std::log(std::max(a[1] - a[2] / a[0], 1e-12 * a[1]));
  }
  return p;
}

// Output-error simulation of one experiment: y_model[k] = b0 x_N[k] + offset for
// k < count, the state starting at the steady state of u_pre. `sink(k, y_model)`.
template <typename T, int N, typename Sink>
void SimulateAllPole(const T* dynamics, const T* experiment, const double* u, std::size_t count,
                     double Ts, Sink&& sink) {
  const std::array<T, N> a = Denominator<T, N>(dynamics + 1);
  const T b0 = dynamics[0] * a[N - 1];
  const T theta_s = dynamics[N + 1] * Ts;
  const analysis::AllPoleZoh<T, N> zoh = analysis::DiscretiseAllPole<T, N>(a, theta_s, Ts);
  const T& level = experiment[0];
  const T& offset = experiment[1];
  std::array<T, N> x{};
  for (int i = 0; i < N; ++i) x[i] = static_cast<T>(0.0);
  x[N - 1] = level / a[N - 1];  // continuous steady state of the canonical form
  const auto d = static_cast<std::ptrdiff_t>(zoh.delay_samples);
  std::array<T, N> next{};
  for (std::size_t k = 0; k < count; ++k) {
    sink(k, b0 * x[N - 1] + offset);
    const auto j_old = static_cast<std::ptrdiff_t>(k) - d - 1;
    // Recorded inputs are plain numbers: multiplying by a double is cheaper than by a
    // dual number, and this is the innermost loop of every fit. Before the record the
    // input is the estimated level (a dual number).
    if (j_old >= 0) {
      analysis::AdvanceState(N, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(), x.data(),
                             u[j_old], u[j_old + 1], next.data());
    } else {
      analysis::AdvanceState(N, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(), x.data(),
                             level, j_old == -1 ? static_cast<T>(u[0]) : level, next.data());
    }
    x = next;
  }
}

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

// The output-error residuals of one experiment, r[k] = shape(y[k] - y_model[k]), with the
// Jacobian by forward-mode automatic differentiation (ceres::Jet) through the simulation.
// Written as a CostFunction rather than an AutoDiffCostFunction because that one would
// allocate an array of Jets the size of the record at every evaluation; here each sample's
// Jet goes straight into Ceres' own (reused) residual and Jacobian buffers.
template <int N>
class OutputErrorCost final : public ceres::CostFunction {
 public:
  OutputErrorCost(const double* u, const double* y, std::size_t count, double Ts, LossShape shape)
      : u_(u), y_(y), count_(count), Ts_(Ts), shape_(shape) {
    set_num_residuals(static_cast<int>(count));
    mutable_parameter_block_sizes()->push_back(DynamicsSize<N>());
    mutable_parameter_block_sizes()->push_back(2);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (jacobians == nullptr) {
      SimulateAllPole<double, N>(
          parameters[0], parameters[1], u_, count_, Ts_,
          [&](std::size_t k, double model) { residuals[k] = Shape(y_[k] - model, shape_); });
      return true;
    }
    constexpr int P = DynamicsSize<N>();
    using Dual = ceres::Jet<double, P + 2>;
    std::array<Dual, P> dynamics;
    std::array<Dual, 2> experiment;
    for (int i = 0; i < P; ++i) dynamics[i] = Dual(parameters[0][i], i);
    for (int i = 0; i < 2; ++i) experiment[i] = Dual(parameters[1][i], P + i);
    SimulateAllPole<Dual, N>(dynamics.data(), experiment.data(), u_, count_, Ts_,
                             [&](std::size_t k, const Dual& model) {
                               const Dual r = Shape(Dual(y_[k]) - model, shape_);
                               residuals[k] = r.a;
                               if (jacobians[0] != nullptr) {
                                 for (int i = 0; i < P; ++i) jacobians[0][k * P + i] = r.v[i];
                               }
                               if (jacobians[1] != nullptr) {
                                 jacobians[1][k * 2] = r.v[P];
                                 jacobians[1][k * 2 + 1] = r.v[P + 1];
                               }
                             });
    return true;
  }

  /// Adds this block's J^T J into `normal` without storing J: rows [0, P) and the
  /// experiment's two rows at `experiment_row` (the column order of the compact problem).
  void AccumulateNormalMatrix(const double* dynamics_in, const double* experiment_in,
                              Eigen::MatrixXd& normal, Eigen::Index experiment_row) const {
    constexpr int P = DynamicsSize<N>();
    using Dual = ceres::Jet<double, P + 2>;
    std::array<Dual, P> dynamics;
    std::array<Dual, 2> experiment;
    for (int i = 0; i < P; ++i) dynamics[i] = Dual(dynamics_in[i], i);
    for (int i = 0; i < 2; ++i) experiment[i] = Dual(experiment_in[i], P + i);
    Eigen::Matrix<double, P + 2, P + 2> sum = Eigen::Matrix<double, P + 2, P + 2>::Zero();
    SimulateAllPole<Dual, N>(dynamics.data(), experiment.data(), u_, count_, Ts_,
                             [&](std::size_t k, const Dual& model) {
                               const Dual r = Shape(Dual(y_[k]) - model, shape_);
                               sum.noalias() += r.v * r.v.transpose();
                             });
    std::array<Eigen::Index, P + 2> row{};
    for (int i = 0; i < P; ++i) row[i] = i;
    row[P] = experiment_row;
    row[P + 1] = experiment_row + 1;
    for (int i = 0; i < P + 2; ++i) {
      for (int j = 0; j < P + 2; ++j) normal(row[i], row[j]) += sum(i, j);
    }
  }

 private:
  const double* u_;
  const double* y_;
  std::size_t count_;
  double Ts_;
  LossShape shape_;
};

// Plain SSR of one experiment for given parameters (double path).
template <int N>
double SumSquares(const double* dynamics, const double* experiment, const IoData& data,
                  std::size_t count) {
  double sum = 0.0;
  SimulateAllPole<double, N>(dynamics, experiment, data.u().data(), count, data.Ts(),
                             [&](std::size_t k, double model) {
                               const double r = data.y()[k] - model;
                               sum += r * r;
                             });
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------------------------------

struct Start {
  std::vector<double> dynamics;
  std::vector<std::array<double, 2>> experiments;
  double cost = std::numeric_limits<double>::infinity();
};

// The initial level of a hypothesis for one experiment, given a first-order guess of the
// static gain K and the output offset.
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

// Scan of whole-sample delays d: the first-order ARX y[k] = a y[k-1] + b u[k-1-d] + c_e
// (linear least squares, one offset per experiment) gives K, tau and offsets; each
// candidate is scored by its simulation error, the criterion being minimised.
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
    start.dynamics = {K, std::log(tau), static_cast<double>(d)};
    start.cost = 0.0;
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const double offset = theta(2 + static_cast<Eigen::Index>(e)) / (1.0 - a);
      const std::array<double, 2> block = {InitialLevel(initial, experiments[e], K, offset),
                                           offset};
      start.experiments.push_back(block);
      start.cost += SumSquares<1>(start.dynamics.data(), block.data(), experiments[e], counts[e]);
    }
    if (std::isfinite(start.cost)) candidates.push_back(std::move(start));
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Start& x, const Start& y) { return x.cost < y.cost; });
  if (candidates.size() > kStartsRefined) candidates.resize(kStartsRefined);
  return candidates;
}

// Starts of order N from a fit of order N - 1: an extra pole five times faster than the
// fastest one, with and without moving that pole's lag out of the deadtime.
template <int N>
std::vector<Start> StartsFromLowerOrder(const ProcessFit& lower, double Ts) {
  const std::vector<double>& den = lower.model.den();  // monic, order N - 1
  double fastest = 0.0;
  for (const auto& pole : lower.model.ToTransferFunction().Poles()) {
    fastest = std::max(fastest, std::abs(pole));
  }
  const double p = 5.0 * std::max(fastest, 1e-6);
  // (s^(N-1) + c1 s^(N-2) + ... ) (s + p)
  std::array<double, N> a{};
  for (int i = 0; i < N; ++i) {
    const double c_i =
        i + 1 < static_cast<int>(den.size()) ? den[static_cast<std::size_t>(i) + 1] : 0.0;
    const double c_prev = den[static_cast<std::size_t>(i)];
    a[i] = c_i + p * c_prev;
  }
  const std::array<double, N> internal = InternalFromDenominator<N>(a);
  const double K = *lower.model.StaticGain();
  std::vector<Start> starts;
  for (const double shift_s : {0.0, 1.0 / p}) {
    Start start;
    start.dynamics.push_back(K);
    start.dynamics.insert(start.dynamics.end(), internal.begin(), internal.end());
    start.dynamics.push_back(std::max(0.0, lower.model.theta() - shift_s) / Ts);
    for (const ExperimentFit& e : lower.experiments) {
      start.experiments.push_back({e.initial_input_level, e.output_offset});
    }
    starts.push_back(std::move(start));
  }
  return starts;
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

struct Refined {
  Start parameters;
  ceres::Solver::Summary summary;
  std::optional<Eigen::MatrixXd> dynamics_covariance;  // unscaled (J^T J)^-1
  std::vector<std::optional<Eigen::Matrix2d>> experiment_covariance;
};

template <int N>
Refined Refine(const std::vector<IoData>& experiments, const std::vector<std::size_t>& counts,
               Start start, const std::vector<InitialCondition>& initial,
               const ProcessFitOptions& options, double max_delay_samples, bool with_covariance) {
  Refined refined;
  refined.parameters = std::move(start);
  std::vector<double>& dynamics = refined.parameters.dynamics;
  dynamics[N + 1] = std::clamp(dynamics[N + 1], 0.0, max_delay_samples);
  ceres::Problem problem;
  const LossShape shape{options.loss, options.loss_scale};
  std::vector<const OutputErrorCost<N>*> costs;  // owned by `problem`
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    auto* cost = new OutputErrorCost<N>(experiments[e].u().data(), experiments[e].y().data(),
                                        counts[e], experiments[e].Ts(), shape);
    costs.push_back(cost);
    double* block = refined.parameters.experiments[e].data();
    problem.AddResidualBlock(cost, nullptr, dynamics.data(), block);
    if (initial[e] != InitialCondition::kEstimate) {
      block[0] = initial[e] == InitialCondition::kRest ? 0.0 : experiments[e].u().front();
      problem.SetManifold(block, new ceres::SubsetManifold(2, {0}));
    }
  }
  problem.SetParameterLowerBound(dynamics.data(), N + 1, 0.0);
  problem.SetParameterUpperBound(dynamics.data(), N + 1, max_delay_samples);
  // Poles far beyond the Nyquist frequency are invisible in sampled data: an unneeded
  // extra order drifts there along a flat valley, one slow iteration after another. Cap
  // the coefficients at those of poles at ten times the Nyquist frequency.
  const double w_max = kPoleLimitOverNyquist * std::numbers::pi / experiments.front().Ts();
  for (int i = 0; i < N; ++i) {
    double& p = dynamics[static_cast<std::size_t>(i) + 1];
    if constexpr (N == 1) {
      const double lower = -std::log(w_max);  // tau >= 1/w_max
      p = std::max(p, lower);
      problem.SetParameterLowerBound(dynamics.data(), 1, lower);
    } else {
      // a_(i+1) <= C(N, i+1) w_max^(i+1): the coefficient of N poles at w_max.
      const double binomial = N == 2 ? (i == 0 ? 2.0 : 1.0) : (i == 2 ? 1.0 : 3.0);
      const double upper = std::log(binomial) + (i + 1) * std::log(w_max);
      p = std::min(p, upper);
      problem.SetParameterUpperBound(dynamics.data(), i + 1, upper);
    }
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type =
      experiments.size() > 1 ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = with_covariance
                                  ? std::min(options.max_iterations, kFinalMaxIterations)
                                  : options.max_iterations;
  // Tight enough for 1e-6 relative parameters on noise-free data (where the cost falls by
  // orders of magnitude per iteration), loose enough not to polish noise.
  solver.function_tolerance = 1e-10;
  solver.parameter_tolerance = 1e-10;
  solver.gradient_tolerance = 1e-14;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solve(solver, &problem, &refined.summary);

  refined.parameters.cost = 0.0;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    refined.parameters.cost += SumSquares<N>(
        dynamics.data(), refined.parameters.experiments[e].data(), experiments[e], counts[e]);
  }

  if (!with_covariance) return refined;

  // The normal matrix of the solved problem, streamed sample by sample, then factored.
  constexpr int P = DynamicsSize<N>();
  const Eigen::Index columns = P + 2 * static_cast<Eigen::Index>(experiments.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(columns, columns);
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    costs[e]->AccumulateNormalMatrix(dynamics.data(), refined.parameters.experiments[e].data(),
                                     normal, P + 2 * static_cast<Eigen::Index>(e));
  }
  // R = Lambda^(1/2) V^T (symmetric eigendecomposition: defined for a singular matrix too,
  // which ceres::Covariance then reports as rank deficient).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const Eigen::VectorXd roots = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  Eigen::MatrixXd root = roots.asDiagonal() * eigen.eigenvectors().transpose();
  // One parameter block holding every parameter: Ceres orders blocks by address, and a
  // single block keeps the arithmetic, and so the result, the same from run to run.
  std::vector<double> all(dynamics.begin(), dynamics.end());
  std::vector<int> fixed;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const auto& block = refined.parameters.experiments[e];
    if (initial[e] != InitialCondition::kEstimate) fixed.push_back(static_cast<int>(all.size()));
    all.insert(all.end(), block.begin(), block.end());
  }
  ceres::Problem compact;
  compact.AddResidualBlock(
      new NormalEquationResidual(std::move(root), {static_cast<int>(all.size())}), nullptr,
      all.data());
  if (!fixed.empty()) {
    compact.SetManifold(all.data(), new ceres::SubsetManifold(static_cast<int>(all.size()), fixed));
  }

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  refined.experiment_covariance.resize(experiments.size());
  const std::vector<std::pair<const double*, const double*>> blocks = {{all.data(), all.data()}};
  if (covariance.Compute(blocks, &compact)) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(all.size(),
                                                                             all.size());
    covariance.GetCovarianceBlock(all.data(), all.data(), c.data());
    refined.dynamics_covariance = c.topLeftCorner(P, P);
    for (std::size_t e = 0; e < experiments.size(); ++e) {
      const Eigen::Index at = P + 2 * static_cast<Eigen::Index>(e);
      refined.experiment_covariance[e] = c.block<2, 2>(at, at);
    }
  }
  return refined;
}

// Reported parameters (num/den form) and the Jacobian of the map from the internal ones.
template <int N>
std::vector<Parameter> Report(const std::vector<double>& dynamics, double Ts,
                              const std::optional<Eigen::MatrixXd>& covariance, double variance) {
  constexpr int P = DynamicsSize<N>();
  const std::array<double, N> a = Denominator<double, N>(dynamics.data() + 1);
  const double K = dynamics[0];
  std::vector<Parameter> parameters;
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(N + 2, P);  // rows: reported
  if constexpr (N == 1) {
    const double tau = std::exp(dynamics[1]);
    parameters = {{"K", K, {}}, {"tau", tau, {}}};
    jacobian(0, 0) = 1.0;
    jacobian(1, 1) = tau;
  } else {
    const double a0 = a[N - 1];
    parameters.push_back({"b0", K * a0, {}});
    // d b0 = a0 dK + K d a0
    jacobian(0, 0) = a0;
    const char* names[] = {"a2", "a1", "a0"};
    for (int i = 0; i < N; ++i) parameters.push_back({names[3 - N + i], a[i], {}});
    if constexpr (N == 2) {
      jacobian(1, 1) = a[0];
      jacobian(2, 2) = a[1];
      jacobian(0, 2) = K * a[1];
    } else {
      const double e2 = a[1] - a[2] / a[0];  // e^p2
      jacobian(1, 1) = a[0];                 // a2 = e^p1
      jacobian(2, 1) = -a[2] / a[0];         // a1 = a0/a2 + e^p2
      jacobian(2, 2) = e2;
      jacobian(2, 3) = a[2] / a[0];
      jacobian(3, 3) = a[2];  // a0 = e^p3
      jacobian(0, 3) = K * a[2];
    }
  }
  parameters.push_back({"delay_s", dynamics[N + 1] * Ts, {}});
  jacobian(N + 1, N + 1) = Ts;
  if (covariance) {
    const Eigen::MatrixXd reported = jacobian * *covariance * jacobian.transpose() * variance;
    for (int i = 0; i < N + 2; ++i) {
      const double v = reported(i, i);
      if (std::isfinite(v) && v >= 0.0) {
        parameters[static_cast<std::size_t>(i)].stddev = std::sqrt(v);
      }
    }
  }
  return parameters;
}

template <int N>
analysis::ProcessModel ModelOf(const std::vector<double>& dynamics, double Ts) {
  const std::array<double, N> a = Denominator<double, N>(dynamics.data() + 1);
  const double theta = dynamics[N + 1] * Ts;
  if constexpr (N == 1) {
    return analysis::ProcessModel::FirstOrder(dynamics[0], std::exp(dynamics[1]), theta);
  }
  if constexpr (N == 2) {
    return analysis::ProcessModel::SecondOrder(dynamics[0] * a[1], a[0], a[1], theta);
  }
  if constexpr (N == 3) {
    return analysis::ProcessModel::ThirdOrder(dynamics[0] * a[2], a[0], a[1], a[2], theta);
  }
}

// A start seen as a fit of order N, to seed the order above from it.
template <int N>
ProcessFit AsFit(const Start& start, double Ts, InitialCondition initial) {
  ProcessFit fit;
  fit.model = ModelOf<N>(start.dynamics, Ts);
  for (const auto& block : start.experiments) {
    fit.experiments.push_back({block[1], block[0], {}, {}, initial});
  }
  return fit;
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

// Implausible estimated start: the slowest time constant longer than the record, or a
// pre-record level far outside the recorded input range.
template <int N>
std::string Implausibility(const Refined& refined, const Refined* fixed,
                           const std::vector<IoData>& experiments) {
  const analysis::ProcessModel model =
      ModelOf<N>(refined.parameters.dynamics, experiments.front().Ts());
  // dynamics[0] is the static gain K in every order.
  if (fixed != nullptr && refined.parameters.dynamics[0] * fixed->parameters.dynamics[0] < 0.0) {
    return fmt::format(
        "the estimated level needs a static gain of {:.3g}, of the opposite sign "
        "to the {:.3g} of the fixed hypothesis",
        refined.parameters.dynamics[0], fixed->parameters.dynamics[0]);
  }
  double slowest = 0.0;
  for (const auto& pole : model.ToTransferFunction().Poles()) {
    slowest = std::max(slowest, 1.0 / std::max(1e-300, -pole.real()));
  }
  if (slowest > experiments.front().duration_s()) {
    return fmt::format(
        "the estimated level needs a time constant of {:.3g} s, longer than the record", slowest);
  }
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const auto [lo, hi] = std::minmax_element(experiments[e].u().begin(), experiments[e].u().end());
    const double range = *hi - *lo;
    const double level = refined.parameters.experiments[e][0];
    if (level < *lo - range || level > *hi + range) {
      return fmt::format("the estimated pre-record level {:.3g} lies far outside the input range",
                         level);
    }
  }
  return {};
}

template <int N>
ProcessFit FitOrder(const std::vector<IoData>& experiments, const ProcessFitOptions& options) {
  const double Ts = experiments.front().Ts();
  std::vector<std::size_t> counts;
  std::size_t shortest = std::numeric_limits<std::size_t>::max();
  for (const IoData& data : experiments) {
    const std::size_t count =
        std::min(options.estimation_samples.value_or(data.size()), data.size());
    counts.push_back(count);
    shortest = std::min(shortest, count);
  }
  const double max_delay_s =
      options.max_delay_s.value_or(kDefaultDelayFraction * static_cast<double>(shortest) * Ts);
  const double max_delay_samples = max_delay_s / Ts;
  if (static_cast<double>(shortest) < max_delay_samples + 10.0 * (N + 2)) {
    throw InvalidInput(
        fmt::format("the estimation record ({} samples) is too short for a deadtime scan up to "
                    "{:.4g} s ({:.4g} "
                    "samples)",
                    shortest, max_delay_s, max_delay_samples));
  }

  std::vector<std::size_t> coarse(counts.size());
  const auto coarse_length =
      static_cast<std::size_t>(std::max<double>(kCoarseSamples, 4.0 * max_delay_samples));
  for (std::size_t e = 0; e < counts.size(); ++e) coarse[e] = std::min(counts[e], coarse_length);

  // Hypotheses for the initial condition: the one asked for; with kEstimate also the two
  // fixed ones, to fall back on when the estimate is implausible.
  std::vector<InitialCondition> hypotheses = {options.initial};
  if (options.initial == InitialCondition::kEstimate && options.seed == nullptr) {
    hypotheses = {InitialCondition::kEstimate, InitialCondition::kRest, InitialCondition::kSteady};
  }

  struct Outcome {
    bool valid = false;
    Refined refined;
    std::vector<InitialCondition> initial;
    int iterations = 0;
  };
  // Each hypothesis is an independent problem: solve them on separate threads. Results go
  // to fixed slots, so the outcome does not depend on the scheduling.
  std::vector<Outcome> outcomes(hypotheses.size());
  auto solve_hypothesis = [&](std::size_t index) {
    const InitialCondition hypothesis = hypotheses[index];
    std::vector<InitialCondition> initial(experiments.size(), hypothesis);
    std::vector<Start> starts;
    if (options.seed != nullptr) {
      for (std::size_t e = 0; e < experiments.size(); ++e) {
        initial[e] = options.seed->experiments[e].initial;
      }
      if constexpr (N > 1) starts = StartsFromLowerOrder<N>(*options.seed, Ts);
    }
    if (starts.empty()) {
      starts = ScanDelays(experiments, coarse, static_cast<int>(std::floor(max_delay_samples)),
                          hypothesis);
      if constexpr (N > 1) {
        // Lift the order-1 starts: an extra pole five times faster.
        std::vector<Start> lifted;
        for (const Start& s : starts) {
          const ProcessFit first = AsFit<1>(s, Ts, hypothesis);
          for (const Start& second : StartsFromLowerOrder<2>(first, Ts)) {
            if constexpr (N == 2) {
              lifted.push_back(second);
            } else {
              lifted.push_back(
                  StartsFromLowerOrder<3>(AsFit<2>(second, Ts, hypothesis), Ts).front());
            }
          }
        }
        starts = std::move(lifted);
      }
    }
    if (starts.empty()) return;
    Outcome best;
    best.valid = true;
    best.refined.parameters.cost = std::numeric_limits<double>::infinity();
    best.initial = initial;
    for (Start& start : starts) {
      Refined refined = Refine<N>(experiments, coarse, std::move(start), initial, options,
                                  max_delay_samples, /*with_covariance=*/false);
      best.iterations += static_cast<int>(refined.summary.iterations.size());
      if (refined.parameters.cost < best.refined.parameters.cost) best.refined = std::move(refined);
    }
    outcomes[index] = std::move(best);
  };
  {
    std::vector<std::jthread> workers;
    for (std::size_t i = 1; i < hypotheses.size(); ++i) workers.emplace_back(solve_hypothesis, i);
    solve_hypothesis(0);
  }

  ProcessFit fit;
  if (std::none_of(outcomes.begin(), outcomes.end(), [](const Outcome& o) { return o.valid; })) {
    fit.converged = false;
    fit.termination = "NO_START";
    fit.message = "the deadtime scan found no usable start";
    return fit;
  }
  std::size_t chosen = 0;
  const auto cost = [&](std::size_t i) {
    return outcomes[i].valid ? outcomes[i].refined.parameters.cost
                             : std::numeric_limits<double>::infinity();
  };
  if (hypotheses.size() > 1) {
    // Slots: estimate, rest, steady. The estimate wins unless implausible (or absent);
    // otherwise the better fixed hypothesis.
    const std::size_t fixed = cost(2) < cost(1) ? 2 : 1;
    const Refined* fixed_fit = outcomes[fixed].valid ? &outcomes[fixed].refined : nullptr;
    const std::string why = outcomes[0].valid
                                ? Implausibility<N>(outcomes[0].refined, fixed_fit, experiments)
                                : std::string("the scan found no start for it");
    if (why.empty()) {
      fit.initial_condition_note =
          fmt::format("initial condition estimated (SSR {:.4g}; rest {:.4g}, steady {:.4g})",
                      cost(0), cost(1), cost(2));
    } else {
      chosen = fixed;
      fit.initial_condition_note =
          fmt::format("initial condition '{}' used: {}", InitialName(hypotheses[fixed]), why);
    }
  } else {
    fit.initial_condition_note =
        fmt::format("initial condition '{}'", InitialName(outcomes[0].initial.front()));
  }
  if (!outcomes[chosen].valid) {
    fit.converged = false;
    fit.termination = "NO_START";
    fit.message = "the deadtime scan found no usable start";
    return fit;
  }
  Outcome& outcome = outcomes[chosen];
  // The winner, refined on prefixes ten times longer each until the whole estimation
  // record, the last time with its covariance: each stage starts close to its optimum.
  Start parameters = outcome.refined.parameters;
  for (std::size_t length = coarse_length * kStageGrowth;; length *= kStageGrowth) {
    std::vector<std::size_t> stage(counts.size());
    bool whole = true;
    for (std::size_t e = 0; e < counts.size(); ++e) {
      stage[e] = std::min(counts[e], length);
      whole = whole && stage[e] == counts[e];
    }
    if (whole) break;
    Refined step = Refine<N>(experiments, stage, parameters, outcome.initial, options,
                             max_delay_samples, /*with_covariance=*/false);
    outcome.iterations += static_cast<int>(step.summary.iterations.size());
    parameters = std::move(step.parameters);
  }
  const Refined refined = Refine<N>(experiments, counts, std::move(parameters), outcome.initial,
                                    options, max_delay_samples, /*with_covariance=*/true);
  outcome.iterations += static_cast<int>(refined.summary.iterations.size());
  const std::vector<double>& dynamics = refined.parameters.dynamics;

  fit.model = ModelOf<N>(dynamics, Ts);
  fit.estimation_samples = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
  int free_parameters = N + 2;
  for (const InitialCondition c : outcome.initial) {
    free_parameters += c == InitialCondition::kEstimate ? 2 : 1;
  }
  fit.free_parameters = free_parameters;
  fit.sum_squared_residuals = refined.parameters.cost;
  const double dof = static_cast<double>(fit.estimation_samples) - free_parameters;
  const double variance = dof > 0 ? fit.sum_squared_residuals / dof : 0.0;
  fit.parameters = Report<N>(dynamics, Ts, refined.dynamics_covariance, variance);
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    ExperimentFit experiment;
    experiment.initial_input_level = refined.parameters.experiments[e][0];
    experiment.output_offset = refined.parameters.experiments[e][1];
    experiment.initial = outcome.initial[e];
    if (refined.experiment_covariance[e]) {
      const Eigen::Matrix2d c = *refined.experiment_covariance[e] * variance;
      if (c(1, 1) >= 0) experiment.output_offset_stddev = std::sqrt(c(1, 1));
      if (outcome.initial[e] == InitialCondition::kEstimate && c(0, 0) >= 0) {
        experiment.initial_input_level_stddev = std::sqrt(c(0, 0));
      }
    }
    fit.experiments.push_back(experiment);
  }
  const ceres::Solver::Summary& summary = refined.summary;
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.termination = ceres::TerminationTypeToString(summary.termination_type);
  fit.message = summary.message;
  fit.iterations = 0;
  for (const Outcome& o : outcomes) fit.iterations += o.iterations;
  fit.final_cost = summary.final_cost;
  return fit;
}

}  // namespace

bool ProcessFitOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (order < 1 || order > 3) return fail(fmt::format("order {} is not 1, 2 or 3", order));
  if (max_delay_s && !(std::isfinite(*max_delay_s) && *max_delay_s >= 0.0)) {
    return fail(fmt::format("max delay {} s is not finite and >= 0", *max_delay_s));
  }
  if (!(std::isfinite(loss_scale) && loss_scale > 0.0)) {
    return fail(fmt::format("robust loss scale {} is not positive", loss_scale));
  }
  if (max_iterations < 1) return fail(fmt::format("max iterations {} is below 1", max_iterations));
  if (estimation_samples && *estimation_samples < IoData::kMinSamples) {
    return fail(fmt::format("estimation samples {} are fewer than {}", *estimation_samples,
                            IoData::kMinSamples));
  }
  if (seed != nullptr && seed->model.order() + 1 != order) {
    return fail(fmt::format("a seed of order {} cannot start a fit of order {}",
                            seed->model.order(), order));
  }
  return true;
}

std::string ProcessFit::BriefReport() const {
  return fmt::format("order {}: {} after {} iterations, SSR {:.6g} over {} samples; {}",
                     model.order(), termination, iterations, sum_squared_residuals,
                     estimation_samples, initial_condition_note);
}

ProcessFit FitProcessModel(const std::vector<IoData>& experiments,
                           const ProcessFitOptions& options) {
  // Library code never prints: keep Ceres' glog warnings (e.g. a rank-deficient covariance,
  // which is reported here as absent standard deviations) off the user's terminal.
  static const bool silenced = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    return true;
  }();
  (void)silenced;
  ThrowIfInvalid(options);
  if (experiments.empty()) throw InvalidInput("no experiments to fit");
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const IoData& data = experiments[e];
    if (std::abs(data.Ts() - experiments.front().Ts()) > 1e-9 * experiments.front().Ts()) {
      throw InvalidInput(
          fmt::format("experiment {} has Ts {} s, experiment 1 {} s; resample to one Ts", e + 1,
                      data.Ts(), experiments.front().Ts()));
    }
    const auto [lo, hi] = std::minmax_element(data.u().begin(), data.u().end());
    if (*lo == *hi) {
      throw InvalidInput(fmt::format(
          "experiment {}: the input never changes ({}): nothing to identify", e + 1, *lo));
    }
    if (options.seed != nullptr && options.seed->experiments.size() != experiments.size()) {
      throw InvalidInput("the seed fit has a different number of experiments");
    }
  }
  switch (options.order) {
    case 1:
      return FitOrder<1>(experiments, options);
    case 2:
      return FitOrder<2>(experiments, options);
    default:
      return FitOrder<3>(experiments, options);
  }
}

std::vector<double> SimulateFit(const ProcessFit& fit, std::size_t experiment, const IoData& data) {
  if (experiment >= fit.experiments.size()) {
    throw InvalidInput(fmt::format("experiment {} is not in the fit ({} experiments)",
                                   experiment + 1, fit.experiments.size()));
  }
  const analysis::SampledPlant plant(fit.model.ToTransferFunction(), data.Ts());
  const ExperimentFit& e = fit.experiments[experiment];
  analysis::InitialState start;
  start.u_before = e.initial_input_level;
  start.x = analysis::SteadyState(plant, e.initial_input_level);
  std::vector<double> y = analysis::Simulate(plant, data.u(), start);
  for (double& v : y) v += e.output_offset;
  return y;
}

}  // namespace identune::ident
