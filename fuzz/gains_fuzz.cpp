// The gains-file reader on arbitrary bytes: valid gains or InvalidInput.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/workflow/gains_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    identune::workflow::ParseGains(text, "fuzz.json");
  } catch (const identune::InvalidInput&) {
  }
  return 0;
}
