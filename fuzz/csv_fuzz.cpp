// The CSV reader on arbitrary bytes: it either returns a recording whose every value is
// finite and whose time grows, or refuses with identune::InvalidInput.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/ident/csv_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const identune::ident::IoData d = identune::ident::ParseCsv(text, "fuzz.csv", {});
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (!std::isfinite(d.u()[k]) || !std::isfinite(d.y()[k])) std::abort();
      if (k > 0 && !(d.time()[k] > d.time()[k - 1])) std::abort();
    }
  } catch (const identune::InvalidInput&) {
  }
  return 0;
}
