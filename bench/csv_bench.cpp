// CSV parsing speed. Target: 10^6 rows of "time,u,y" parse in well under a second in a
// Release build.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>

#include "identune/ident/csv_reader.h"
#include "identune/ident/io_data.h"

namespace {

// A 1 kHz recording with realistic cell widths: time with 3 decimals, u a square wave,
// y a smooth response printed with 6 significant digits.
std::string MakeCsv(std::size_t rows) {
  std::string text = "time,u,y\n";
  text.reserve(rows * 28);
  double y = 0.0;
  for (std::size_t k = 0; k < rows; ++k) {
    const double u = (k / 500) % 2 == 0 ? 1.0 : -1.0;
    y = 0.98 * y + 0.02 * u;
    fmt::format_to(std::back_inserter(text), "{:.3f},{},{:.6g}\n", static_cast<double>(k) * 1e-3, u,
                   y);
  }
  return text;
}

void BM_ParseCsv1e6Rows(benchmark::State& state) {
  constexpr std::size_t kRows = 1'000'000;
  const std::string text = MakeCsv(kRows);  // built once, outside the timed loop
  for (auto _ : state) {
    identune::ident::IoData data = identune::ident::ParseCsv(text, "bench.csv");
    benchmark::DoNotOptimize(data.y().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseCsv1e6Rows)->Unit(benchmark::kMillisecond);

}  // namespace
