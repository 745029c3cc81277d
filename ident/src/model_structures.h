// The model structures the process fit knows (private to ident), one definition each.
//
// A structure is everything the output-error fit (process_fit.cpp) and the model draws
// (model_draws.cpp) need to know about one model family:
//   - its raw parameters, the dynamics block the solver moves, with named indices (kGain,
//     kDelaySamples, ...), and its size kSize;
//   - the transform from the raw parameters to the model, chosen so that every raw vector
//     gives a model of the class (stable by construction), and the solver's bounds on them;
//   - the reported parameters (kNames), their values and the Jacobian of the map from the
//     raw ones, through which the covariance is carried over (delta method);
//   - its code (kStructure, analysis::ProcessStructure: the registry dispatches on it) and
//     whether it integrates (kIntegrating: its raw block then holds the input offset u0);
//   - the starts from its seed structure (Lower, ProcessStructure::Seed(); void: a root,
//     whose ScanDelays and ScanStart hooks start it by a deadtime scan: P1D's ARX scan,
//     P0DI's scan on the differenced output);
//   - its simulation through the shared plant step, for double and for dual numbers;
//   - the way back from reported values to a model, refusing values outside the class;
//   - its fit hooks, where the fit (fit_structure.h) asks the structure rather than naming
//     a family: the starts (kLiftedStartsKept, SelectStarts, kGainTerms, InputBounds:
//     StartHooks), the deadtime search (DelayInterval, NextDelay: ContinuousDelay or
//     FeedthroughDelay) and the initial-condition hypotheses (kStartsAtSteadyState,
//     InitialHypotheses, kInitialFromSeed, kInitialConditionNote, PreRecordInput:
//     HeldLevelStart or the integrators' own).
// The fit is written once against this interface and names no structure but through it.
// To add a structure, define it (here, or wherever fit_structure.h is included: the fit
// template FitStructure<S> takes any definition) and, for the CLI to offer it, append it
// to Registry.
//
// The all-pole structures with deadtime, K e^(-theta s) / (den(s)/a_N) with a monic den of
// order N, share their raw layout [K, p1..pN, theta in samples], their simulation and their
// starts (AllPoleLag); each defines its own transform p -> den and its report:
//   order 1: tau = e^p1                              (den = s + 1/tau)
//   order 2: a1 = e^p1, a0 = e^p2
//   order 3: a2 = e^p1, a0 = e^p3, a1 = a0/a2 + e^p2  (Routh-Hurwitz: exactly the stable cubics)
//
// The zero structures P1DZ..P3DZ (WithZero<Lag>) add one raw parameter to the lag's layout,
// the zero's time constant Tz (any real: the zero -1/Tz lies in either half plane), with
// numerator K aN (Tz s + 1): [K, p1..pN, theta/Ts, Tz]. Their poles are the lag's.
//
// The integrating structures P0DI..P2DI (Integrating<N, Lag>) are the lag of order N times
// 1/s, simulated as the canonical form of s (s^N + a1 s^(N-1) + ... + aN) (a zero
// eigenvalue, exact in the same ZOH kernel); their raw layout ends with the input offset u0,
// shared by every experiment, and the linear part is driven by v = u - u0 (input_map.h):
// [K, p1..pN, theta/Ts, u0], b0 = K aN (K aN = K for N = 0). An integrator has no steady
// state for a non-zero constant input, so the initial condition is always "at rest with
// respect to v": the state is 0, the pre-record input u0 (v = 0), and the experiment's
// output offset is its initial output; the level of the experiment block is not used.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "fit_start.h"
#include "identune/analysis/input_map.h"
#include "identune/analysis/plant_step.h"
#include "identune/analysis/process_model.h"
#include "identune/analysis/process_structure.h"
#include "identune/analysis/zoh_kernel.h"
#include "identune/ident/io_data.h"
#include "identune/ident/process_fit.h"

namespace identune::analysis {
// Dual numbers pass through the generic ZOH kernel; their value is the real part.
template <typename T, int N>
struct ScalarValue<ceres::Jet<T, N>> {
  static double Of(const ceres::Jet<T, N>& value) { return value.a; }
};
}  // namespace identune::analysis

