// SynthesisOptions::IsValid, apart from the solver (mechanism_synthesis.cpp) so that the
// dimensions reader, which validates bounds files with it, does not pull in Ceres.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <utility>

#include "identune/design/mechanism_synthesis.h"

namespace identune::design {

bool SynthesisOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const auto& b = bounds[i];
    if (!(std::isfinite(b.lower) && std::isfinite(b.upper) && b.lower > 0.0 && b.lower < b.upper)) {
      return fail(fmt::format("bounds of r{}: [{}, {}] are not 0 < lower < upper", i + 1, b.lower,
                              b.upper));
    }
  }
  if (gamma_bounds && !(std::isfinite(gamma_bounds->lower) && std::isfinite(gamma_bounds->upper) &&
                        gamma_bounds->lower < gamma_bounds->upper)) {
    return fail("bounds of gamma_rad are not finite with lower < upper");
  }
  if (!std::isfinite(gamma_rad)) return fail("gamma_rad is not finite");
  if (!(pitch_mm > 0.0) || !std::isfinite(pitch_mm)) {
    return fail(fmt::format("pitch {} mm is not positive", pitch_mm));
  }
  if (!(input_rpm > 0.0) || !std::isfinite(input_rpm)) {
    return fail(fmt::format("input speed {} rpm is not positive", input_rpm));
  }
  if (starts < 1) return fail(fmt::format("starts {} is below 1", starts));
  return true;
}

}  // namespace identune::design
