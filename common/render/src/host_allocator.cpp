#include "mhg/render/host_allocator.h"

#include <cstdlib>  // defines __GLIBC__ where the C library is glibc
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace mhg::render {

void retainLargeAllocations() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest dynamic threshold
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace mhg::render
