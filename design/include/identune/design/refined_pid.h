// The refined PID of Astrom and Hagglund used by the paper (its Eqs. 10-13): set-point
// weight b on the proportional term, derivative on the measurement only with a first-order
// filter N, integral on the error, output limits and anti-windup by tracking.
//
//   const PidGains gains(1.5396, 0.5203, 0.01808, 1.6685, 10.0);   // the paper's Table 3
//   RefinedPid pid(gains, 0.001);                                 // Ts = 1 ms
//   pid.Reset(y0);
//   double u = pid.Step(r, y);                                     // once per sample
//
// Continuous form (standard, seconds):
//   feedback   C(s) = Kp (1 + 1/(Ti s) + Td s / (1 + Td s / N))
//   set point  F(s) = Kp (b + 1/(Ti s)),   u = F r - C y   (derivative on y only)
// Discrete algorithm, h = Ts, evaluated left to right exactly as written: it is what the
// closed-loop simulation runs and what the exported firmware header runs, so both round
// identically (the library is compiled with -ffp-contract=off: no fused multiply-adds).
//   bi = Kp h / Ti;  ad = Td / (Td + N h);  bd = Kp N ad;  ao = h / Tt
//   P = Kp (b r - y)
//   D = ad D - bd (y - y_prev)
//   v = P + I + D
//   u = clamp(v, umin, umax)
//   I = I + bi (r - y) + ao (u - v)
//   y_prev = y
// Reset: I = 0, D = 0, y_prev = y0. Defaults: Tt = sqrt(Ti Td) (Ti when Td = 0), limits
// infinite. The derivative is backward-difference discretised (stable for any h).
//
// With a measurement filter (WithFilter, order 1 or 2, time constant Tf; after Soltesz,
// Grimholt and Skogestad 2017) the controller reads the filtered measurement yf = F y in
// place of y, in every term, and the derivative has no N of its own:
//   feedback   C(s) = Kp (1 + 1/(Ti s) + Td s) F(s)
//   F(s) = 1/(Tf s + 1)   or   1/((Tf s)^2 + sqrt(2) Tf s + 1)   (the set-point path as above)
// F is discretised by backward Euler, s -> (1 - z^-1)/h, as the derivative filter is (its
// poles stay in the unit circle for any h), with p = Tf/h:
//   order 1: f0 = 1/(1 + p), f1 = p f0, f2 = 0
//   order 2: f0 = 1/(p^2 + sqrt(2) p + 1), f1 = (2 p^2 + sqrt(2) p) f0, f2 = -p^2 f0
//   yf = yf_prev + f0 (y - yf_prev) + f2 (yf_prev2 - yf_prev)
//        (= f0 y + f1 yf_prev + f2 yf_prev2: f0 + f1 + f2 = 1, and this form passes a
//        constant y exactly in float too; then the lines above with y := yf,
//   ad = 0, bd = Kp Td/h: D = -Kp Td (yf - yf_prev)/h)
//   yf_prev2 = yf_prev   (before y_prev = yf)
// Reset(y0) sets the filter's history to y0 too (the filter at rest on y0).
#pragma once

#include <cmath>
#include <limits>
#include <optional>

#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/transfer_function.h"

namespace identune::design {

/// The measurement filter F(s) (the header's comment): order 0 is none (the derivative's own
/// filter N acts), 1 or 2 with time constant Tf [s] > 0.
struct MeasurementFilter {
  int order = 0;
  double Tf = 0.0;  ///< [s], used when order > 0
};

/// Validated, immutable controller parameters.
class PidGains {
 public:
  /// @param Kp  proportional gain, finite and != 0
  /// @param Ti  integral time [s], > 0; +infinity for no integral action (a PD or P controller)
  /// @param Td  derivative time [s], finite and >= 0
  /// @param b   set-point weight, finite and >= 0
  /// @param N   derivative filter constant, finite and > 0 (typically 3 to 20)
  /// @param umin, umax  output limits, umin < umax (infinite when absent)
  /// @param Tt  anti-windup tracking time [s], > 0; default sqrt(Ti Td), or Ti if Td = 0
  ///            or Ti is infinite
  /// @throws identune::InvalidInput naming the parameter and the rule, e.g. "Ti 0 s is not
  ///         positive", "umin 5 is not below umax 1".
  PidGains(double Kp, double Ti, double Td, double b, double N,
           std::optional<double> umin = std::nullopt, std::optional<double> umax = std::nullopt,
           std::optional<double> Tt = std::nullopt);

