#include "mhg/train/memory.h"

#include <malloc.h>
#include <torch/torch.h>

#include <algorithm>
#include <thread>

namespace mhg::train {

void retainFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest: bigger blocks are mapped anyway
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

void useThreads(int threads) {
  torch::set_num_threads(threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

}  // namespace mhg::train
