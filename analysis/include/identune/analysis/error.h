// The exceptions every identune library throws.
//
// Invalid input or misuse throws; a numerical outcome (no convergence, an infeasible
// constraint) is a status in a result, never an exception. Messages name the offending
// value and the rule it breaks, prefixed by where it came from when that is known:
//   "data.csv:418: column 'y': 'nan' is not a finite number"
//   "denominator leading coefficient is 0"
// The CLI maps both exceptions to exit code 2 (invalid input or data).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace identune {

/// A value, file content or option that breaks a documented rule.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file that cannot be opened, read or written (the operating system said no).
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The one form of "validate, then refuse": throws InvalidInput with `checked.IsValid`'s
/// reason, prefixed by `where` ("data.csv: ...") when it is given. `T` has
/// `bool IsValid(std::string* why) const`.
template <typename T>
void ThrowIfInvalid(const T& checked, std::string_view where = {}) {
  std::string why;
  if (checked.IsValid(&why)) return;
  if (where.empty()) throw InvalidInput(why);
  throw InvalidInput(std::string(where) + ": " + why);
}

}  // namespace identune
