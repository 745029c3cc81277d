// Human-readable renderings shared by the subcommands' terminal output.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "identune/analysis/transfer_function.h"

namespace identune::workflow {

/// "1778 e^(-0.0188 s) / (s^2 + 81.15 s + 1813)"; 6 significant digits.
std::string FormatTransferFunction(const analysis::TransferFunction& g);

/// A number for a table: 6 significant digits, no exponent unless needed.
std::string FormatNumber(double value);

/// "value or none", the one form for an absent quantity (no phase crossover, no ultimate
/// gain): FormatNumber(*value) followed by `unit`, or "none".
std::string FormatOrNone(const std::optional<double>& value, std::string_view unit = "");

/// FormatNumber(value) when it is finite, else `otherwise` ("none" where a non-finite
/// value stands for an absent one, e.g. no output limit; "inf" for an unbounded cost).
std::string FormatFinite(double value, std::string_view otherwise = "none");
/// The same for a quantity that may be absent: `otherwise` when absent or not finite.
std::string FormatFinite(const std::optional<double>& value, std::string_view otherwise = "none");

/// `text` with every line longer than `width` broken at spaces (a help footer: prose lines
/// of any length, examples indented and short). Lines within `width` are kept as they are.
std::string Wrap(std::string_view text, std::size_t width = 90);

}  // namespace identune::workflow
