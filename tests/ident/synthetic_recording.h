// Test helper: a recording made the way a lab would, from a known plant: multi-level steps
// (0..5, holds of hold_s), the response from rest or from the steady state of the first
// input, seeded white noise and an output offset.
#pragma once

#include <cstdint>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/input_map.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/io_data.h"

namespace identune::ident::testing {

inline IoData Record(const analysis::TransferFunction& g, double Ts, double duration_s,
                     double noise_sd, std::uint64_t seed, bool steady_start = false,
                     double offset = 0.0, double hold_s = 0.2) {
  ExcitationOptions excitation;
  excitation.Ts = Ts;
  excitation.duration_s = duration_s;
  excitation.seed = seed;
  excitation.hold_s = hold_s;
  const std::vector<double> u = MultiLevelSteps(excitation);
  const analysis::SampledPlant plant(g, Ts);
  analysis::InitialState start;
  if (steady_start) start = {analysis::SteadyState(plant, u.front()), u.front()};
  std::vector<double> y = analysis::Simulate(plant, u, start);
  AddGaussianNoise(y, noise_sd, seed);
  for (double& v : y) v += offset;
  return IoData::FromSamples(u, y, Ts);
}

/// A drive's recording through an input characteristic: multi-level steps u in
/// [low, high] (holds of hold_s), the linear part g driven by v = map(u) from rest with
/// v = 0 before the record (an integrator's initial condition), seeded noise, and
/// `offset` added (the initial output). Simulated by analysis::Simulate of g on the mapped
/// input, independently of the fit's own simulation.
inline IoData RecordMapped(const analysis::TransferFunction& g, const analysis::InputMap& map,
                           double Ts, double duration_s, double noise_sd, std::uint64_t seed,
                           double offset = 0.0, double hold_s = 0.2, double low = 0.0,
                           double high = 5.0) {
  ExcitationOptions excitation;
  excitation.Ts = Ts;
  excitation.duration_s = duration_s;
  excitation.seed = seed;
  excitation.hold_s = hold_s;
  excitation.low = low;
  excitation.high = high;
  const std::vector<double> u = MultiLevelSteps(excitation);
  std::vector<double> v;
  for (const double x : u) v.push_back(map(x));
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(g, Ts), v);
  AddGaussianNoise(y, noise_sd, seed);
  for (double& value : y) value += offset;
  return IoData::FromSamples(u, y, Ts);
}

}  // namespace identune::ident::testing
