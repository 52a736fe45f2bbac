#pragma once
// The process's heap tuned for a CPU Vulkan device. Mesa's llvmpipe allocates its per-draw
// data anew every frame on its threads and frees it after; with glibc's default thresholds
// the freed top of each thread's heap is handed back to the system and its pages fault in
// again the next frame, which made lavapipe's graphics raster 1.5-2.7x slower than with the
// heap keeping them (30K Gaussians at 720p: 62-75 against 35-42 ms; mhg-xr's eyes 190-220
// against 75-82 ms), and made it depend on what the process had freed before (glibc raises
// its thresholds once a large mapped block is freed). Process-wide, so applications call it, once, at
// start: blocks up to 32 MiB come from the heap, which keeps up to 256 MiB free before
// trimming. Does nothing where the C library is not glibc.
namespace mhg::render {

void retainLargeAllocations();

}  // namespace mhg::render
