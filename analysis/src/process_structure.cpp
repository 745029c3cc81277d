#include "identune/analysis/process_structure.h"

#include <fmt/format.h>

#include <array>
#include <utility>

namespace identune::analysis {

namespace {

constexpr std::array<ProcessStructure, 9> kAll = {{
    {1, false, false},
    {2, false, false},
    {3, false, false},
    {1, true, false},
    {2, true, false},
    {3, true, false},
    {0, false, true},
    {1, false, true},
    {2, false, true},
}};

}  // namespace

std::string ProcessStructure::Code() const {
  return fmt::format("P{}D{}{}", poles, zero ? "Z" : "", integrator ? "I" : "");
}

std::optional<ProcessStructure> ProcessStructure::Parse(std::string_view code) {
  for (const ProcessStructure& s : kAll) {
    if (s.Code() == code) return s;
  }
  return std::nullopt;
}

bool ProcessStructure::IsValid(std::string* why) const {
  for (const ProcessStructure& s : kAll) {
    if (s == *this) return true;
  }
  if (why != nullptr) {
    *why = fmt::format("{} is not a process-model structure (P1D..P3D, P1DZ..P3DZ, P0DI..P2DI)",
                       Code());
  }
  return false;
}

std::optional<ProcessStructure> ProcessStructure::Seed() const {
  if (zero) return ProcessStructure{poles, false, integrator};
  const int lowest = integrator ? 0 : 1;
  if (poles <= lowest) return std::nullopt;
  return ProcessStructure{poles - 1, false, integrator};
}

std::span<const ProcessStructure> AllProcessStructures() { return kAll; }

}  // namespace identune::analysis
