// Compiles MHG_SIMD_KERNELS once per instruction set (see mhg/math/simd.h). No include guard:
// each kernel file includes it once.
#ifndef MHG_SIMD_KERNELS
#error "define MHG_SIMD_KERNELS as the kernel file to compile"
#endif

// The kernels pass vectors only between always-inlined functions: no ABI is crossed.
#pragma GCC diagnostic ignored "-Wpsabi"
namespace portable {  // 16-byte vectors: SSE2 on x86-64, NEON on ARM
constexpr size_t kVectorBytes = 16;
#define MHG_SIMD_TARGET
#define MHG_SIMD_LEVEL 0
#include MHG_SIMD_KERNELS
#undef MHG_SIMD_LEVEL
#undef MHG_SIMD_TARGET
}  // namespace portable

#if defined(__x86_64__) && defined(__GNUC__)
#define MHG_AVX2_KERNELS 1
namespace avx2 {
constexpr size_t kVectorBytes = 32;
#define MHG_SIMD_TARGET __attribute__((target("avx2,fma,f16c")))
#define MHG_SIMD_LEVEL 1
#include MHG_SIMD_KERNELS
#undef MHG_SIMD_LEVEL
#undef MHG_SIMD_TARGET
}  // namespace avx2

#ifdef MHG_SIMD_WITH_AVX512
#define MHG_AVX512_KERNELS 1
namespace avx512 {
constexpr size_t kVectorBytes = 64;
#define MHG_SIMD_TARGET __attribute__((target("avx512f,fma,f16c")))
#define MHG_SIMD_LEVEL 2
#include MHG_SIMD_KERNELS
#undef MHG_SIMD_LEVEL
#undef MHG_SIMD_TARGET
}  // namespace avx512
#endif
#endif
#undef MHG_SIMD_KERNELS
