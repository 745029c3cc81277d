// The .mat reader on arbitrary bytes: it either returns a recording whose every value is
// finite and whose time grows, or refuses with identune::InvalidInput. ParseMat hands the
// bytes to matio through a temporary file (matio and HDF5 read only files), so each input
// costs a small file write. Read twice: with the default selection (time, u, y and a
// variable Ts, as in the seeds) and with matrix columns (log:1, log:2, log:3).
// The seeds in fuzz/corpus/mat are written by mat_seeds.cpp (the `identune_mat_seeds`
// program of this preset) with matio.
//
// Only v5/v7 files are fuzzed. A v7.3 file is HDF5, which identune cannot check before
// HDF5 parses it, and Debian's HDF5 1.10.8 overflows heap buffers on corrupt files (found
// within a minute here: H5Aopen_by_name called by matio's v7.3 listing reads past an
// attribute message). So v7.3 inputs return at once: a v7.3 file is as safe to read as
// HDF5 makes it, and should come from a trusted source.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/ident/mat_reader.h"

namespace {

void Check(std::string_view content, const identune::ident::CsvOptions& options) {
  try {
    const identune::ident::IoData d = identune::ident::ParseMat(content, "fuzz.mat", options);
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (!std::isfinite(d.u()[k]) || !std::isfinite(d.y()[k])) std::abort();
      if (k > 0 && !(d.time()[k] > d.time()[k - 1])) std::abort();
    }
  } catch (const identune::InvalidInput&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  // The v7.3 header: version 0x0200 in either byte order (see above).
  if (size >= 128 &&
      ((data[124] == 0x00 && data[125] == 0x02) || (data[124] == 0x02 && data[125] == 0x00))) {
    return 0;
  }
  Check(content, {});
  Check(content, {.time_column = "log:1", .input_column = "log:2", .output_column = "log:3"});
  return 0;
}
