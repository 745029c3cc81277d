#include "identune/ident/excitation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "identune/analysis/error.h"
#include "identune/analysis/random.h"

namespace identune::ident {
namespace {

constexpr double kMaxSamples = 1e8;

void Validate(const ExcitationOptions& options) {
  ThrowIfInvalid(options);
}

// Number of samples each level is held for.
std::size_t HoldSamples(const ExcitationOptions& options) {
  return static_cast<std::size_t>(std::max(1.0, std::round(options.hold_s / options.Ts)));
}

}  // namespace

bool ExcitationOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!std::isfinite(Ts) || Ts <= 0.0) return fail(fmt::format("Ts {} s is not positive", Ts));
  if (!std::isfinite(duration_s) || duration_s <= 0.0) {
    return fail(fmt::format("duration {} s is not positive", duration_s));
  }
  if (duration_s / Ts > kMaxSamples) {
    return fail(fmt::format("duration {} s at Ts {} s is more than {:g} samples", duration_s, Ts,
                            kMaxSamples));
  }
  if (!std::isfinite(low) || !std::isfinite(high) || !(high > low)) {
    return fail(fmt::format("levels {}:{} are not finite with low < high", low, high));
  }
  if (!std::isfinite(hold_s) || hold_s < Ts) {
    return fail(fmt::format("hold {} s is shorter than Ts {} s", hold_s, Ts));
  }
  return true;
}

std::size_t ExcitationOptions::samples() const {
  return static_cast<std::size_t>(std::llround(duration_s / Ts)) + 1;
}

std::vector<double> MultiLevelSteps(const ExcitationOptions& options) {
  Validate(options);
  analysis::Random random(options.seed);
  const std::size_t hold = HoldSamples(options);
  std::vector<double> u(options.samples());
  double level = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (k % hold == 0) level = options.low + (options.high - options.low) * random.Uniform();
    u[k] = level;
  }
  return u;
}

std::vector<double> Prbs(const ExcitationOptions& options) {
  Validate(options);
  analysis::Random random(options.seed);
  std::uint32_t state = 0;
  while (state == 0) state = static_cast<std::uint32_t>(random.Next() & 0x7FFFu);  // 15 bits
  const std::size_t hold = HoldSamples(options);
  std::vector<double> u(options.samples());
  bool bit = false;
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (k % hold == 0) {
      // Fibonacci LFSR for x^15 + x^14 + 1: feedback of bits 15 and 14.
      const std::uint32_t feedback = ((state >> 14) ^ (state >> 13)) & 1u;
      state = ((state << 1) | feedback) & 0x7FFFu;
      bit = (state & 1u) != 0;
    }
    u[k] = bit ? options.high : options.low;
  }
  return u;
}

void AddGaussianNoise(std::span<double> y, double sd, std::uint64_t seed) {
  if (!std::isfinite(sd) || sd < 0.0) {
    throw InvalidInput(fmt::format("noise standard deviation {} is not finite and >= 0", sd));
  }
  if (sd == 0.0) return;
  analysis::Random random(seed ^ 0x6E6F697365ULL);  // decorrelate from an input of the same seed
  for (double& value : y) value += sd * random.Normal();
}

}  // namespace identune::ident
