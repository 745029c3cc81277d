// The manifest of `identune batch`: a CSV (RFC 4180: comma-separated, fields with commas,
// quotes or leading spaces in double quotes, "" for a quote) with a header row naming its
// columns, one recording per row:
//   id,file,structures,ms
//   drive-01,drive-01.csv,,
//   drive-02,recordings/drive-02.csv,"P1D,P2D",1.6
// `id` names the recording's output folder; `file` is its recording (relative paths are
// relative to the manifest's folder). Every other column is one of batch's options without
// its dashes, and a non-empty cell overrides that option for its row. Blank lines, lines
// starting with '#', a UTF-8 BOM and CRLF line ends are accepted. Every error names the
// manifest, the line and the column.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace identune::workflow {

struct ManifestCell {
  std::string column;  ///< an option's long name without dashes ("ms", "data-Ts")
  std::string value;   ///< as written, never empty
};

struct ManifestRow {
  int line = 0;  ///< 1-based line of the manifest
  std::string id;
  std::string file;                   ///< as written
  std::vector<ManifestCell> options;  ///< the row's non-empty override cells, in column order
};

/// Whether `id` may name a folder of the output: 1 to 100 letters, digits, '.', '_' or
/// '-', not starting with '.', and not the name of a batch file (summary.csv,
/// summary.jsonl). Otherwise false with the rule in `why`.
bool IsSafeId(std::string_view id, std::string* why);

/// The rows of a manifest's text. `option_columns`: the accepted columns besides id and
/// file. @throws InvalidInput "<source>:<line>: column '<name>': <rule>" (an empty, unsafe
/// or duplicate id, an empty file), "<source>:<line>: unknown column '<name>' ...", a field
/// count that differs from the header's, a malformed quote, or no rows at all.
std::vector<ManifestRow> ParseManifest(std::string_view text, std::string_view source,
                                       const std::vector<std::string>& option_columns);

}  // namespace identune::workflow