  double Kp() const { return Kp_; }
  double Ti() const { return Ti_; }
  double Td() const { return Td_; }
  double b() const { return b_; }
  double N() const { return N_; }
  double Tt() const { return Tt_; }
  /// -infinity when absent.
  double umin() const { return umin_; }
  /// +infinity when absent.
  double umax() const { return umax_; }
  bool has_limits() const { return std::isfinite(umin_) || std::isfinite(umax_); }
  /// Order 0 (none) unless set by WithFilter.
  const MeasurementFilter& filter() const { return filter_; }
  /// A copy with the measurement filter F; N is kept but no longer acts.
  /// @throws identune::InvalidInput for an order other than 0, 1, 2 or, with order 1 or 2,
  ///         Tf not finite and > 0 ("Tf 0 s is not positive").
  PidGains WithFilter(const MeasurementFilter& filter) const;

  /// C(s), the feedback path from y (sign: u = ... - C y), as a transfer function.
  analysis::TransferFunction Feedback() const;
  /// F(s), the set-point path from r. @throws identune::InvalidInput when it is zero
  /// (b = 0 and no integral action).
  analysis::TransferFunction SetPoint() const;

 private:
  double Kp_, Ti_, Td_, b_, N_, Tt_, umin_, umax_;
  MeasurementFilter filter_;
};

/// The discrete coefficients of the algorithm above for sample time Ts.
/// filter_order 0: no measurement filter (f0, f1, f2 unused); 1 or 2: yf as above (f1 = 1
/// - f0 - f2 enters the transfer function only), with ad = 0 and bd = Kp Td/h.
struct PidCoefficients {
  double Kp = 0.0, b = 0.0, bi = 0.0, ad = 0.0, bd = 0.0, ao = 0.0;
  int filter_order = 0;
  double f0 = 1.0, f1 = 0.0, f2 = 0.0;
  double umin = -std::numeric_limits<double>::infinity();
  double umax = std::numeric_limits<double>::infinity();
};

/// @throws identune::InvalidInput unless Ts is finite and > 0. Any such Ts is accepted: the
/// tuner discretises candidates whose Ti may lie below Ts, and the loop judges them.
PidCoefficients Discretize(const PidGains& gains, double Ts);

/// The sample-time rules of a controller that is to run (the exported firmware): Ts < Ti,
/// else bi = Kp Ts/Ti >= Kp and the integral acts more than fully in one sample; with output
/// limits also Ts < Tt, else ao = Ts/Tt >= 1 and the anti-windup over-corrects.
/// @throws identune::InvalidInput naming the rule ("Ts 0.1 s is not below Ti 0.05 s: ..."),
///         or as Discretize.
void CheckSampleTime(const PidGains& gains, double Ts);

/// The linear part of the discrete algorithm (limits ignored) as a filter from -y to u:
///   C(z) = (Kp + bi z^-1/(1 - z^-1) + bd (1 - z^-1)/(1 - ad z^-1)) Fd(z),
///   Fd(z) = f0/(1 - f1 z^-1 - f2 z^-2)   (1 without a measurement filter),
/// for the sampled-loop analysis (analysis/loop_analysis.h).
analysis::DiscreteFilter DiscreteFeedback(const PidCoefficients& c);

/// The controller's state and one-sample step.
class RefinedPid {
 public:
  RefinedPid(const PidGains& gains, double Ts) : c_(Discretize(gains, Ts)) {}
  explicit RefinedPid(const PidCoefficients& coefficients) : c_(coefficients) {}

  /// I = 0, D = 0, y_prev = y0 (and the filter's history y0).
  void Reset(double y0) {
    I_ = 0.0;
    D_ = 0.0;
    y_prev_ = y0;
    y_prev2_ = y0;
  }

  /// One sample: reads r and y, returns u (the header's algorithm, line by line). Defined
  /// in the library, which is compiled without floating-point contraction.
  double Step(double r, double y);

  double integral() const { return I_; }
  double derivative() const { return D_; }
  const PidCoefficients& coefficients() const { return c_; }

 private:
  PidCoefficients c_;
  double I_ = 0.0;
  double D_ = 0.0;
  double y_prev_ = 0.0;
  double y_prev2_ = 0.0;
};

}  // namespace identune::design
