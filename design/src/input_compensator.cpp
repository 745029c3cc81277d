#include "identune/design/input_compensator.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "identune/analysis/error.h"

namespace identune::design {

bool InputCompensator::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!std::isfinite(u0) || !std::isfinite(lower) || !std::isfinite(upper) || !std::isfinite(w)) {
    return fail("compensator: u0, lower, upper and w must be finite");
  }
  if (lower > upper) {
    return fail(fmt::format("compensator: lower {} is above upper {}", lower, upper));
  }
  if (w < 0.0) return fail(fmt::format("compensator: w {} is negative", w));
  if (w == 0.0 && lower < upper) {
    return fail("compensator: w is 0 with a dead zone of positive width (u would jump at c = 0)");
  }
  return true;
}

void RequireLimitsBeyondDeadZone(const InputCompensator& k, double umin, double umax) {
  if (k.lower == k.upper) return;  // an offset only: no zone to leave
  if (umax <= k.u0 + k.upper && umin >= k.u0 + k.lower) {
    throw InvalidInput(fmt::format(
        "the plant's dead zone [{}, {}] (about u0 {}) is wider than the actuator range [{}, {}]: "
        "no applied input leaves it, so no command moves the plant; widen the limits",
        k.u0 + k.lower, k.u0 + k.upper, k.u0, umin, umax));
  }
}

InputCompensator CompensatorFor(const analysis::InputMap& map, double band_fraction) {
  ThrowIfInvalid(map, "input map");
  if (!std::isfinite(band_fraction) || !(band_fraction > 0.0)) {
    throw InvalidInput(
        fmt::format("compensator band fraction {} is not finite and positive", band_fraction));
  }
  InputCompensator k;
  k.u0 = map.offset;
  if (map.deadzone) {
    k.lower = map.deadzone->lower;
    k.upper = map.deadzone->upper;
  }
  k.w = band_fraction * (k.upper - k.lower);
  return k;
}

}  // namespace identune::design
