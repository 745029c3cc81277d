// The recording and reference model shipped in datasets/paper-servo/, compiled into the
// executable so that `identune run` works from any folder, in the build tree and after
// install, with no data files to find.
#pragma once

#include <string_view>

namespace identune::cli {

/// data.csv of datasets/paper-servo (synthetic; see datasets/README.md).
std::string_view DefaultDatasetCsv();
/// model.json of datasets/paper-servo: the paper's Eq. 19, from which the data were made.
std::string_view DefaultModelJson();
/// How the dataset is named in messages.
inline constexpr std::string_view kDefaultDatasetName = "datasets/paper-servo/data.csv";
inline constexpr std::string_view kDefaultModelName = "datasets/paper-servo/model.json";

}  // namespace identune::cli
