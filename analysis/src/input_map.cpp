#include "identune/analysis/input_map.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

namespace identune::analysis {

bool InputMap::IsValid(std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why != nullptr) *why = std::move(reason);
    return false;
  };
  if (!std::isfinite(offset)) return fail(fmt::format("input offset {} is not finite", offset));
  if (deadzone) {
    if (!std::isfinite(deadzone->lower) || !std::isfinite(deadzone->upper)) {
      return fail(fmt::format("dead zone [{}, {}] is not finite", deadzone->lower,
                              deadzone->upper));
    }
    if (deadzone->lower > deadzone->upper) {
      return fail(fmt::format("dead zone lower threshold {} is above the upper {}",
                              deadzone->lower, deadzone->upper));
    }
  }
  return true;
}

}  // namespace identune::analysis
