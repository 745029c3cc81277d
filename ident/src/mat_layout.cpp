#include "mat_layout.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <limits>
#include <system_error>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::ident {

std::size_t MemoryBytes::ReadAt(std::uintmax_t offset, char* out, std::size_t count) {
  if (offset >= content_.size()) return 0;
  const std::size_t n = std::min<std::uintmax_t>(count, content_.size() - offset);
  std::memcpy(out, content_.data() + offset, n);
  return n;
}

FileBytes::FileBytes(const std::filesystem::path& path) : source_(path.string()) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw FileError(fmt::format("{}: cannot read: it is a directory", source_));
  }
  in_.open(path, std::ios::in | std::ios::binary);
  if (!in_) {
    throw FileError(fmt::format("{}: cannot open for reading: {}", source_,
                                std::generic_category().message(errno)));
  }
  in_.seekg(0, std::ios::end);
  const std::streamoff end = in_.tellg();
  if (end < 0) throw FileError(fmt::format("{}: cannot find the file's size", source_));
  size_ = static_cast<std::uintmax_t>(end);
}

std::size_t FileBytes::ReadAt(std::uintmax_t offset, char* out, std::size_t count) {
  if (offset >= size_) return 0;
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset));
  in_.read(out, static_cast<std::streamsize>(count));
  if (in_.bad()) throw FileError(fmt::format("{}: read error", source_));
  return static_cast<std::size_t>(in_.gcount());
}

namespace {

// The 128-byte MAT header and, for v7.3, the HDF5 signature after MATLAB's 512-byte
// user block.
constexpr std::size_t kHeaderBytes = 128;
constexpr std::uintmax_t kHdf5Offset = 512;
constexpr std::string_view kHdf5Signature = "\x89HDF\r\n\x1A\n";

// v5 data types (the MAT-File Format, table 1-1) and array classes (table 1-3).
constexpr std::uint32_t kMiInt8 = 1;
constexpr std::uint32_t kMiInt32 = 5;
constexpr std::uint32_t kMiUint32 = 6;
constexpr std::uint32_t kMiMatrix = 14;
constexpr std::uint32_t kMiCompressed = 15;
constexpr std::uint32_t kCellClass = 1;
constexpr std::uint32_t kStructClass = 2;
constexpr std::uint32_t kObjectClass = 3;
constexpr std::uint32_t kCharClass = 4;
constexpr std::uint32_t kFirstNumericClass = 6;  // double, then single, int8, ... uint64
constexpr std::uint32_t kLastNumericClass = 15;
constexpr std::uint32_t kFunctionClass = 16;

// zlib inflates at most about 1032 times: a compressed variable that claims more is
// corrupt.
constexpr std::uintmax_t kMaxExpansion = 1100;

constexpr std::size_t kTagBytes = 8;

// A 32-bit word of the file in its byte order.
std::uint32_t Word(const char* p, bool big_endian) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint32_t>(static_cast<unsigned char>(p[i]));
    v |= big_endian ? b << (8 * (3 - i)) : b << (8 * i);
  }
  return v;
}

// A forward-only source of bytes: a range of the file, or what a compressed range
// inflates to.
class Stream {
 public:
  virtual ~Stream() = default;
  /// Exactly `n` bytes into `out`; false when the data end first (or are corrupt).
  virtual bool Read(char* out, std::size_t n) = 0;
  /// Passes over `n` bytes; false when the data end first (or are corrupt).
  virtual bool Skip(std::uintmax_t n) = 0;
};

class RangeStream final : public Stream {
 public:
  RangeStream(Bytes& bytes, std::uintmax_t offset, std::uintmax_t length)
      : bytes_(bytes), position_(offset), end_(offset + length) {}
  bool Read(char* out, std::size_t n) override {
    if (n > end_ - position_ || bytes_.ReadAt(position_, out, n) != n) return false;
    position_ += n;
    return true;
  }
  bool Skip(std::uintmax_t n) override {
    if (n > end_ - position_) return false;
    position_ += n;
    return true;
  }

 private:
  Bytes& bytes_;
  std::uintmax_t position_;
  std::uintmax_t end_;
};

class InflateStream final : public Stream {
 public:
  InflateStream(Bytes& bytes, std::uintmax_t offset, std::uintmax_t length)
      : bytes_(bytes), position_(offset), end_(offset + length) {
    ok_ = inflateInit(&z_) == Z_OK;
  }
  InflateStream(const InflateStream&) = delete;
  InflateStream& operator=(const InflateStream&) = delete;
  ~InflateStream() override { inflateEnd(&z_); }

