// The model-file readers on arbitrary bytes: a valid plant (transfer function and input
// characteristic) and model set, or InvalidInput.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/workflow/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    identune::workflow::ParsePlant(text, "fuzz.json");
  } catch (const identune::InvalidInput&) {
  }
  try {
    identune::workflow::ParseModelSet(text, "fuzz.json");
  } catch (const identune::InvalidInput&) {
  }
  return 0;
}
