// Writes the seed corpus of the .mat fuzz target (fuzz/corpus/mat) with matio:
//   identune_mat_seeds DIR
// Small files of a few hundred bytes: v5 vectors (row and column) with time, a compressed
// v5 file with integer classes and a Ts scalar, and a v5 matrix read as columns. No v7.3
// file: the target does not fuzz HDF5 (see mat_fuzz.cpp).
#include <matio.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

struct Array {
  const char* name;
  matio_classes class_type;
  matio_types data_type;
  std::vector<std::size_t> dims;
  const void* data;
  int flags;
};

bool Write(const std::filesystem::path& path, mat_ft version, const std::vector<Array>& arrays,
           matio_compression compression) {
  mat_t* mat = Mat_CreateVer(path.c_str(), "identune fuzz seed", version);
  if (mat == nullptr) return false;
  bool ok = true;
  for (const Array& a : arrays) {
    std::vector<std::size_t> dims = a.dims;
    matvar_t* var = Mat_VarCreate(a.name, a.class_type, a.data_type, static_cast<int>(dims.size()),
                                  dims.data(), const_cast<void*>(a.data), a.flags);
    ok = ok && var != nullptr && Mat_VarWrite(mat, var, compression) == 0;
    Mat_VarFree(var);
  }
  Mat_Close(mat);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: identune_mat_seeds DIR\n");
    return 1;
  }
  const std::filesystem::path dir = argv[1];
  constexpr std::size_t n = 12;
  std::vector<double> time(n), u(n), y(n), log(3 * n);
  std::vector<std::int16_t> counts(n);
  std::vector<std::uint8_t> on(n);
  for (std::size_t k = 0; k < n; ++k) {
    time[k] = 0.01 * static_cast<double>(k);
    u[k] = static_cast<double>(k % 3);
    y[k] = 0.5 * static_cast<double>(k);
    counts[k] = static_cast<std::int16_t>(100 * k - 300);
    on[k] = static_cast<std::uint8_t>(k % 2);
    log[k] = time[k];
    log[n + k] = u[k];
    log[2 * n + k] = y[k];
  }
  const double Ts = 0.01;
  bool ok = Write(dir / "vectors.mat", MAT_FT_MAT5,
                  {{"time", MAT_C_DOUBLE, MAT_T_DOUBLE, {n, 1}, time.data(), 0},
                   {"u", MAT_C_DOUBLE, MAT_T_DOUBLE, {1, n}, u.data(), 0},
                   {"y", MAT_C_DOUBLE, MAT_T_DOUBLE, {n, 1}, y.data(), 0}},
                  MAT_COMPRESSION_NONE);
  ok = Write(dir / "integers_Ts.mat", MAT_FT_MAT5,
             {{"u", MAT_C_INT16, MAT_T_INT16, {n, 1}, counts.data(), 0},
              {"y", MAT_C_UINT8, MAT_T_UINT8, {n, 1}, on.data(), MAT_F_LOGICAL},
              {"Ts", MAT_C_DOUBLE, MAT_T_DOUBLE, {1, 1}, &Ts, 0}},
             MAT_COMPRESSION_ZLIB) &&
       ok;
  ok = Write(dir / "matrix.mat", MAT_FT_MAT5,
             {{"log", MAT_C_DOUBLE, MAT_T_DOUBLE, {n, 3}, log.data(), 0}}, MAT_COMPRESSION_NONE) &&
       ok;
  return ok ? 0 : 1;
}
