#pragma once
// Process-wide set-up for training loops.

namespace mhg::train {

// Keeps freed memory in the process instead of handing it back to the kernel. A training
// iteration frees and allocates the same large buffers (images, gradients, per-splat state)
// every time; glibc would unmap or trim them, and the page faults of mapping them again cost
// about 15% of an iteration at 100x100. Idempotent.
void retainFreedMemory();
// LibTorch's intra-op threads: `threads`, or every core for 0.
void useThreads(int threads);

}  // namespace mhg::train
