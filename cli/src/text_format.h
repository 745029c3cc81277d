// Human-readable renderings shared by the subcommands' terminal output.
#pragma once

#include <string>

#include "identune/analysis/transfer_function.h"

namespace identune::cli {

/// "1778 e^(-0.0188 s) / (s^2 + 81.15 s + 1813)"; 6 significant digits.
std::string FormatTransferFunction(const analysis::TransferFunction& g);

/// A number for a table: 6 significant digits, no exponent unless needed.
std::string FormatNumber(double value);

}  // namespace identune::cli
