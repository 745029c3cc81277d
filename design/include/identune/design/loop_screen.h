// The tuner's fast feasibility test for the refined PID on a fixed plant: is the loop
// stable (Nyquist), and what is Ms = max |1/(1+L)| (the paper's Eq. 17)? The tuner asks
// this tens of thousands of times per run, so the plant's frequency response is computed
// once, on a grid that covers every controller in the search box, and each candidate only
// costs its own C(jw) on that grid.
//
//   const LoopScreen screen(plant, LoopScreen::Loop::kContinuous, {Ku, Tu, Tu}, 10.0, 0.001);
//   const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td);   // v.stable, v.Ms
//
// Method (as analysis/loop_analysis.h, specialised). Grid: analysis/loop_limits.h's rule
// at 100 points per decade (LoopGrid's points) from 1e-3 of the lowest feature (plant poles
// and zeros, 1/theta, 1/ti_max) up to where kp_max (1 + N) |G - G(inf)| < 1e-3
// (continuous, the top raised threefold at a time) or to pi/Ts (sampled). Open-loop poles
// and the winding of 1 + L are analysis/nyquist_winding.h's, as in AnalyzeLoop. Ms: the two lowest
// local minima of |1 + L| on the grid, and the two dips whose grid value less their relief
// lies lowest (a narrow deadtime ripple's bottom can fall between grid points), are refined
// by golden-section search to 1e-9 in ln w. Where the grid samples a deadtime's ripple too
// sparsely (continuous, at high frequency), the ripple's envelope bounds each peak and, where
// it exceeds the peak found, the ripple tops beneath its maximum are searched
// (analysis/delay_ripple.h). The verdict agrees with AnalyzeLoop (tested on random
// controllers); the tuner confirms its final answer with AnalyzeLoop itself.
#pragma once

#include <cmath>
#include <complex>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/nyquist_winding.h"
#include "identune/analysis/transfer_function.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

class LoopScreen {
 public:
  /// kContinuous: C(s) of refined_pid.h with the plant and its exact deadtime.
  /// kSampled: the discrete algorithm (Discretize) with the exact ZOH plant at Ts.
  enum class Loop { kContinuous, kSampled };
  /// The largest gains the screened controllers will have (> 0); they set the grid.
  struct Range {
    double kp_max = 1.0;
    double ti_max = 1.0;  ///< [s]
    double td_max = 1.0;  ///< [s]
  };
  /// The screened controllers' form (refined_pid.h) and the peaks to compute besides Ms.
  struct Form {
    int filter_order = 0;  ///< 0: the derivative filter N; 1, 2: a measurement filter Tf
    double N = 10.0;       ///< with filter_order 0, > 0: the fixed N, or the largest tuned N
    /// With filter_order 0: N differs per controller (Check's `filter`), up to `N`.
    bool tune_N = false;
    double tf_min = 0.0;   ///< with a filter: the smallest Tf screened [s], > 0 (sets the grid)
    bool mt = false;       ///< compute Mt = max |L/(1+L)|
    bool mks = false;      ///< compute Mks = max |C/(1+L)|, noise to control
  };
  /// Default: not stable (a neutral loop, see Check). Mt and Mks are 0 unless asked for.
  struct Verdict {
    bool stable = false;
    double Ms = 0.0;
    double Ms_frequency_rad_per_s = 0.0;  ///< +inf where Ms is the limit w -> inf
    double Mt = 0.0;
    double Mks = 0.0;
  };

