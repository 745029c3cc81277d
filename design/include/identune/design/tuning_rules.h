// Classical PID tuning rules, the baselines the GA result is compared with:
//
//   Ziegler-Nichols (ultimate-sensitivity method, 1942), from Ku and Tu:
//     Kp = 0.6 Ku,  Ti = Tu/2,  Td = Tu/8,  b = 1
//   AMIGO PID (Astrom & Hagglund, Advanced PID Control, 2006, Sec. 7.6), from a first-order
//   plus deadtime model K e^(-theta s)/(tau s + 1) (the books write L for theta and T for
//   tau), with the relative delay r = theta/(theta + tau):
//     Kp = (0.2 + 0.45 tau/theta)/K,  Ti = (0.4 theta + 0.8 tau)/(theta + 0.1 tau) theta,
//     Td = 0.5 theta tau/(0.3 theta + tau),  b = 0 for r <= 0.5, 1 otherwise
//   SIMC PI (Skogestad, J. Process Control 13, 2003), tight setting tau_c = theta:
//     Kp = tau/(K (tau_c + theta)),  Ti = min(tau, 4 (tau_c + theta)),  Td = 0,  b = 1
//
// Higher-order models are reduced to first order plus deadtime by Smith's two-point method
// on the exact step response: t28 and t63, the times at which it reaches 28.3 % and 63.2 %
// of its final value, give tau = 1.5 (t63 - t28) and theta = t63 - tau (at least 0).
#pragma once

#include <optional>
#include <string>

#include "identune/analysis/transfer_function.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

struct Fopdt {
  double K = 0.0;      ///< static gain
  double tau = 0.0;    ///< time constant [s]
  double theta = 0.0;  ///< deadtime [s]
  std::string method;  ///< "exact (first-order model)" or "two-point (t28, t63)"
};

/// @throws identune::InvalidInput when the plant has no finite non-zero static gain, is
///         unstable, or its step response does not pass 63 % of its final value.
Fopdt ApproximateFopdt(const analysis::TransferFunction& plant);

/// A rule's controller, or why the rule does not apply (std::nullopt gains).
struct RuleResult {
  std::optional<PidGains> gains;
  std::string note;
};

/// The derivative filter N is the caller's (the rules assume an ideal derivative).
RuleResult ZieglerNichols(std::optional<double> Ku, std::optional<double> Tu_s, double N);
RuleResult Amigo(const Fopdt& model, double N);
RuleResult Simc(const Fopdt& model, double N);

}  // namespace identune::design
