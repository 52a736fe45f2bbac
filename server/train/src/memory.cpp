#include "mhg/train/memory.h"

#include <malloc.h>

namespace mhg::train {

void retainFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest: bigger blocks are mapped anyway
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace mhg::train