namespace identune::ident::structures {

/// A box constraint on one raw parameter (an infinite side: none).
struct Bound {
  int index = 0;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

/// The reported parameters of a raw vector: values in the order of the structure's kNames,
/// and d(reported)/d(raw), rows reported, columns raw.
struct Reported {
  std::vector<double> values;
  Eigen::MatrixXd jacobian;
};

constexpr double Binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

/// The canonical state of the monic a1..aN through the ZOH `zoh`, from the steady state of
/// the pre-record input `level` (the delay line holds it too): output(k, x[k]) for
/// k < count, then x[k+1] from the delayed input. Shared by the all-pole and zero structures.
template <typename T, int N, typename Input, typename Output>
void SimulateCanonical(const analysis::AllPoleZoh<T, N>& zoh, const std::array<T, N>& a,
                       const T& level, Input u, std::size_t count, Output&& output) {
  std::array<T, N> x{};
  for (int i = 0; i < N; ++i) x[i] = static_cast<T>(0.0);
  // The canonical form's continuous equilibrium, exact; analysis::SteadyState solves the
  // sampled map's fixed point instead (simulation.h says why both).
  x[N - 1] = level / a[N - 1];
  // The step's indices are PlantDelay's (plant_step.h); the record replaces its ring.
  const analysis::PlantDelay delay{zoh.delay_samples, false};
  std::array<T, N> next{};
  for (std::size_t k = 0; k < count; ++k) {
    output(k, x);
    const std::ptrdiff_t j_old = delay.old_index(static_cast<std::ptrdiff_t>(k));
    // Recorded inputs are plain numbers (Input = const double*): multiplying by a double
    // is cheaper than by a dual number, and this is the innermost loop of every fit. Before
    // the record the input is the estimated level (a dual number). Behind a dead zone the
    // input is a DeadZoneInput, whose samples are dual numbers.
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

/// The extra pole [rad/s] a structure adds to the fit of the one below it: five times faster
/// than that model's fastest pole (at least 5e-6 rad/s).
inline double ExtraPole(const analysis::ProcessModel& lower) {
  double fastest = 0.0;
  for (const auto& pole : lower.ToTransferFunction().Poles()) {
    fastest = std::max(fastest, std::abs(pole));
  }
  return 5.0 * std::max(fastest, 1e-6);
}

// ---------------------------------------------------------------------------------------
// The fit hooks' common definitions, which a structure inherits and overrides by defining a
// member of the same name.

/// The start hooks most structures take.
struct StartHooks {
  /// Lifting the scan's starts through this structure to a richer one (LiftScanStart), the
  /// starts kept from this structure's StartsFrom of each lower start: the first.
  static constexpr std::size_t kLiftedStartsKept = 1;
  /// Raw entries t besides K in which the output is linear as K t (FitGains solves for K
  /// and each K t by least squares): none.
  static constexpr std::array<int, 0> kGainTerms{};
  /// The starts to refine, from those of StartsFrom or the lifted scan (not empty): all.
  static void SelectStarts(std::vector<fitting::Start>& /*starts*/,
                           const fitting::StartContext& /*context*/) {}
  /// Bounds that the estimation input's range puts on the raw parameters: none.
  static std::vector<Bound> InputBounds(double /*u_min*/, double /*u_max*/) { return {}; }
};

/// The deadtime of a strictly proper structure: the cost is smooth in it over the whole
/// range, and one solve moves it anywhere in [0, max] samples; no search beyond the solves.
struct ContinuousDelay {
  /// The deadtime interval [samples] of one solve from `delay_samples`.
  static std::pair<double, double> DelayInterval(double /*delay_samples*/,
                                                 double max_delay_samples) {
    return {0.0, max_delay_samples};
  }
  /// The deadtime [samples] to solve from next after a solve ended at `delay_samples`, or
  /// none: the search is over.
  static std::optional<double> NextDelay(double /*delay_samples*/, double /*max_delay_samples*/) {
    return std::nullopt;
  }
};

/// The deadtime of a biproper structure, whose feedthrough reads the input sample
/// L = ceil(theta/Ts) back: the cost steps at every whole sample of deadtime, a step the
/// derivatives do not see and the solver cannot cross (every step across it fails, the trust
/// region collapses). A solve holds L, theta in (L - 1, L] samples, where the cost is smooth
/// and exact; a search moves to the neighbouring sample on whichever edge of (L - 1, L] the
/// deadtime ended, and stops at an interior optimum or at the record's bounds (FitStructure
/// also stops after a few moves without improvement).
struct FeedthroughDelay {
  static std::pair<double, double> DelayInterval(double delay_samples, double max_delay_samples) {
    const double L = std::ceil(delay_samples - 1e-9);
    const double upper = std::min(max_delay_samples, L);
    return {std::min(upper, std::max(0.0, L - 1.0 + 1e-6)), upper};
  }
  static std::optional<double> NextDelay(double delay_samples, double max_delay_samples) {
    const double L = std::ceil(delay_samples - 1e-9);
    double next = 0.0;
    if (delay_samples >= L - 1e-6) {
      next = L + 0.5;
    } else if (delay_samples <= L - 1.0 + 1e-5 && L >= 1.0) {
      next = L - 1.5;
    } else {
      return std::nullopt;  // inside its interval: a smooth optimum
    }
    if (next < 0.0 || next > max_delay_samples) return std::nullopt;
    return next;
  }
};

/// The initial-condition hooks of a structure with a steady state: simulated from the
/// steady state of a pre-record input level u_pre, estimated or fixed at rest (0) or at
/// u[0] (process_fit.h).
struct HeldLevelStart {
  /// The simulation starts at a steady state, so the model must have one (Admissible).
  static constexpr bool kStartsAtSteadyState = true;
  /// The hypotheses compared for `asked`: with kEstimate and no seed, also the two fixed
  /// ones, to fall back on when the estimate is implausible.
  static std::vector<InitialCondition> InitialHypotheses(InitialCondition asked, bool seeded) {
    if (asked == InitialCondition::kEstimate && !seeded) {
      return {InitialCondition::kEstimate, InitialCondition::kRest, InitialCondition::kSteady};
    }
    return {asked};
  }
  /// A seeded fit keeps the seed's initial condition per experiment.
  static constexpr bool kInitialFromSeed = true;
  /// The fit's note on its initial condition, when it is the structure's own (empty: the
  /// fit says which hypothesis it chose and why).
  static constexpr std::string_view kInitialConditionNote{};
  /// The reported pre-record input level: the experiment block's.
  static double PreRecordInput(const double* /*dynamics*/, double level) { return level; }
};

/// What every all-pole structure of order N shares; `Lag` supplies Denominator (raw poles
/// -> a1..aN) and InternalFromDenominator (its inverse on the stable denominators).
template <typename Lag, int N>
struct AllPoleLag : StartHooks, ContinuousDelay, HeldLevelStart {
  static constexpr int kOrder = N;
  static constexpr analysis::ProcessStructure kStructure{N, false, false};
  static constexpr bool kIntegrating = false;
  // The raw dynamics block [K, p1..pN, theta / Ts].
  static constexpr int kGain = 0;           ///< static gain K, in every order
  static constexpr int kFirstPole = 1;      ///< p1..pN at kFirstPole + i
  static constexpr int kDelaySamples = N + 1;  ///< deadtime in samples, bounded to [0, max]
  static constexpr int kSize = N + 2;

  /// y_model[k] = b0 x_N[k] + offset for k < count, `sink(k, y_model)`, the state starting
  /// at the steady state of the pre-record input `level` (the delay line holds it too).
  template <typename T, typename Input, typename Sink>
  static void Simulate(const T* dynamics, const T& level, const T& offset, Input u,
                       std::size_t count, double Ts, Sink&& sink) {
    const std::array<T, N> a = Lag::template Denominator<T>(dynamics + kFirstPole);
    const T b0 = dynamics[kGain] * a[N - 1];
    const T theta_s = dynamics[kDelaySamples] * Ts;
    const analysis::AllPoleZoh<T, N> zoh = analysis::DiscretizeAllPole<T, N>(a, theta_s, Ts);
    SimulateCanonical<T, N>(zoh, a, level, u, count, [&](std::size_t k, const std::array<T, N>& x) {
      sink(k, b0 * x[N - 1] + offset);
    });
  }

  /// The raw vector of a model of this structure (the inverse of Lag::Model).
  static std::vector<double> RawOf(const analysis::ProcessModel& model, double Ts) {
    std::array<double, N> a{};
    for (int i = 0; i < N; ++i) a[i] = model.den()[static_cast<std::size_t>(i) + 1];
    const std::array<double, N> internal = Lag::InternalFromDenominator(a);
    std::vector<double> dynamics(kSize);
    dynamics[kGain] = *model.StaticGain();
    std::copy(internal.begin(), internal.end(), dynamics.begin() + kFirstPole);
    dynamics[kDelaySamples] = model.theta() / Ts;
    return dynamics;
  }

  /// Raw starts from a fitted model of order N - 1: an extra pole five times faster than
  /// its fastest one, with and without moving that pole's lag out of the deadtime.
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& lower,
                                                     double Ts) {
    const std::vector<double>& den = lower.den();  // monic, order N - 1
    const double p = ExtraPole(lower);
    // (s^(N-1) + c1 s^(N-2) + ... ) (s + p)
    std::array<double, N> a{};
    for (int i = 0; i < N; ++i) {
      const double c_i =
          i + 1 < static_cast<int>(den.size()) ? den[static_cast<std::size_t>(i) + 1] : 0.0;
      const double c_prev = den[static_cast<std::size_t>(i)];
      a[i] = c_i + p * c_prev;
    }
    const std::array<double, N> internal = Lag::InternalFromDenominator(a);
    const double K = *lower.StaticGain();
    std::vector<std::vector<double>> starts;
    for (const double shift_s : {0.0, 1.0 / p}) {
      std::vector<double> dynamics(kSize);
      dynamics[kGain] = K;
      std::copy(internal.begin(), internal.end(), dynamics.begin() + kFirstPole);
      dynamics[kDelaySamples] = std::max(0.0, lower.theta() - shift_s) / Ts;
      starts.push_back(std::move(dynamics));
    }
    return starts;
  }

 protected:
  // Poles far beyond the Nyquist frequency are invisible in sampled data: an unneeded extra
  // order drifts there along a flat valley, one slow iteration after another. For orders
  // whose raw poles are logarithms of coefficients: a_(i+1) <= C(N, i+1) w_max^(i+1), the
  // coefficients of N poles at w_max.
  static std::vector<Bound> CoefficientCaps(double w_max) {
    std::vector<Bound> bounds;
    for (int i = 0; i < N; ++i) {
      Bound bound;
      bound.index = kFirstPole + i;
      bound.upper = std::log(Binomial(N, i + 1)) + (i + 1) * std::log(w_max);
      bounds.push_back(bound);
    }
    return bounds;
  }
};

/// K e^(-theta s) / (tau s + 1); raw [K, ln tau, theta / Ts].
struct FirstOrderLag : AllPoleLag<FirstOrderLag, 1> {
  using Lower = void;
  static constexpr std::array<std::string_view, 3> kNames = {"K", "tau", "delay_s"};

  /// The root's scan (every structure of its seed chain starts from it): the whole delays
  /// the scan tries, up to `max_delay_samples`, and the start at each, by first-order ARX.
  static std::vector<std::vector<int>> ScanDelays(const std::vector<IoData>& experiments,
                                                  const std::vector<std::size_t>& counts,
                                                  int max_delay_samples) {
    return fitting::CandidateDelays(experiments, counts, max_delay_samples, false);
  }
  static std::optional<fitting::Start> ScanStart(const std::vector<IoData>& experiments,
                                                 const std::vector<std::size_t>& counts, int d,
                                                 InitialCondition hypothesis) {
    return fitting::DelayStart(experiments, counts, d, hypothesis);
  }

  template <typename T>
  static std::array<T, 1> Denominator(const T* p) {
    using std::exp;
    return {exp(-p[0])};  // 1/tau, tau = e^p1
  }
  static std::array<double, 1> InternalFromDenominator(const std::array<double, 1>& a) {
    return {-std::log(a[0])};
  }
  /// The raw vector of a first-order model (the deadtime scan's starts).
  static std::vector<double> Dynamics(double K, double tau, double delay_samples) {
    std::vector<double> dynamics(kSize);
    dynamics[kGain] = K;
    dynamics[kFirstPole] = std::log(tau);
    dynamics[kDelaySamples] = delay_samples;
    return dynamics;
  }
  /// tau >= 1/w_max (see CoefficientCaps).
  static std::vector<Bound> Bounds(double w_max) {
    Bound bound;
    bound.index = kFirstPole;
    bound.lower = -std::log(w_max);
    return {bound};
  }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    return analysis::ProcessModel::FirstOrder(
        dynamics[kGain], std::exp(dynamics[kFirstPole]), dynamics[kDelaySamples] * Ts);
  }
  static Reported Report(const double* dynamics, double Ts) {
    const double tau = std::exp(dynamics[kFirstPole]);
    Reported r{{dynamics[kGain], tau, dynamics[kDelaySamples] * Ts},
               Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    r.jacobian(0, kGain) = 1.0;
    r.jacobian(1, kFirstPole) = tau;
    r.jacobian(2, kDelaySamples) = Ts;
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(std::span<const double, 3> v) {
    const double K = v[0], tau = v[1], theta = v[2];
    if (!(std::isfinite(K) && std::isfinite(tau) && tau > 0.0 && std::isfinite(theta) &&
          theta >= 0.0)) {
      return std::nullopt;
    }
    return analysis::ProcessModel::FirstOrder(K, tau, theta);
  }
};

/// b0 e^(-theta s) / (s^2 + a1 s + a0), b0 = K a0; raw [K, ln a1, ln a0, theta / Ts].
struct SecondOrderLag : AllPoleLag<SecondOrderLag, 2> {
  using Lower = FirstOrderLag;
  static constexpr std::array<std::string_view, 4> kNames = {"b0", "a1", "a0", "delay_s"};

  template <typename T>
  static std::array<T, 2> Denominator(const T* p) {
    using std::exp;
    return {exp(p[0]), exp(p[1])};
  }
  static std::array<double, 2> InternalFromDenominator(const std::array<double, 2>& a) {
    return {std::log(a[0]), std::log(a[1])};
  }
  static std::vector<Bound> Bounds(double w_max) { return CoefficientCaps(w_max); }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const std::array<double, 2> a = Denominator<double>(dynamics + kFirstPole);
    return analysis::ProcessModel::SecondOrder(dynamics[kGain] * a[1], a[0], a[1],
                                               dynamics[kDelaySamples] * Ts);
  }
  static Reported Report(const double* dynamics, double Ts) {
    const std::array<double, 2> a = Denominator<double>(dynamics + kFirstPole);
    const double K = dynamics[kGain];
    Reported r{{K * a[1], a[0], a[1], dynamics[kDelaySamples] * Ts},
               Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    r.jacobian(0, kGain) = a[1];  // d b0 = a0 dK + K d a0
    r.jacobian(0, kFirstPole + 1) = K * a[1];
    r.jacobian(1, kFirstPole) = a[0];
    r.jacobian(2, kFirstPole + 1) = a[1];
    r.jacobian(3, kDelaySamples) = Ts;
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(std::span<const double, 4> v) {
    const double b0 = v[0], a1 = v[1], a0 = v[2], theta = v[3];
    if (!(std::isfinite(b0) && b0 != 0.0 && std::isfinite(a1) && a1 > 0.0 &&
          std::isfinite(a0) && a0 > 0.0 && std::isfinite(theta) && theta >= 0.0)) {
      return std::nullopt;
    }
    return analysis::ProcessModel::SecondOrder(b0, a1, a0, theta);
  }
};

/// b0 e^(-theta s) / (s^3 + a2 s^2 + a1 s + a0), b0 = K a0;
/// raw [K, ln a2, ln(a1 - a0/a2), ln a0, theta / Ts].
struct ThirdOrderLag : AllPoleLag<ThirdOrderLag, 3> {
  using Lower = SecondOrderLag;
  static constexpr std::array<std::string_view, 5> kNames = {"b0", "a2", "a1", "a0", "delay_s"};

  template <typename T>
  static std::array<T, 3> Denominator(const T* p) {
    using std::exp;
    std::array<T, 3> a{};
    a[0] = exp(p[0]);
    a[2] = exp(p[2]);
    a[1] = a[2] / a[0] + exp(p[1]);
    return a;
  }
  static std::array<double, 3> InternalFromDenominator(const std::array<double, 3>& a) {
    std::array<double, 3> p{};
    p[0] = std::log(a[0]);
    p[2] = std::log(a[2]);
    p[1] = std::log(std::max(a[1] - a[2] / a[0], 1e-12 * a[1]));
    return p;
  }
  static std::vector<Bound> Bounds(double w_max) { return CoefficientCaps(w_max); }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const std::array<double, 3> a = Denominator<double>(dynamics + kFirstPole);
    return analysis::ProcessModel::ThirdOrder(dynamics[kGain] * a[2], a[0], a[1], a[2],
                                              dynamics[kDelaySamples] * Ts);
  }
  static Reported Report(const double* dynamics, double Ts) {
    const std::array<double, 3> a = Denominator<double>(dynamics + kFirstPole);
    const double K = dynamics[kGain];
    Reported r{{K * a[2], a[0], a[1], a[2], dynamics[kDelaySamples] * Ts},
               Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    const int p1 = kFirstPole, p2 = kFirstPole + 1, p3 = kFirstPole + 2;
    r.jacobian(0, kGain) = a[2];  // d b0 = a0 dK + K d a0
    r.jacobian(0, p3) = K * a[2];
    r.jacobian(1, p1) = a[0];          // a2 = e^p1
    r.jacobian(2, p1) = -a[2] / a[0];  // a1 = a0/a2 + e^p2
    r.jacobian(2, p2) = a[1] - a[2] / a[0];
    r.jacobian(2, p3) = a[2] / a[0];
    r.jacobian(3, p3) = a[2];  // a0 = e^p3
    r.jacobian(4, kDelaySamples) = Ts;
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(std::span<const double, 5> v) {
    const double b0 = v[0], a2 = v[1], a1 = v[2], a0 = v[3], theta = v[4];
    if (!(std::isfinite(b0) && b0 != 0.0 && std::isfinite(a2) && a2 > 0.0 &&
          std::isfinite(a1) && std::isfinite(a0) && a0 > 0.0 && a2 * a1 > a0 &&
          std::isfinite(theta) && theta >= 0.0)) {
      return std::nullopt;
    }
    return analysis::ProcessModel::ThirdOrder(b0, a2, a1, a0, theta);
  }
};

/// (Tz s + 1) K aN e^(-theta s) / (s^N + a1 s^(N-1) + ... + aN), the poles those of `Lag`;
/// raw [K, p1..pN, theta / Ts, Tz]. Reported: P1DZ K, Tz, tau, delay_s; P2DZ, P3DZ b1, b0,
/// the lag's a_i, delay_s (b0 = K aN, b1 = b0 Tz).
///
/// Simulation: the lag's canonical form x1' = -a1 x1 - ... - aN xN + v, x(i+1)' = x(i) has
/// x_N = v/den and x_(N-1) = s x_N, so y = b0 x_N + b1 x_(N-1) for N >= 2; for N = 1 the
/// model is biproper, s x1 = v - a1 x1, and y = (b0 - b1 a1) x1 + b1 v(t - theta): the
/// feedthrough reads the held input at t_k - theta, u[k-d-1] when the fractional delay is
/// positive and u[k-d] when it is 0, as SampledPlant's D does (exact ZOH).
///
/// Starts from the lag's fit (local minima): three guesses of the zero with the lag's poles,
/// Tz = 0; a left-half-plane zero, Tz = half the slowest time constant; a right-half-plane
/// one, Tz = -theta/2 with theta/2 left as deadtime (a non-minimum-phase plant's initial
/// undershoot, which an all-pole fit can only read as extra deadtime: 1 - theta/2 s is
/// e^(-theta/2 s) to first order); and the best of a grid of scaled poles with the
/// least-squares numerator (for given poles and deadtime the output is linear in b0 and
/// b1): an all-pole fit of a lead-lag plant may buy the lead with far faster poles.
template <typename Lag>
struct WithZero
    : StartHooks,
      std::conditional_t<Lag::kOrder == 1, FeedthroughDelay, ContinuousDelay>,  // biproper
      HeldLevelStart {
  static constexpr int N = Lag::kOrder;
  static constexpr analysis::ProcessStructure kStructure{N, true, false};
  static constexpr bool kIntegrating = false;
  using Lower = Lag;
  static constexpr int kGain = 0;
  static constexpr int kFirstPole = 1;
  static constexpr int kDelaySamples = N + 1;
  static constexpr int kZeroTime = N + 2;  ///< Tz [s]
  static constexpr int kSize = N + 3;
  /// Lifted from a scan, every zero guess is kept (either half plane).
  static constexpr std::size_t kLiftedStartsKept = std::numeric_limits<std::size_t>::max();
  /// The output is K r0 + K Tz r1 (r0, r1 the responses of the numerators aN and aN s).
  static constexpr std::array<int, 1> kGainTerms = {kZeroTime};
  static constexpr std::array<std::string_view, N + 3> kNames = [] {
    std::array<std::string_view, N + 3> names{};
    if constexpr (N == 1) {
      names = {"K", "Tz", "tau", "delay_s"};
    } else {
      names[0] = "b1";
      for (std::size_t i = 0; i < Lag::kNames.size(); ++i) names[i + 1] = Lag::kNames[i];
    }
    return names;
  }();

  template <typename T, typename Input, typename Sink>
  static void Simulate(const T* dynamics, const T& level, const T& offset, Input u,
                       std::size_t count, double Ts, Sink&& sink) {
    const std::array<T, N> a = Lag::template Denominator<T>(dynamics + kFirstPole);
    const T b0 = dynamics[kGain] * a[N - 1];
    const T b1 = b0 * dynamics[kZeroTime];
    const T theta_s = dynamics[kDelaySamples] * Ts;
    const analysis::AllPoleZoh<T, N> zoh = analysis::DiscretizeAllPole<T, N>(a, theta_s, Ts);
    // The feedthrough's input index is PlantDelay's (the same split as the kernel's);
    // before the record it reads `level`.
    const bool fractional =
        analysis::SplitDelay(analysis::ScalarValue<T>::Of(theta_s), Ts).fraction_s > 0.0;
    const std::ptrdiff_t lag =
        analysis::PlantDelay{zoh.delay_samples, fractional}.feedthrough_lag();
    T c_first{};  // N = 1: y = (b0 - b1 a1) x1 + b1 v
    if constexpr (N == 1) c_first = b0 - b1 * a[0];
    SimulateCanonical<T, N>(zoh, a, level, u, count, [&](std::size_t k, const std::array<T, N>& x) {
      if constexpr (N == 1) {
        const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) - lag;
        const T through = j >= 0 ? b1 * u[j] : b1 * level;
        sink(k, c_first * x[0] + through + offset);
      } else {
        sink(k, b0 * x[N - 1] + b1 * x[N - 2] + offset);
      }
    });
  }

  /// The first kGuessedStarts starts guess the zero: Tz = 0 at the lag's deadtime, Tz = half
  /// the lag's slowest time constant, and Tz = -theta/2 at theta/2. The kGridStarts after
  /// them are candidates with Tz = 0 whose K and Tz SelectStarts sets by linear least
  /// squares (the output is linear in b0 and b1 for given poles and deadtime): the lag's
  /// poles scaled by 4, 1, 1/4, ..., 1/4^6, each at the lag's deadtime and at half of it.
  static constexpr std::size_t kGuessedStarts = 3;
  static constexpr std::size_t kGridStarts = 16;
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& lower,
                                                     double Ts) {
    const double theta = lower.theta();
    std::vector<std::vector<double>> starts;
    auto push = [&](const std::array<double, N>& a, double delay_s, double Tz) {
      const std::array<double, N> internal = Lag::InternalFromDenominator(a);
      std::vector<double> dynamics(kSize);
      dynamics[kGain] = *lower.StaticGain();
      std::copy(internal.begin(), internal.end(), dynamics.begin() + kFirstPole);
      dynamics[kDelaySamples] = delay_s / Ts;
      dynamics[kZeroTime] = Tz;
      starts.push_back(std::move(dynamics));
    };
    std::array<double, N> lag{};
    for (int i = 0; i < N; ++i) lag[i] = lower.den()[static_cast<std::size_t>(i) + 1];
    double slowest = 0.0;
    for (const auto& pole : lower.ToTransferFunction().Poles()) {
      slowest = std::max(slowest, 1.0 / std::max(std::abs(pole), 1e-12));
    }
    push(lag, theta, 0.0);
    push(lag, theta, 0.5 * slowest);
    push(lag, 0.5 * theta, -0.5 * theta);
    for (int k = -1; k <= 6; ++k) {
      const double f = std::pow(0.25, k);  // every pole times f
      std::array<double, N> a{};
      double scale = 1.0;
      for (int i = 0; i < N; ++i) {
        scale *= f;
        a[i] = lag[static_cast<std::size_t>(i)] * scale;
      }
      push(a, theta, 0.0);
      push(a, 0.5 * theta, 0.0);
    }
    return starts;
  }
  /// Refined: the guessed starts from the best lower model (the first block of
  /// StartsFrom's), and the best grid candidate, its numerator by least squares.
  static void SelectStarts(std::vector<fitting::Start>& starts,
                           const fitting::StartContext& context) {
    constexpr std::size_t kBlock = kGuessedStarts + kGridStarts;
    std::vector<fitting::Start> kept;
    std::optional<fitting::Start> best_grid;
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (i % kBlock < kGuessedStarts) {
        if (i < kBlock) kept.push_back(std::move(starts[i]));
        continue;
      }
      fitting::FitGains<WithZero>(starts[i], context.experiments, context.counts);
      if (!best_grid || starts[i].cost < best_grid->cost) best_grid = std::move(starts[i]);
    }
    if (best_grid && std::isfinite(best_grid->cost)) kept.push_back(std::move(*best_grid));
    starts = std::move(kept);
  }
  static std::vector<Bound> Bounds(double w_max) { return Lag::Bounds(w_max); }
  /// The raw vector of a model of this structure (num {b1, b0}, Tz = b1 / b0).
  static std::vector<double> RawOf(const analysis::ProcessModel& model, double Ts) {
    std::vector<double> dynamics = Lag::RawOf(model, Ts);
    const std::vector<double>& num = model.num();
    dynamics.push_back(num.size() == 2 ? num[0] / num[1] : 0.0);
    return dynamics;
  }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const analysis::ProcessModel lag = Lag::Model(dynamics, Ts);
    const double Tz = dynamics[kZeroTime];
    return WithLag(lag, Tz);
  }
  static Reported Report(const double* dynamics, double Ts) {
    const Reported lag = Lag::Report(dynamics, Ts);
    Reported r{std::vector<double>(kNames.size()), Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    const auto lag_rows = static_cast<Eigen::Index>(lag.values.size());
    const auto lag_columns = lag.jacobian.cols();  // the shared layout [K, p, theta/Ts]
    const double Tz = dynamics[kZeroTime];
    if constexpr (N == 1) {
      // K, Tz, tau, delay_s: Tz inserted after K.
      r.values = {lag.values[0], Tz, lag.values[1], lag.values[2]};
      r.jacobian.block(0, 0, 1, lag_columns) = lag.jacobian.row(0);
      r.jacobian(1, kZeroTime) = 1.0;
      r.jacobian.block(2, 0, lag_rows - 1, lag_columns) = lag.jacobian.bottomRows(lag_rows - 1);
    } else {
      // b1 = b0 Tz ahead of the lag's b0, a_i, delay_s.
      std::copy(lag.values.begin(), lag.values.end(), r.values.begin() + 1);
      r.values[0] = lag.values[0] * Tz;
      r.jacobian.block(1, 0, lag_rows, lag_columns) = lag.jacobian;
      r.jacobian.block(0, 0, 1, lag_columns) = Tz * lag.jacobian.row(0);
      r.jacobian(0, kZeroTime) = lag.values[0];
    }
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(std::span<const double, N + 3> v) {
    if constexpr (N == 1) {
      const std::array<double, 3> lag_values = {v[0], v[2], v[3]};
      const auto lag = Lag::FromReported(std::span<const double, 3>(lag_values));
      if (!lag || !std::isfinite(v[1])) return std::nullopt;
      return WithLag(*lag, v[1]);
    } else {
      const auto lag = Lag::FromReported(v.template subspan<1, N + 2>());
      if (!lag || !std::isfinite(v[0])) return std::nullopt;
      return WithLag(*lag, v[0] / v[1]);
    }
  }

 private:
  // The lag model with the numerator's zero, Tz [s].
  static analysis::ProcessModel WithLag(const analysis::ProcessModel& lag, double Tz) {
    const std::vector<double>& den = lag.den();
    const double b0 = lag.numerator_gain();
    if constexpr (N == 1) {
      return analysis::ProcessModel::FirstOrderWithZero(b0, Tz, *lag.tau(), lag.theta());
    } else if constexpr (N == 2) {
      return analysis::ProcessModel::SecondOrderWithZero(b0 * Tz, b0, den[1], den[2],
                                                         lag.theta());
    } else {
      return analysis::ProcessModel::ThirdOrderWithZero(b0 * Tz, b0, den[1], den[2], den[3],
                                                        lag.theta());
    }
  }
};

using FirstOrderZero = WithZero<FirstOrderLag>;
using SecondOrderZero = WithZero<SecondOrderLag>;
using ThirdOrderZero = WithZero<ThirdOrderLag>;

/// K aN e^(-theta s) / (s (s^N + a1 s^(N-1) + ... + aN)) behind v = u - u0, the lag's poles
/// those of `Lag` (void for N = 0); raw [K, p1..pN, theta / Ts, u0]. Reported: the lag's
/// parameters (P0DI K, delay_s; P1DI K, tau, delay_s; P2DI b0, a1, a0, delay_s), then u0.
/// K is the velocity gain: the output's slope per unit of v in steady motion.
///
/// Starts: P0DI from the integrating scan (ScanStart); P1DI from P0DI with part of its
/// deadtime, which absorbed the lag, moved into tau (a half and nine tenths, or tau = 5 Ts
/// when the deadtime is below a sample); P2DI from P1DI as the all-pole lags do (an extra
/// pole five times faster, with and without moving its lag out of the deadtime). K and u0
/// are carried over.
template <int N, typename Lag>
struct Integrating;

// The seed structure of Integrating<N, Lag>: one lag fewer (void below P0DI).
template <int N, typename Lag>
struct IntegratingSeed {
  using type = Integrating<N - 1, typename Lag::Lower>;
};
template <typename Lag>
struct IntegratingSeed<0, Lag> {
  using type = void;
};

template <int N, typename Lag>
struct Integrating : StartHooks, ContinuousDelay {
  using Lower = typename IntegratingSeed<N, Lag>::type;
  static constexpr analysis::ProcessStructure kStructure{N, false, true};
  static constexpr bool kIntegrating = true;
  static constexpr int kGain = 0;
  static constexpr int kFirstPole = 1;
  static constexpr int kDelaySamples = N + 1;
  static constexpr int kInputOffset = N + 2;  ///< u0 [input unit]
  static constexpr int kSize = N + 3;

  // The initial-condition hooks (HeldLevelStart's, for the integrators): one condition, at
  // rest with respect to v = u - u0 = 0 before the record, whatever is asked or seeded.
  static constexpr bool kStartsAtSteadyState = false;  ///< the state starts at 0, no steady state
  static std::vector<InitialCondition> InitialHypotheses(InitialCondition /*asked*/,
                                                         bool /*seeded*/) {
    return {InitialCondition::kRest};
  }
  static constexpr bool kInitialFromSeed = false;
  static constexpr std::string_view kInitialConditionNote =
      "initial condition: the initial output (integrating model, at rest with v = u - u0 = 0 "
      "before the record)";
  /// The pre-record input is u0 (v = 0).
  static double PreRecordInput(const double* dynamics, double /*level*/) {
    return dynamics[kInputOffset];
  }

  /// P0DI's scan (the root of the integrators' seed chain): the whole delays the scan
  /// tries and the start at each, by the ARX of the differenced output.
  static std::vector<std::vector<int>> ScanDelays(const std::vector<IoData>& experiments,
                                                  const std::vector<std::size_t>& counts,
                                                  int max_delay_samples) requires(N == 0) {
    return fitting::CandidateDelays(experiments, counts, max_delay_samples, true);
  }
  static std::optional<fitting::Start> ScanStart(const std::vector<IoData>& experiments,
                                                 const std::vector<std::size_t>& counts, int d,
                                                 InitialCondition /*hypothesis*/) requires(N == 0) {
    return fitting::IntegratorStart(experiments, counts, d);
  }
  static constexpr std::array<std::string_view, N + 3> kNames = [] {
    std::array<std::string_view, N + 3> names{};
    if constexpr (N == 0) {
      names = {"K", "delay_s", "u0"};
    } else {
      for (std::size_t i = 0; i < Lag::kNames.size(); ++i) names[i] = Lag::kNames[i];
      names[N + 2] = "u0";
    }
    return names;
  }();

  /// y_model[k] = b0 x_(N+1)[k] + offset; the state starts at 0 with v = 0 before the record
  /// (`level` is not used: see the header).
  template <typename T, typename Input, typename Sink>
  static void Simulate(const T* dynamics, const T& /*level*/, const T& offset, Input u,
                       std::size_t count, double Ts, Sink&& sink) {
    constexpr int M = N + 1;  // the state: the lag and the integrator
    std::array<T, M> a{};
    T b0 = dynamics[kGain];
    if constexpr (N > 0) {
      const std::array<T, N> lag = Lag::template Denominator<T>(dynamics + kFirstPole);
      for (int i = 0; i < N; ++i) a[i] = lag[i];
      b0 = b0 * lag[N - 1];
    }
    a[N] = static_cast<T>(0.0);  // the pole at the origin
    const T theta_s = dynamics[kDelaySamples] * Ts;
    const T& u0 = dynamics[kInputOffset];
    const analysis::AllPoleZoh<T, M> zoh = analysis::DiscretizeAllPole<T, M>(a, theta_s, Ts);
    // Gamma_a (u_old - u0) + Gamma_b (u_new - u0) with the recorded inputs kept plain
    // numbers (cheaper in dual numbers): the offset's share is subtracted once per step.
    std::array<T, M> offset_share{};
    for (int i = 0; i < M; ++i) offset_share[i] = (zoh.gamma_a[i] + zoh.gamma_b[i]) * u0;
    std::array<T, M> x{};
    for (int i = 0; i < M; ++i) x[i] = static_cast<T>(0.0);
    const analysis::PlantDelay delay{zoh.delay_samples, false};  // the step's indices
    std::array<T, M> next{};
    for (std::size_t k = 0; k < count; ++k) {
      sink(k, b0 * x[M - 1] + offset);
      const std::ptrdiff_t j_old = delay.old_index(static_cast<std::ptrdiff_t>(k));
      if (j_old >= 0) {
        analysis::AdvanceState(M, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(),
                               x.data(), u[j_old], u[j_old + 1], next.data());
        for (int i = 0; i < M; ++i) next[i] -= offset_share[i];
        x = next;
      } else if (j_old == -1) {  // v = 0 before the record, v[0] after
        const T zero = static_cast<T>(0.0);
        analysis::AdvanceState(M, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(),
                               x.data(), zero, static_cast<T>(u[0]) - u0, next.data());
        x = next;
      }  // earlier: v = 0 and x = 0, at rest
    }
  }

  /// Starts from the structure below (see the header).
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& lower,
                                                     double Ts) {
    const double u0 = lower.input().offset;
    const double theta = lower.theta();
    std::vector<std::vector<double>> starts;
    auto push = [&](double K, const auto& internal, double delay_s) {
      std::vector<double> dynamics(kSize);
      dynamics[kGain] = K;
      std::copy(internal.begin(), internal.end(), dynamics.begin() + kFirstPole);
      dynamics[kDelaySamples] = std::max(0.0, delay_s) / Ts;
      dynamics[kInputOffset] = u0;
      starts.push_back(std::move(dynamics));
    };
    if constexpr (N == 1) {
      const double K = lower.numerator_gain();
      if (theta < Ts) {
        push(K, Lag::InternalFromDenominator({1.0 / (5.0 * Ts)}), theta);
      } else {
        for (const double share : {0.5, 0.9}) {
          push(K, Lag::InternalFromDenominator({1.0 / (share * theta)}), (1.0 - share) * theta);
        }
      }
    } else if constexpr (N > 1) {
      // The lower model's lag part: den without its integrator's factor s.
      const std::vector<double>& den = lower.den();  // {1, c1, .., c(N-1), 0}
      const double K = lower.num().back() / den[den.size() - 2];
      const double p = ExtraPole(lower);
      std::array<double, N> a{};
      for (int i = 0; i < N; ++i) {
        const double c_i = i + 1 < N ? den[static_cast<std::size_t>(i) + 1] : 0.0;
        a[i] = c_i + p * den[static_cast<std::size_t>(i)];
      }
      const std::array<double, N> internal = Lag::InternalFromDenominator(a);
      for (const double shift_s : {0.0, 1.0 / p}) push(K, internal, theta - shift_s);
    }
    return starts;
  }
  static std::vector<Bound> Bounds(double w_max) {
    if constexpr (N == 0) {
      return {};
    } else {
      return Lag::Bounds(w_max);
    }
  }
  /// The raw vector of a model of this structure (den {1, a1..aN, 0}, num {K aN}).
  static std::vector<double> RawOf(const analysis::ProcessModel& model, double Ts) {
    const std::vector<double>& den = model.den();
    std::vector<double> dynamics(kSize);
    dynamics[kGain] = model.num().back();
    if constexpr (N > 0) {
      std::array<double, N> a{};
      for (int i = 0; i < N; ++i) a[i] = den[static_cast<std::size_t>(i) + 1];
      dynamics[kGain] /= a[N - 1];
      const std::array<double, N> internal = Lag::InternalFromDenominator(a);
      std::copy(internal.begin(), internal.end(), dynamics.begin() + kFirstPole);
    }
    dynamics[kDelaySamples] = model.theta() / Ts;
    dynamics[kInputOffset] = model.input().offset;
    return dynamics;
  }
  /// The raw vector of a P0DI model (the integrating scan's starts).
  static std::vector<double> Dynamics(double K, double delay_samples, double u0)
    requires(N == 0)
  {
    return {K, delay_samples, u0};
  }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const analysis::InputMap input{dynamics[kInputOffset], std::nullopt};
    if constexpr (N == 0) {
      return analysis::ProcessModel::Integrating(dynamics[kGain], dynamics[kDelaySamples] * Ts)
          .WithInput(input);
    } else {
      return FromLag(Lag::Model(dynamics, Ts)).WithInput(input);
    }
  }
  static Reported Report(const double* dynamics, double Ts) {
    Reported r{std::vector<double>(kNames.size()), Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    if constexpr (N == 0) {
      r.values = {dynamics[kGain], dynamics[kDelaySamples] * Ts, dynamics[kInputOffset]};
      r.jacobian(0, kGain) = 1.0;
      r.jacobian(1, kDelaySamples) = Ts;
    } else {
      const Reported lag = Lag::Report(dynamics, Ts);
      std::copy(lag.values.begin(), lag.values.end(), r.values.begin());
      r.values[N + 2] = dynamics[kInputOffset];
      r.jacobian.block(0, 0, lag.jacobian.rows(), lag.jacobian.cols()) = lag.jacobian;
    }
    r.jacobian(N + 2, kInputOffset) = 1.0;
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(std::span<const double, N + 3> v) {
    const double u0 = v[N + 2];
    if (!std::isfinite(u0)) return std::nullopt;
    const analysis::InputMap input{u0, std::nullopt};
    if constexpr (N == 0) {
      const double K = v[0], theta = v[1];
      if (!(std::isfinite(K) && K != 0.0 && std::isfinite(theta) && theta >= 0.0)) {
        return std::nullopt;
      }
      return analysis::ProcessModel::Integrating(K, theta).WithInput(input);
    } else {
      const auto lag = Lag::FromReported(v.template subspan<0, N + 2>());
      if (!lag || lag->numerator_gain() == 0.0) return std::nullopt;
      return FromLag(*lag).WithInput(input);
    }
  }

 private:
  static analysis::ProcessModel FromLag(const analysis::ProcessModel& lag)
    requires(N > 0)
  {
    if constexpr (N == 1) {
      return analysis::ProcessModel::FirstOrderIntegrating(lag.numerator_gain(), *lag.tau(),
                                                           lag.theta());
    } else {
      const std::vector<double>& den = lag.den();
      return analysis::ProcessModel::SecondOrderIntegrating(lag.numerator_gain(), den[1], den[2],
                                                            lag.theta());
    }
  }
};

using IntegratorOnly = Integrating<0, void>;
using FirstOrderIntegrator = Integrating<1, FirstOrderLag>;
using SecondOrderIntegrator = Integrating<2, SecondOrderLag>;

/// The recorded input seen through the dead zone dz(u; lower, upper) (input_map.h), sample
/// by sample: the input a structure's Simulate reads behind WithDeadZone. Its samples are
/// of the thresholds' type (dual numbers in the fit), computed when read, so no array of
/// them is ever stored. For an integrating structure the zone lies about its input offset
/// u0, and the samples are u0 + dz(u - u0), from which the structure subtracts u0 as it
/// does from the recorded input: its linear part sees v = dz(u - u0).
template <typename T, bool Centred>
struct DeadZoneInput {
  const double* u;
  T lower;
  T upper;
  T centre;  ///< Centred: the samples are centre + dz(u - centre) (an integrator's u0)
  T operator[](std::ptrdiff_t j) const {
    if constexpr (Centred) {
      return centre + analysis::ApplyDeadZone(static_cast<T>(u[j]) - centre, lower, upper);
    } else {
      return analysis::ApplyDeadZone(static_cast<T>(u[j]), lower, upper);
    }
  }
};

/// The linear structure S behind an input dead zone (a Hammerstein model): S driven by
/// v = dz(u) of input_map.h, zero for c_lo <= u <= c_hi. Raw: S's block, then [c_hi]
/// (Symmetric: c_lo = -c_hi) or [c_lo, c_hi]. Reported: S's parameters, then c_lo, c_hi
/// (both also for Symmetric, their covariance then singular: c_lo = -c_hi exactly).
///
/// The dead zone is exact in the cost (no smooth surrogate): the simulated output is
/// continuous in c_lo, c_hi and smooth between the recorded input values, so a threshold
/// lying between two recorded levels (a staircase) or between samples (noise, APRBS) has
/// exact derivatives; where a threshold crosses a recorded value the derivative changes,
/// and Ceres' trust region steps across that kink like any other curvature change. At a
/// sample exactly on a threshold the derivative is taken from inside the zone (zero).
/// A threshold is seen only through the samples beyond it: InputBounds bounds c_lo to
/// [min(u), 0] and c_hi to [0, max(u)], and process_fit.cpp assumes the symmetric zone when
/// the data never reach one side. Behind an integrating structure the thresholds are relative to
/// its input offset u0 (v = dz(u - u0), input_map.h).
template <typename S, bool Symmetric>
struct WithDeadZone : S {
  using Lower = S;  ///< the seed is a fit of S itself (without the dead zone)
  static constexpr bool kSymmetric = Symmetric;
  static constexpr int kUpper = S::kSize;                      ///< c_hi
  static constexpr int kLower = Symmetric ? -1 : S::kSize + 1;  ///< c_lo (asymmetric only)
  static constexpr int kSize = S::kSize + (Symmetric ? 1 : 2);
  static constexpr std::size_t kLinearNames = S::kNames.size();
  static constexpr std::array<std::string_view, kLinearNames + 2> kNames = [] {
    std::array<std::string_view, kLinearNames + 2> names{};
    for (std::size_t i = 0; i < kLinearNames; ++i) names[i] = S::kNames[i];
    names[kLinearNames] = "c_lo";
    names[kLinearNames + 1] = "c_hi";
    return names;
  }();

  template <typename T>
  static T LowerThreshold(const T* dynamics) {
    if constexpr (Symmetric) {
      return -dynamics[kUpper];
    } else {
      return dynamics[kLower];
    }
  }

  template <typename T, typename Sink>
  static void Simulate(const T* dynamics, const T& level, const T& offset, const double* u,
                       std::size_t count, double Ts, Sink&& sink) {
    if constexpr (S::kIntegrating) {
      const DeadZoneInput<T, true> v{u, LowerThreshold(dynamics), dynamics[kUpper],
                                     dynamics[S::kInputOffset]};
      S::Simulate(dynamics, level, offset, v, count, Ts, sink);  // starts at rest, v = 0
    } else {
      const DeadZoneInput<T, false> v{u, LowerThreshold(dynamics), dynamics[kUpper],
                                      static_cast<T>(0.0)};
      S::Simulate(dynamics, analysis::ApplyDeadZone(level, v.lower, v.upper), offset, v, count,
                  Ts, sink);
    }
  }

  /// The raw vector of the linear fit of S with the thresholds `lower`, `upper` (for
  /// Symmetric, upper alone is kept).
  static std::vector<double> RawOf(const analysis::ProcessModel& linear, double Ts,
                                   double lower, double upper) {
    std::vector<double> dynamics = S::RawOf(linear, Ts);
    dynamics.resize(kSize);
    dynamics[kUpper] = upper;
    if constexpr (!Symmetric) dynamics[kLower] = lower;
    return dynamics;
  }
  /// One start: the linear fit with a zone of zero width (SelectStarts sets the
  /// thresholds from a grid over the input range, and the gain by least squares).
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& linear,
                                                     double Ts) {
    return {RawOf(linear, Ts, 0.0, 0.0)};
  }
  /// The linear fit's dynamics with the thresholds on a grid over the input range (the
  /// same share of each side's reach), the gain by least squares at each: a dead zone
  /// lowers the apparent gain, and the linear fit's is too low for any threshold. The
  /// kStartsRefined best are refined.
  static constexpr std::array<double, 10> kGrid = {0.0, 0.05, 0.1, 0.15, 0.2,
                                                   0.3, 0.4,  0.5, 0.6,  0.75};
  static void SelectStarts(std::vector<fitting::Start>& starts,
                           const fitting::StartContext& context) {
    std::vector<fitting::Start> grid;
    for (const fitting::Start& linear : starts) {
      double centre = 0.0;  // the zone lies about an integrator's u0
      if constexpr (S::kIntegrating) centre = linear.dynamics[S::kInputOffset];
      const double above = std::max(context.u_max - centre, 0.0);
      const double below = std::min(context.u_min - centre, 0.0);
      for (const double share : kGrid) {
        fitting::Start start = linear;
        start.dynamics[kUpper] = share * above;
        if constexpr (Symmetric) {
          start.dynamics[kUpper] = share * std::max(above, -below);
        } else {
          start.dynamics[kLower] = share * below;
        }
        fitting::FitGains<WithDeadZone>(start, context.experiments, context.counts);
        if (std::isfinite(start.cost)) grid.push_back(std::move(start));
      }
    }
    std::sort(grid.begin(), grid.end(),
              [](const fitting::Start& x, const fitting::Start& y) { return x.cost < y.cost; });
    if (grid.size() > fitting::kStartsRefined) grid.resize(fitting::kStartsRefined);
    starts = std::move(grid);
  }
  /// c_lo in [min(u_min, 0), 0] and c_hi in [0, max(u_max, 0)] (Symmetric: c_hi up to the
  /// larger of u_max and -u_min); behind an integrator, whose u0 moves, up to the input's
  /// span on either side.
  static std::vector<Bound> InputBounds(double u_min, double u_max) {
    if constexpr (S::kIntegrating) {
      const double span = u_max - u_min;
      if constexpr (Symmetric) {
        return {{kUpper, 0.0, span}};
      } else {
        return {{kUpper, 0.0, span}, {kLower, -span, 0.0}};
      }
    } else if constexpr (Symmetric) {
      return {{kUpper, 0.0, std::max({u_max, -u_min, 0.0})}};
    } else {
      return {{kUpper, 0.0, std::max(u_max, 0.0)}, {kLower, std::min(u_min, 0.0), 0.0}};
    }
  }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const analysis::ProcessModel linear = S::Model(dynamics, Ts);
    return linear.WithInput(analysis::InputMap{
        linear.input().offset, analysis::DeadZone{LowerThreshold(dynamics), dynamics[kUpper]}});
  }
  static Reported Report(const double* dynamics, double Ts) {
    const Reported linear = S::Report(dynamics, Ts);
    Reported r{linear.values, Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    r.values.push_back(LowerThreshold(dynamics));
    r.values.push_back(dynamics[kUpper]);
    r.jacobian.topLeftCorner(linear.jacobian.rows(), linear.jacobian.cols()) = linear.jacobian;
    const auto lo = static_cast<Eigen::Index>(kLinearNames);
    if constexpr (Symmetric) {
      r.jacobian(lo, kUpper) = -1.0;
    } else {
      r.jacobian(lo, kLower) = 1.0;
    }
    r.jacobian(lo + 1, kUpper) = 1.0;
    return r;
  }
  static std::optional<analysis::ProcessModel> FromReported(
      std::span<const double, kLinearNames + 2> v) {
    const auto model = S::FromReported(v.template first<kLinearNames>());
    const double lower = v[kLinearNames], upper = v[kLinearNames + 1];
    if (!model || !(std::isfinite(lower) && std::isfinite(upper) && lower <= 0.0 &&
                    upper >= 0.0)) {
      return std::nullopt;
    }
    return model->WithInput(
        analysis::InputMap{model->input().offset, analysis::DeadZone{lower, upper}});
  }
};

/// Every structure the fit knows. A new structure: define it above and append it here.
using Registry = std::tuple<FirstOrderLag, SecondOrderLag, ThirdOrderLag, FirstOrderZero,
                            SecondOrderZero, ThirdOrderZero, IntegratorOnly, FirstOrderIntegrator,
                            SecondOrderIntegrator>;

/// The order of the parameter names across the structures (ProcessParameterNames): the
/// time-constant form, the polynomial coefficients by descending power, the deadtime, the
/// input map's. It orders names only: a registered structure's name that it lacks comes
/// after them, and a name that no structure has is not listed.
constexpr std::array<std::string_view, 12> kParameterOrder = {
    "K", "tau", "Tz", "b1", "b0", "a2", "a1", "a0", "delay_s", "u0", "c_lo", "c_hi"};

/// True when this structure is registered.
inline bool IsRegistered(const analysis::ProcessStructure& structure) {
  return [&structure]<typename... S>(std::tuple<S...>*) {
    return ((S::kStructure == structure) || ...);
  }(static_cast<Registry*>(nullptr));
}

/// visit(S{}) for the registered structure S. Requires IsRegistered(structure).
template <typename Result, typename Visitor>
Result WithStructure(const analysis::ProcessStructure& structure, Visitor&& visit) {
  return [&]<typename... S>(std::tuple<S...>*) {
    std::optional<Result> result;
    (void)((S::kStructure == structure && (result.emplace(visit(S{})), true)) || ...);
    return std::move(*result);
  }(static_cast<Registry*>(nullptr));
}

/// The root of a structure's seed chain (Lower void): P1D or P0DI.
template <typename S, typename = void>
struct RootOf {
  using type = typename RootOf<typename S::Lower>::type;
};
template <typename S>
struct RootOf<S, std::enable_if_t<std::is_void_v<typename S::Lower>>> {
  using type = S;
};

}  // namespace identune::ident::structures
