#include "identune/workflow/manifest_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <optional>

#include "identune/analysis/error.h"

namespace identune::workflow {
namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
constexpr std::size_t kMaxIdLength = 100;

// A physical line of the text without its line end, and its 1-based number.
struct Line {
  std::string_view text;
  int number = 0;
};

std::vector<Line> Lines(std::string_view text) {
  if (text.starts_with(kUtf8Bom)) text.remove_prefix(kUtf8Bom.size());
  std::vector<Line> lines;
  int number = 0;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    ++number;
    if (line.ends_with('\r')) line.remove_suffix(1);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
    lines.push_back({line, number});
  }
  return lines;
}

std::string_view Trim(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// The fields of one record (RFC 4180; a record is one line: a quoted field does not span
// lines). Unquoted fields are trimmed of spaces and tabs.
std::vector<std::string> Fields(const Line& line, std::string_view source) {
  std::vector<std::string> fields;
  const std::string_view s = line.text;
  std::size_t at = 0;
  for (;;) {
    while (at < s.size() && (s[at] == ' ' || s[at] == '\t')) ++at;
    std::string field;
    if (at < s.size() && s[at] == '"') {
      const std::size_t opened = at++;
      for (;;) {
        if (at >= s.size()) {
          throw InvalidInput(fmt::format(
              "{}:{}: the quoted field starting at character {} is not closed on its line", source,
              line.number, opened + 1));
        }
        if (s[at] == '"') {
          if (at + 1 < s.size() && s[at + 1] == '"') {
            field += '"';
            at += 2;
            continue;
          }
          ++at;
          break;
        }
        field += s[at++];
      }
      while (at < s.size() && (s[at] == ' ' || s[at] == '\t')) ++at;
      if (at < s.size() && s[at] != ',') {
        throw InvalidInput(fmt::format("{}:{}: '{}' after the closing quote at character {}",
                                       source, line.number, s[at], at));
      }
    } else {
      const std::size_t end = std::min(s.find(',', at), s.size());
      field = Trim(s.substr(at, end - at));
      if (field.find('"') != std::string::npos) {
        throw InvalidInput(
            fmt::format("{}:{}: a quote inside the unquoted field '{}' (quote the whole field and "
                        "double the quote)",
                        source, line.number, field));
      }
      at = end;
    }
    fields.push_back(std::move(field));
    if (at >= s.size()) return fields;
    ++at;  // the comma
  }
}

}  // namespace

bool IsSafeId(std::string_view id, std::string* why) {
  const auto fail = [why](std::string text) {
    if (why != nullptr) *why = std::move(text);
    return false;
  };
  if (id.empty()) return fail("empty");
  const bool safe = std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
  if (!safe || id.front() == '.' || id.size() > kMaxIdLength) {
    return fail(
        fmt::format("'{}' is not a safe folder name (1 to {} letters, digits, '.', '_' or '-', not "
                    "starting with '.')",
                    id, kMaxIdLength));
  }
  if (id == "summary.csv" || id == "summary.jsonl") {
    return fail(fmt::format("'{}' is the name of the batch's summary file", id));
  }
  return true;
}

std::vector<ManifestRow> ParseManifest(std::string_view text, std::string_view source,
                                       const std::vector<std::string>& option_columns) {
  const std::vector<Line> lines = Lines(text);
  if (lines.empty()) throw InvalidInput(fmt::format("{}: empty (no header row)", source));
  const std::vector<std::string> header = Fields(lines.front(), source);
  const int header_line = lines.front().number;
  std::optional<std::size_t> id_at, file_at;
  std::map<std::string, std::size_t> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    if (!seen.emplace(name, c).second) {
      throw InvalidInput(
          fmt::format("{}:{}: column '{}' appears twice", source, header_line, name));
    }
    if (name == "id") {
      id_at = c;
    } else if (name == "file") {
      file_at = c;
    } else if (std::find(option_columns.begin(), option_columns.end(), name) ==
               option_columns.end()) {
      std::string known;
      for (const std::string& o : option_columns) known += ", " + o;
      throw InvalidInput(fmt::format(
          "{}:{}: unknown column '{}' (the columns are id, file and batch's options without "
          "their dashes: {})",
          source, header_line, name, known.substr(2)));
    }
  }
  for (const auto& [at, name] : {std::pair{&id_at, "id"}, std::pair{&file_at, "file"}}) {
    if (!*at) {
      throw InvalidInput(fmt::format("{}:{}: no column '{}' (the header must name id and file)",
                                     source, header_line, name));
    }
  }
  std::vector<ManifestRow> rows;
  std::map<std::string, int> ids;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const Line& line = lines[r];
    std::vector<std::string> fields = Fields(line, source);
    if (fields.size() != header.size()) {
      throw InvalidInput(fmt::format("{}:{}: {} fields, the header has {}", source, line.number,
                                     fields.size(), header.size()));
    }
    ManifestRow row;
    row.line = line.number;
    row.id = std::move(fields[*id_at]);
    row.file = std::move(fields[*file_at]);
    std::string why;
    if (!IsSafeId(row.id, &why)) {
      throw InvalidInput(fmt::format("{}:{}: column 'id': {}", source, line.number, why));
    }
    if (const auto [first, added] = ids.emplace(row.id, line.number); !added) {
      throw InvalidInput(fmt::format("{}:{}: column 'id': duplicate id '{}' (also on line {})",
                                     source, line.number, row.id, first->second));
    }
    if (row.file.empty()) {
      throw InvalidInput(fmt::format("{}:{}: column 'file': empty", source, line.number));
    }
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (c == *id_at || c == *file_at || fields[c].empty()) continue;
      row.options.push_back({header[c], std::move(fields[c])});
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    throw InvalidInput(fmt::format("{}: no recordings (only a header row)", source));
  }
  return rows;
}

}  // namespace identune::workflow