  bool Read(char* out, std::size_t n) override {
    while (n > 0) {
      const std::size_t piece = std::min<std::size_t>(n, kChunk);
      if (!Produce(out, piece)) return false;
      out += piece;
      n -= piece;
    }
    return true;
  }
  bool Skip(std::uintmax_t n) override {
    while (n > 0) {
      const auto piece = static_cast<std::size_t>(std::min<std::uintmax_t>(n, kChunk));
      if (!Produce(scratch_.data(), piece)) return false;
      n -= piece;
    }
    return true;
  }

 private:
  static constexpr std::size_t kChunk = 1 << 16;

  // Inflates exactly `n` <= kChunk bytes into `out`.
  bool Produce(char* out, std::size_t n) {
    if (!ok_) return false;
    z_.next_out = reinterpret_cast<Bytef*>(out);
    z_.avail_out = static_cast<uInt>(n);
    while (z_.avail_out > 0) {
      if (z_.avail_in == 0) {
        const auto want =
            static_cast<std::size_t>(std::min<std::uintmax_t>(kChunk, end_ - position_));
        if (want == 0) return ok_ = false;
        if (bytes_.ReadAt(position_, input_.data(), want) != want) return ok_ = false;
        position_ += want;
        z_.next_in = reinterpret_cast<Bytef*>(input_.data());
        z_.avail_in = static_cast<uInt>(want);
      }
      const int result = inflate(&z_, Z_NO_FLUSH);
      if (result == Z_STREAM_END && z_.avail_out > 0) return ok_ = false;
      if (result != Z_OK && result != Z_STREAM_END) return ok_ = false;
    }
    return true;
  }

  Bytes& bytes_;
  std::uintmax_t position_;
  std::uintmax_t end_;
  z_stream z_{};
  bool ok_ = false;
  std::array<char, kChunk> input_{};
  std::array<char, kChunk> scratch_{};
};

// One sub-element's tag.
struct Tag {
  std::uint32_t type = 0;
  std::uint32_t bytes = 0;
  bool small = false;          // the small format: up to 4 bytes of data inside the tag
  std::array<char, 4> data{};  // the small format's data
};

// Walks one variable's matrix element, refusing what would mislead matio.
class MatrixWalker {
 public:
  MatrixWalker(Stream& in, bool big_endian, std::string_view source, std::size_t variable)
      : in_(in), big_endian_(big_endian), source_(source), variable_(variable) {}

