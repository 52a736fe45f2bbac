#pragma once
// Which instruction set the CPU kernels run on: AVX2 + FMA + F16C where the CPU has them
// (AVX-512 for the kernels that ask for it), unless MHG_SIMD caps it: `portable` asks for the
// 16-byte kernels every x86-64 and ARM CPU runs, `avx2` for no AVX-512. Used by the
// rasterizer's compositing, the fused deformation network and the served node networks.
//
// A kernel file is compiled once per instruction set by simd_instances.inc: define
// MHG_SIMD_KERNELS as the file's name, then include it; the file is compiled into namespace
// `portable` (kVectorBytes 16, MHG_SIMD_TARGET empty, MHG_SIMD_LEVEL 0) and, on x86-64 with
// GCC or Clang, into namespace `avx2` (kVectorBytes 32, the avx2,fma,f16c target attribute,
// MHG_SIMD_LEVEL 1) with MHG_AVX2_KERNELS defined; with MHG_SIMD_WITH_AVX512 defined also
// into `avx512` (kVectorBytes 64, avx512f,fma,f16c, MHG_SIMD_LEVEL 2) with MHG_AVX512_KERNELS
// defined. MHG_SIMD_LEVEL is for the odd operation (a half-float load) that needs an
// intrinsic. Every function stays in its own copy, so the baseline build never runs an AVX2
// instruction.

namespace mhg {

enum class SimdLevel { Portable, Avx2, Avx512 };

// The widest the CPU runs, capped by MHG_SIMD. Reads MHG_SIMD at every call, so a test can
// compare the paths in one process.
SimdLevel simdLevel();
// simdLevel() is at least Avx2.
bool wideSimd();

}  // namespace mhg
