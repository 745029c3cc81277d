// How well a simulated model output matches a measured one, in the measures system
// identification users compare models by.
//
//   double fit = FitPercent(data.y(), y_model);   // 100 is perfect, 0 is "the mean"
//
// FitPercent is the normalised root-mean-square fit of MATLAB's `compare`:
//   fit = 100 (1 - ||y - y_model|| / ||y - mean(y)||),
// which can be negative when the model is worse than the constant mean.
#pragma once

#include <span>

namespace identune::ident {

/// @throws identune::InvalidInput if the sizes differ, are 0, or `measured` is constant.
double FitPercent(std::span<const double> measured, std::span<const double> simulated);

}  // namespace identune::ident
