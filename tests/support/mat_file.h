// Writing .mat files in the tests with matio itself (v5 and v7.3), so that no binary
// recording is committed: each test builds the file it reads. Also a hand-made v5 file
// holding a MATLAB object, which matio cannot write.
#pragma once

#include <matio.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace identune::testing {

/// One variable to write: its MATLAB class, size and column-major elements as raw bytes.
struct MatArray {
  std::string name;
  matio_classes class_type = MAT_C_DOUBLE;
  matio_types data_type = MAT_T_DOUBLE;
  std::vector<std::size_t> dims;
  std::vector<unsigned char> bytes;
  int flags = 0;  ///< MAT_F_LOGICAL, MAT_F_COMPLEX (bytes then hold re and im halves)
};

template <typename T>
std::vector<unsigned char> BytesOf(const std::vector<T>& values) {
  std::vector<unsigned char> bytes(values.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

/// A double array of the given size, e.g. DoubleArray("u", {n, 1}, u).
inline MatArray DoubleArray(std::string name, std::vector<std::size_t> dims,
                            const std::vector<double>& values) {
  return {std::move(name), MAT_C_DOUBLE, MAT_T_DOUBLE, std::move(dims), BytesOf(values), 0};
}

/// Writes `arrays` to `path` in the given version (MAT_FT_MAT5 or MAT_FT_MAT73), zlib
/// compressed when `compress`. Throws std::runtime_error when matio fails.
inline void WriteMatFile(const std::filesystem::path& path, mat_ft version,
                         const std::vector<MatArray>& arrays, bool compress = false) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  if (mat == nullptr) throw std::runtime_error("Mat_CreateVer failed: " + path.string());
  for (const MatArray& a : arrays) {
    std::vector<std::size_t> dims = a.dims;
    std::vector<unsigned char> bytes = a.bytes;
    mat_complex_split_t split{};
    void* data = bytes.empty() ? nullptr : bytes.data();
    if ((a.flags & MAT_F_COMPLEX) != 0) {
      split.Re = bytes.data();
      split.Im = bytes.data() + bytes.size() / 2;
      data = &split;
    }
    matvar_t* var = Mat_VarCreate(a.name.c_str(), a.class_type, a.data_type,
                                  static_cast<int>(dims.size()), dims.data(), data, a.flags);
    if (var == nullptr ||
        Mat_VarWrite(mat, var, compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE) != 0) {
      Mat_VarFree(var);
      Mat_Close(mat);
      throw std::runtime_error("Mat_VarWrite failed: " + a.name);
    }
    Mat_VarFree(var);
  }
  Mat_Close(mat);
}

/// A v5 file with one old-style MATLAB object `name` of class `class_name` (as MATLAB saves
/// an iddata), written byte by byte: matio cannot write objects.
inline void WriteMatObjectFile(const std::filesystem::path& path, const std::string& name,
                               const std::string& class_name) {
  std::vector<unsigned char> out;
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
  };
  auto text = [&](const std::string& s) {  // miINT8 element, padded to 8 bytes
    u32(1);
    u32(static_cast<std::uint32_t>(s.size()));
    out.insert(out.end(), s.begin(), s.end());
    while (out.size() % 8 != 0) out.push_back(0);
  };
  std::string header = "MATLAB 5.0 MAT-file, written by identune's tests";
  header.resize(116, ' ');
  out.insert(out.end(), header.begin(), header.end());
  out.resize(124, 0);  // subsystem data offset: none
  out.push_back(0x00);
  out.push_back(0x01);  // version 0x0100
  out.push_back('I');
  out.push_back('M');
  u32(14);  // miMATRIX
  const std::size_t size_at = out.size();
  u32(0);  // its size, set below
  u32(6);  // array flags: miUINT32, 8 bytes, class mxOBJECT_CLASS (3)
  u32(8);
  u32(3);
  u32(0);
  u32(5);  // dimensions: miINT32, 1x1
  u32(8);
  u32(1);
  u32(1);
  text(name);
  text(class_name);
  u32(0x00040005);  // field name length 32, small element
  u32(32);
  text("");  // no fields
  const auto size = static_cast<std::uint32_t>(out.size() - size_at - 4);
  for (int i = 0; i < 4; ++i) out[size_at + i] = static_cast<unsigned char>(size >> (8 * i));
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
}

}  // namespace identune::testing
