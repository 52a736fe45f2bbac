#pragma once
// IEEE binary16 ("half") conversions in plain C++, for compilers and CPUs without a _Float16
// type or F16C (halfValues uses F16C where the CPU has it). The served node networks store
// their weights in it (mhg::WeightPrecision); the renderer reads its RGBA16F images back with it.
#include <cstddef>
#include <cstdint>

namespace mhg {

// The binary16 bits nearest to `f` (ties to even, as IEEE and F16C round); beyond 65504 it
// rounds to infinity, NaN stays NaN.
uint16_t halfBits(float f);

// The float of a finite binary16 (exact: every half is a float).
float halfValue(uint16_t h);

// halfValue of each of n halves into out, eight at a time by F16C where wideSimd() (which also
// widens infinities and NaNs; a GPU image read back may hold them).
void halfValues(const uint16_t* in, size_t n, float* out);

}  // namespace mhg
