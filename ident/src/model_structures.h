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
//   - the starts from the structure below it (Lower; void: started by the deadtime scan);
//   - its simulation through the shared plant step, for double and for dual numbers;
//   - the way back from reported values to a model, refusing values outside the class.
// The fit is written once against this interface. To add a structure, define it here and
// append it to Registry.
//
// The all-pole structures with deadtime, K e^(-theta s) / (den(s)/a_N) with a monic den of
// order N, share their raw layout [K, p1..pN, theta in samples], their simulation and their
// starts (AllPoleLag); each defines its own transform p -> den and its report:
//   order 1: tau = e^p1                              (den = s + 1/tau)
//   order 2: a1 = e^p1, a0 = e^p2
//   order 3: a2 = e^p1, a0 = e^p3, a1 = a0/a2 + e^p2  (Routh-Hurwitz: exactly the stable cubics)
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
#include <utility>
#include <vector>

#include "identune/analysis/plant_step.h"
#include "identune/analysis/process_model.h"
#include "identune/analysis/zoh_kernel.h"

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

/// What every all-pole structure of order N shares; `Lag` supplies Denominator (raw poles
/// -> a1..aN) and InternalFromDenominator (its inverse on the stable denominators).
template <typename Lag, int N>
struct AllPoleLag {
  static constexpr int kOrder = N;
  // The raw dynamics block [K, p1..pN, theta / Ts].
  static constexpr int kGain = 0;           ///< static gain K, in every order
  static constexpr int kFirstPole = 1;      ///< p1..pN at kFirstPole + i
  static constexpr int kDelaySamples = N + 1;  ///< deadtime in samples, bounded to [0, max]
  static constexpr int kSize = N + 2;

  /// y_model[k] = b0 x_N[k] + offset for k < count, `sink(k, y_model)`, the state starting
  /// at the steady state of the pre-record input `level` (the delay line holds it too).
  template <typename T, typename Sink>
  static void Simulate(const T* dynamics, const T& level, const T& offset, const double* u,
                       std::size_t count, double Ts, Sink&& sink) {
    const std::array<T, N> a = Lag::template Denominator<T>(dynamics + kFirstPole);
    const T b0 = dynamics[kGain] * a[N - 1];
    const T theta_s = dynamics[kDelaySamples] * Ts;
    const analysis::AllPoleZoh<T, N> zoh = analysis::DiscretizeAllPole<T, N>(a, theta_s, Ts);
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
        analysis::AdvanceState(N, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(),
                               x.data(), u[j_old], u[j_old + 1], next.data());
      } else {
        analysis::AdvanceState(N, zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data(),
                               x.data(), level, j_old == -1 ? static_cast<T>(u[0]) : level,
                               next.data());
      }
      x = next;
    }
  }

  /// Raw starts from a fitted model of order N - 1: an extra pole five times faster than
  /// its fastest one, with and without moving that pole's lag out of the deadtime.
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& lower,
                                                     double Ts) {
    const std::vector<double>& den = lower.den();  // monic, order N - 1
    double fastest = 0.0;
    for (const auto& pole : lower.ToTransferFunction().Poles()) {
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

/// Every structure the fit knows. A new structure: define it above and append it here.
using Registry = std::tuple<FirstOrderLag, SecondOrderLag, ThirdOrderLag>;

/// True when a structure of this order is registered.
inline bool IsKnownOrder(int order) {
  return [order]<typename... S>(std::tuple<S...>*) {
    return ((S::kOrder == order) || ...);
  }(static_cast<Registry*>(nullptr));
}

/// visit(S{}) for the registered structure S of this order. Requires IsKnownOrder(order).
template <typename Result, typename Visitor>
Result WithStructure(int order, Visitor&& visit) {
  return [&]<typename... S>(std::tuple<S...>*) {
    std::optional<Result> result;
    (void)((S::kOrder == order && (result.emplace(visit(S{})), true)) || ...);
    return std::move(*result);
  }(static_cast<Registry*>(nullptr));
}

}  // namespace identune::ident::structures