  // The content of a matrix element of `length` bytes (its tag already read).
  void Matrix(std::uintmax_t length, int depth) {
    if (depth > kMaxNesting) Fail(fmt::format("matrices nested more than {} deep", kMaxNesting));
    std::uintmax_t left = length;
    if (left == 0) return;  // an empty matrix, as MATLAB writes an empty cell's elements
    const Tag flags_tag = ReadTag(&left);
    if (flags_tag.type != kMiUint32 || flags_tag.bytes != 8) Fail("its array flags are missing");
    std::array<char, 8> flags{};
    ReadBody(flags_tag, flags.data(), &left);
    const std::uint32_t array_class = Word(flags.data()) & 0xFFU;

    const Tag dims_tag = ReadTag(&left);
    if (dims_tag.type != kMiInt32 || dims_tag.bytes % 4 != 0 || dims_tag.bytes < 8) {
      Fail("its dimensions are missing");
    }
    std::vector<char> dims(dims_tag.bytes);
    ReadBody(dims_tag, dims.data(), &left);
    std::uintmax_t elements = 1;
    for (std::size_t i = 0; i < dims.size(); i += 4) {
      const auto d = static_cast<std::int32_t>(Word(dims.data() + i));
      if (d < 0) Fail(fmt::format("a negative dimension {}", d));
      const auto n = static_cast<std::uintmax_t>(d);
      if (n != 0 && elements > std::numeric_limits<std::uintmax_t>::max() / n) {
        Fail("its dimensions overflow");
      }
      elements *= n;
    }

    const Tag name_tag = ReadTag(&left);
    if (name_tag.type != kMiInt8) Fail("its name is missing");
    SkipBody(name_tag, &left);

    // Numbers and text take at least a byte per element (MATLAB may store doubles as
    // uint8, never in less).
    const bool dense = array_class == kCharClass ||
                       (array_class >= kFirstNumericClass && array_class <= kLastNumericClass);
    if (dense && elements > left) {
      Fail(fmt::format("it claims {} elements in {} bytes", elements, left));
    }
    // matio reads a matrix per element of a cell or a function handle.
    std::uintmax_t children = 0;
    if (array_class == kCellClass || array_class == kFunctionClass) children = elements;
    if (array_class == kObjectClass) {
      const Tag class_tag = ReadTag(&left);
      if (class_tag.type != kMiInt8) Fail("its class name is missing");
      SkipBody(class_tag, &left);
    }
    if (array_class == kStructClass || array_class == kObjectClass) {
      const Tag length_tag = ReadTag(&left);
      if (length_tag.type != kMiInt32 || length_tag.bytes != 4) {
        Fail("its field name length is missing");
      }
      std::array<char, 4> value{};
      ReadBody(length_tag, value.data(), &left);
      const std::uint32_t name_length = Word(value.data());
      const Tag names_tag = ReadTag(&left);
      if (names_tag.type != kMiInt8) Fail("its field names are missing");
      if (names_tag.bytes > 0 && (name_length == 0 || names_tag.bytes % name_length != 0)) {
        Fail("its field names do not match their length");
      }
      SkipBody(names_tag, &left);
      const std::uintmax_t fields = name_length == 0 ? 0 : names_tag.bytes / name_length;
      if (fields != 0 && elements > std::numeric_limits<std::uintmax_t>::max() / fields) {
        Fail("its dimensions overflow");
      }
      children = elements * fields;
    }
    // Each child takes at least a tag: a count the element cannot hold is a lie.
    if (children > left / kTagBytes) {
      Fail(fmt::format("it claims {} elements in {} bytes", children, left));
    }
    for (std::uintmax_t i = 0; i < children; ++i) {
      const Tag child = ReadTag(&left);
      if (child.type != kMiMatrix) Fail("an element of a cell or struct is not a matrix");
      Child(child, &left, depth);
    }
    // The data (real and imaginary parts, sparse indices, ...) and any nested matrices.
    while (left > 0) {
      const Tag tag = ReadTag(&left);
      if (tag.type == kMiMatrix) {
        Child(tag, &left, depth);
      } else {
        SkipBody(tag, &left);
      }
    }
  }

 private:
  std::uint32_t Word(const char* p) const { return identune::ident::Word(p, big_endian_); }

  [[noreturn]] void Fail(std::string_view what) const {
    throw InvalidInput(fmt::format("{}: corrupt: variable {}: {}", source_, variable_, what));
  }

  // The padded size of a body of `bytes` bytes inside a matrix, cut to what is left (the
  // last sub-element's padding may be missing).
  static std::uintmax_t Padded(std::uint32_t bytes, std::uintmax_t left) {
    const std::uintmax_t padded = (static_cast<std::uintmax_t>(bytes) + 7U) / 8U * 8U;
    return std::min(padded, left);
  }

  Tag ReadTag(std::uintmax_t* left) {
    if (*left < kTagBytes) Fail("a sub-element runs past the end of its matrix");
    std::array<char, kTagBytes> raw{};
    if (!in_.Read(raw.data(), raw.size())) Fail("its data end early (truncated or corrupt)");
    *left -= kTagBytes;
    Tag tag;
    const std::uint32_t first = Word(raw.data());
    if ((first >> 16U) != 0) {
      tag.small = true;
      tag.type = first & 0xFFFFU;
      tag.bytes = first >> 16U;
      if (tag.bytes > 4) Fail("a small sub-element claims more than 4 bytes");
      std::memcpy(tag.data.data(), raw.data() + 4, 4);
      return tag;
    }
    tag.type = first;
    tag.bytes = Word(raw.data() + 4);
    if (tag.bytes > *left) {
      Fail(fmt::format("a sub-element claims {} bytes, {} are left in its matrix", tag.bytes,
                       *left));
    }
    return tag;
  }

  void ReadBody(const Tag& tag, char* out, std::uintmax_t* left) {
    if (tag.small) {
      std::memcpy(out, tag.data.data(), std::min<std::size_t>(tag.bytes, tag.data.size()));
      return;
    }
    if (!in_.Read(out, tag.bytes)) Fail("its data end early (truncated or corrupt)");
    const std::uintmax_t consumed = Padded(tag.bytes, *left);
    if (!in_.Skip(consumed - tag.bytes)) Fail("its data end early (truncated or corrupt)");
    *left -= consumed;
  }

  void SkipBody(const Tag& tag, std::uintmax_t* left) {
    if (tag.small) return;
    const std::uintmax_t consumed = Padded(tag.bytes, *left);
    if (!in_.Skip(consumed)) Fail("its data end early (truncated or corrupt)");
    *left -= consumed;
  }

