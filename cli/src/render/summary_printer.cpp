#include "render/summary_printer.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <utility>

#include "text_format.h"

namespace identune::cli {
namespace {

void AppendSignal(fmt::memory_buffer& out, const char* role, const std::string& name,
                  const std::string& unit, const ident::SignalStatistics& s) {
  fmt::format_to(std::back_inserter(out), "  {:<7} {:<12} {:<8} {:>11} {:>11} {:>11} {:>11}\n",
                 role, name, unit.empty() ? "-" : unit, FormatNumber(s.min), FormatNumber(s.max),
                 FormatNumber(s.mean), FormatNumber(s.std));
}

}  // namespace

std::string FormatDataSummary(const std::string& source, const ident::IoData& data,
                              const ident::DataSummary& summary) {
  fmt::memory_buffer out;
  auto add = [&]<typename... Args>(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
  };
  add("{}: {} samples, Ts {} s ({} Hz), duration {} s\n", source, summary.samples,
      FormatNumber(summary.Ts), FormatNumber(1.0 / summary.Ts), FormatNumber(summary.duration_s));
  add("  {:<7} {:<12} {:<8} {:>11} {:>11} {:>11} {:>11}\n", "signal", "column", "unit", "min",
      "max", "mean", "std");
  AppendSignal(out, "input", data.input_name(), data.input_unit(), summary.input);
  AppendSignal(out, "output", data.output_name(), data.output_unit(), summary.output);
  if (summary.time_constant_estimate_s) {
    const double tau = *summary.time_constant_estimate_s;
    add("dominant time constant (first-order ARX estimate): {} s, {} samples\n", FormatNumber(tau),
        FormatNumber(std::round(tau / summary.Ts)));
  } else {
    add("dominant time constant: no first-order estimate (the data do not look like a stable "
        "lag)\n");
  }
  if (summary.warnings.empty()) {
    add("no warnings\n");
  } else {
    for (const std::string& warning : summary.warnings) add("warning: {}\n", warning);
  }
  return fmt::to_string(out);
}

}  // namespace identune::cli
