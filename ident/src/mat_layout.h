// The checks the .mat reader makes before matio sees a file (mat_reader.cpp).
//
// matio trusts the sizes a file states: a corrupt dimension or name length makes it
// allocate gigabytes, and a cell that claims 10^10 elements makes it allocate a pointer
// for each. So the file's structure is walked first, reading only the tags (type and byte
// count) of the data elements, never the numbers: the 128-byte header must name version 5
// (0x0100) or 7.3 (0x0200, then the HDF5 signature at byte 512); in a v5/v7 file every
// top-level element must be a matrix (miMATRIX) or a compressed one (miCOMPRESSED,
// inflated with zlib on the fly and discarded), elements must tile the file exactly, and
// inside a matrix every sub-element must fit in its parent, the dimensions must be
// miINT32 with at least two whose product does not overflow, numbers and text must have
// at least a byte per element, a cell or function handle must hold one matrix per element
// and a struct or object one per element and field, nested at most kMaxNesting deep.
// v7.3 files are left to HDF5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace identune::ident {

/// The bytes of the file being read, from disk or from memory.
class Bytes {
 public:
  virtual ~Bytes() = default;
  virtual std::uintmax_t size() const = 0;
  /// Reads up to `count` bytes at `offset` into `out`; returns how many were read (fewer
  /// at the end). @throws identune::FileError on a read error.
  virtual std::size_t ReadAt(std::uintmax_t offset, char* out, std::size_t count) = 0;
};

class MemoryBytes final : public Bytes {
 public:
  explicit MemoryBytes(std::string_view content) : content_(content) {}
  std::uintmax_t size() const override { return content_.size(); }
  std::size_t ReadAt(std::uintmax_t offset, char* out, std::size_t count) override;

 private:
  std::string_view content_;
};

class FileBytes final : public Bytes {
 public:
  /// @throws identune::FileError when the path is a directory or cannot be opened.
  explicit FileBytes(const std::filesystem::path& path);
  std::uintmax_t size() const override { return size_; }
  std::size_t ReadAt(std::uintmax_t offset, char* out, std::size_t count) override;

 private:
  std::string source_;
  std::ifstream in_;
  std::uintmax_t size_ = 0;
};

/// Matrices nested deeper than this (cells in cells, structs in structs) are refused.
inline constexpr int kMaxNesting = 32;

/// What the checks learnt.
struct MatLayout {
  bool v73 = false;
  /// v5/v7: the number of top-level data elements, one per variable.
  std::size_t elements = 0;
  std::uintmax_t bytes = 0;
};

/// Checks the header and, for v5/v7, the structure described above.
/// @throws identune::InvalidInput "<source>: <what is wrong>" when a rule is broken.
MatLayout CheckMatLayout(Bytes& bytes, std::string_view source);

}  // namespace identune::ident