  void Child(const Tag& tag, std::uintmax_t* left, int depth) {
    if (tag.small) Fail("a nested matrix in the small format");
    Matrix(tag.bytes, depth + 1);
    const std::uintmax_t consumed = Padded(tag.bytes, *left);
    if (!in_.Skip(consumed - tag.bytes)) Fail("its data end early (truncated or corrupt)");
    *left -= consumed;
  }

  Stream& in_;
  bool big_endian_;
  std::string_view source_;
  std::size_t variable_;
};

}  // namespace

MatLayout CheckMatLayout(Bytes& bytes, std::string_view source) {
  MatLayout layout;
  layout.bytes = bytes.size();
  std::array<char, kHeaderBytes> head{};
  const std::size_t got = bytes.ReadAt(0, head.data(), head.size());
  if (got < kHeaderBytes) {
    throw InvalidInput(
        fmt::format("{}: not a MAT file: {} bytes, shorter than the {}-byte MAT header", source,
                    got, kHeaderBytes));
  }
  const auto byte = [&](std::size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(head[i]));
  };
  // MATLAB writes 'M' 'I' as a 16-bit number in its own byte order.
  bool big_endian = false;
  if (head[126] == 'M' && head[127] == 'I') {
    big_endian = true;
  } else if (head[126] != 'I' || head[127] != 'M') {
    throw InvalidInput(
        fmt::format("{}: not a MAT file of version 5, 7 or 7.3 (no MAT header; version 4 files "
                    "are not read: save with -v7)",
                    source));
  }
  const std::uint32_t version =
      big_endian ? (byte(124) << 8U) | byte(125) : byte(124) | (byte(125) << 8U);
  if (version == 0x0200) {
    std::array<char, kHdf5Signature.size()> signature{};
    if (bytes.ReadAt(kHdf5Offset, signature.data(), signature.size()) != signature.size() ||
        std::string_view(signature.data(), signature.size()) != kHdf5Signature) {
      throw InvalidInput(fmt::format(
          "{}: a MAT 7.3 header without its HDF5 data: the file is truncated or corrupt", source));
    }
    layout.v73 = true;
    return layout;
  }
  if (version != 0x0100) {
    throw InvalidInput(
        fmt::format("{}: unknown MAT file version 0x{:04x} in the header", source, version));
  }

  std::uintmax_t offset = kHeaderBytes;
  while (offset < layout.bytes) {
    std::array<char, kTagBytes> raw{};
    if (bytes.ReadAt(offset, raw.data(), raw.size()) != raw.size()) {
      throw InvalidInput(
          fmt::format("{}: truncated or corrupt: {} stray bytes at the end, after variable {}",
                      source, layout.bytes - offset, layout.elements));
    }
    const std::uint32_t type = Word(raw.data(), big_endian);
    const std::uint32_t length = Word(raw.data() + 4, big_endian);
    if (type != kMiMatrix && type != kMiCompressed) {
      throw InvalidInput(
          fmt::format("{}: corrupt: the data element at byte {} has type {}, not a variable",
                      source, offset, type));
    }
    if (length > layout.bytes - offset - kTagBytes) {
      throw InvalidInput(fmt::format(
          "{}: truncated: variable {} at byte {} claims {} bytes, but only {} follow", source,
          layout.elements + 1, offset, length, layout.bytes - offset - kTagBytes));
    }
    ++layout.elements;
    if (type == kMiMatrix) {
      RangeStream in(bytes, offset + kTagBytes, length);
      MatrixWalker(in, big_endian, source, layout.elements).Matrix(length, 0);
    } else {
      InflateStream in(bytes, offset + kTagBytes, length);
      std::array<char, kTagBytes> inner{};
      if (!in.Read(inner.data(), inner.size())) {
        throw InvalidInput(
            fmt::format("{}: corrupt: variable {}: its compressed data do not inflate", source,
                        layout.elements));
      }
      const std::uint32_t inner_length = Word(inner.data() + 4, big_endian);
      if (Word(inner.data(), big_endian) != kMiMatrix ||
          inner_length / kMaxExpansion > static_cast<std::uintmax_t>(length)) {
        throw InvalidInput(
            fmt::format("{}: corrupt: variable {}: its compressed data are not a matrix", source,
                        layout.elements));
      }
      MatrixWalker(in, big_endian, source, layout.elements).Matrix(inner_length, 0);
    }
    offset += kTagBytes + length;
  }
  return layout;
}

}  // namespace identune::ident
