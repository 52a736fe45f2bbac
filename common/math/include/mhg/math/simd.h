#pragma once
// Which instruction set the CPU kernels run on: AVX2 + FMA where the CPU has them, unless
// MHG_SIMD=portable asks for the 16-byte kernels every x86-64 and ARM CPU runs. Used by
// the rasterizer's compositing, the fused deformation network and the served node networks.
//
// A kernel file is compiled once per instruction set by simd_instances.inc: define
// MHG_SIMD_KERNELS as the file's name, then include it; the file is compiled into namespace
// `portable` (kVectorBytes 16, MHG_SIMD_TARGET empty) and, on x86-64 with GCC or Clang, into
// namespace `avx2` (kVectorBytes 32, MHG_SIMD_TARGET the avx2,fma target attribute), with
// MHG_AVX2_KERNELS defined. Every function stays in its own copy, so the baseline build never
// runs an AVX2 instruction.

namespace mhg {

// Reads MHG_SIMD at every call, so a test can compare both paths in one process.
bool wideSimd();

}  // namespace mhg
