// Reference profiles for the simulated loop (analyze, tune): a recording (CSV, or a .mat
// file, see identune/ident/recording_reader.h) with signals time and r sampled at the
// loop's Ts. The profile sets the horizon: its length times Ts.
#pragma once

#include <string>
#include <vector>

namespace identune::workflow {

/// r[k] of the file. @throws identune::InvalidInput naming the file when its sample time
/// differs from Ts by more than 1 %, or as the recording's reader does.
std::vector<double> ReadReferenceProfile(const std::string& path, double Ts);

}  // namespace identune::workflow
