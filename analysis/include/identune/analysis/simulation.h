// Open-loop simulation of a sampled plant (discretization.h) driven by a held input:
// the response of the drive to the voltage sequence of an experiment, the model output
// that identification compares with the recording, and step responses.
//
//   const SampledPlant plant(g, 0.001);
//   std::vector<double> y = Simulate(plant, u);                  // from rest
//   std::vector<double> step = StepResponse(g, 0.001, 2000);     // 2 s of unit step
//
// Sample k of the output is y(k Ts): the ZOH model is exact at the sample instants, for
// any input held between samples, with the deadtime's fractional part included.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/plant_step.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

/// Where a simulation starts.
struct InitialState {
  /// State of the realisation at k = 0; empty means zero (rest). Coordinates are those of
  /// SampledPlant; obtain meaningful values from SteadyState().
  Eigen::VectorXd x;
  /// Value the input held before k = 0; it is what the delay line releases first.
  double u_before = 0.0;
};

/// The step-by-step form of Simulate, for loops that compute each input from the output
/// (sampled-data feedback): read y[k] with Output(), then apply u[k] with Advance(u[k]).
///
/// A biproper plant without deadtime passes u[k] straight to y[k]: y[k] = FreeOutput() +
/// feedthrough() u[k], with feedthrough() = D. A feedback loop then solves that equation
/// together with its controller's (design/closed_loop.h does) before it calls Advance.
/// Every other plant has feedthrough() = 0 and FreeOutput() = Output() = y[k].
class PlantStepper {
 public:
  /// @throws identune::InvalidInput for an initial state of the wrong size.
  explicit PlantStepper(const SampledPlant& plant, const InitialState& initial = {});
  /// The stepper keeps a reference to the plant: a temporary would dangle.
  explicit PlantStepper(SampledPlant&& plant, const InitialState& initial = {}) = delete;
  /// Not copied: the stepper reads its own copy of the matrices.
  PlantStepper(const PlantStepper&) = delete;
  PlantStepper& operator=(const PlantStepper&) = delete;

  /// y(k Ts) for the inputs applied so far.
  /// @throws identune::InvalidInput when feedthrough() != 0 (y[k] needs u[k]: read
  ///         FreeOutput() and feedthrough()).
  double Output() const;
  /// The part of y(k Ts) that the inputs before k fix: y[k] = FreeOutput() + feedthrough() u[k].
  double FreeOutput() const { return stepper_.FreeOutput(); }
  /// How much of u[k] reaches y[k]: D for a biproper plant without deadtime, else 0.
  double feedthrough() const { return stepper_.feedthrough(); }
  /// Holds u over [k Ts, (k+1) Ts) and moves to sample k + 1.
  void Advance(double u) { stepper_.Advance(u); }

 private:
  FlatPlant flat_;                 // the matrices as AdvanceState reads them
  DelayedPlantStepper<> stepper_;  // reads flat_
};

/// Writes y[k], k = 0..u.size()-1, into `y` (same size as `u`). Reuses the caller's
/// buffer: this is the form for loops that simulate many times.
/// @throws identune::InvalidInput if sizes differ or `initial.x` has the wrong size.
void Simulate(const SampledPlant& plant, std::span<const double> u, std::span<double> y,
              const InitialState& initial = {});

/// Convenience form that allocates the output.
std::vector<double> Simulate(const SampledPlant& plant, std::span<const double> u,
                             const InitialState& initial = {});

/// The state in which the plant stays when the input is held at `u` forever: the fixed
/// point of the map that Simulate steps, (I - Phi) x = (Gamma_a + Gamma_b) u, by full-pivot
/// LU, so that a simulation started there stays put to rounding (1e-13 relative over 1000
/// samples). In exact arithmetic it is the canonical form's continuous equilibrium
/// x = (0, ..., 0, u/a_n), which the fit's dual-number simulation writes in closed form
/// (ident/src/model_structures.h, SimulateCanonical: no solve, derivatives in the level and
/// the a_i for free). The two are kept apart: in double they differ by the conditioning of
/// I - Phi, up to 4e-10 relative for poles slow against Ts (started from the closed form,
/// Simulate's output drifts by up to 1e-11 over 1000 samples), and this one's bits are
/// SimulateFit's and the tests'.
/// @throws identune::InvalidInput when I - Phi is singular in double precision (a pole at
///         s = 0, or one too slow for this Ts to tell from it: no equilibrium).
Eigen::VectorXd SteadyState(const SampledPlant& plant, double u);

/// Response to a step of `amplitude` applied at t = 0 from rest, `samples` samples at Ts.
std::vector<double> StepResponse(const TransferFunction& g, double Ts, std::size_t samples,
                                 double amplitude = 1.0);

}  // namespace identune::analysis
