#include "identune/ident/recording_reader.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "identune/ident/mat_reader.h"

namespace identune::ident {

RecordingFormat RecordingFormatOf(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".mat" ? RecordingFormat::kMat : RecordingFormat::kCsv;
}

IoData ReadRecording(const std::filesystem::path& path, const CsvOptions& options) {
  if (RecordingFormatOf(path) == RecordingFormat::kMat) return ReadMat(path, options);
  return ReadCsv(path, options);
}

IoData ParseRecording(std::string_view content, const std::filesystem::path& path,
                      const CsvOptions& options) {
  if (RecordingFormatOf(path) == RecordingFormat::kMat) {
    return ParseMat(content, path.string(), options);
  }
  return ParseCsv(content, path.string(), options);
}

}  // namespace identune::ident
