// The mechanism-dimensions reader on arbitrary bytes: valid dimensions or InvalidInput;
// accepted dimensions are then evaluated, which must not crash either.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/design/mechanism.h"
#include "identune/workflow/mechanism_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto m = identune::workflow::ParseDimensions(text, "fuzz.json");
    identune::design::CheckAssembly(m, 36);
  } catch (const identune::InvalidInput&) {
  }
  return 0;
}
