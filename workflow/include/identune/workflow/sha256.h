// SHA-256 (FIPS 180-4) of a byte string, as lowercase hex: run.json records the digest of
// every input file, so that a result can be traced to the exact data it came from.
#pragma once

#include <string>
#include <string_view>

namespace identune::workflow {

std::string Sha256Hex(std::string_view data);

}  // namespace identune::workflow