  /// @param N   derivative filter constant of every screened controller, > 0
  /// @param Ts  sample time [s] (used by kSampled only), > 0
  /// @throws identune::InvalidInput for open-loop poles on the imaginary axis other than
  ///         s = 0, or an invalid range, N or Ts.
  LoopScreen(const analysis::TransferFunction& plant, Loop loop, const Range& range, double N,
             double Ts);
  /// As above, for controllers of `form`. With a filter the grid's top bounds |C| by
  /// kp_max (1 + td_max/tf_min) (|F| <= 1, |j w Td F| <= Td/Tf for both orders) and reaches
  /// at least 10/tf_min, above the filter's corner; with a tuned N by kp_max (1 + N), N the
  /// largest. @throws as above, and for a filter order other than 0, 1, 2, tune_N with a
  /// filter, N not > 0 without one, or tf_min not > 0 with one.
  LoopScreen(const analysis::TransferFunction& plant, Loop loop, const Range& range,
             const Form& form, double Ts);

  /// Kp != 0 finite, Ti > 0 finite, Td >= 0 finite (not validated: the tuner's box is).
  /// A biproper plant with deadtime and |C(inf) G(inf)| >= 1 is a neutral loop
  /// (analysis/loop_limits.h, AnalyzeLoop's test): the default Verdict (not stable). From
  /// 1 - 1e-3 up to 1 the grid cannot settle the winding beyond its end: not stable either
  /// (AnalyzeLoop may find it stable), with Ms = 1/(1 - |L(inf)|) >= 1000, the bound that
  /// AnalyzeLoop's Ms also meets. Ms includes the limit w -> inf (1 for a strictly proper
  /// loop). Mt and Mks (when the form asks) include w -> 0+ and, continuous, w -> inf
  /// (|C(inf)| times Ms's limit there); each is refined by golden-section search at its two
  /// largest grid maxima and the two whose value plus relief is largest. `filter`: the
  /// measurement filter's time constant Tf, or with Form::tune_N this controller's N (else
  /// ignored; not validated). Thread-safe.
  ///
  /// With `stop` (the tuner's limits) the check ends as soon as the verdict fails them: a
  /// grid value of |S|, |T| or |C S| above its limit ends the scan, unsettled (stable false,
  /// that value in Ms, Mt or Mks, a lower bound above the limit, the others 0); an unstable
  /// loop or Ms above stop->ms leaves Mt and Mks 0; and Mt or Mks is returned as soon as it
  /// is known to exceed its limit (then a lower bound above the limit).
  struct Limits {
    double ms = HUGE_VAL, mt = HUGE_VAL, mks = HUGE_VAL;
  };
  Verdict Check(double Kp, double Ti, double Td, double filter = 0.0,
                const Limits* stop = nullptr) const;

  std::size_t grid_points() const { return w_.size(); }

 private:
  // N: the derivative filter's (filter order 0), per controller with Form::tune_N.
  std::complex<double> ControllerAt(double Kp, double Ti, double Td, double N, double Tf,
                                    double w) const;
  PidCoefficients SampledCoefficients(double Kp, double Ti, double Td, double N, double Tf) const;
  std::complex<double> PlantAt(double w) const;

  analysis::TransferFunction plant_;
  analysis::SampledPlant sampled_;
  Loop loop_;
  Form form_;
  double Ts_;
  analysis::OpenLoopPoles open_loop_;  // plant's, plus the controller's integrator
  double plant_at_infinity_ = 0.0;     // G(inf) of a biproper continuous plant, else 0
  double control_at_zero_ = 0.0;       // lim |C S| as w -> 0+: 1/|G(0)|, 0 if G integrates
  std::vector<double> w_;
  std::vector<std::complex<double>> plant_on_grid_;
  std::vector<double> inverse_plant_norm_;  // 1/|G|^2 on the grid, +inf where G = 0
  // Per grid point, controller factors that do not depend on the gains: continuous
  // 1/(j w) and j w; sampled z^-1/(1 - z^-1) and 1 - z^-1.
  std::vector<std::complex<double>> integral_factor_, derivative_factor_;
  std::vector<std::complex<double>> z_inverse_;
  // Continuous with a deadtime: where the grid samples the deadtime's ripple too sparsely
  // (analysis/delay_ripple.h), whose envelope then bounds the peaks.
  std::vector<char> ripple_unresolved_;
};

}  // namespace identune::design
