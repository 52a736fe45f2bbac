#pragma once
// A parallel for on short-lived threads: the CPU reference rasterizer's and trainer's passes,
// the renderer's readback.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace mhg {

// `requested` threads, or (0 or less) one per hardware thread.
inline int threadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Calls fn(i, worker) for i in [0, n) on `threads` threads, handing out indices in chunks;
// worker in [0, threads) lets callers keep per-worker accumulation buffers.
template <class Fn>
void parallelForWorker(size_t n, int threads, size_t chunk, Fn fn) {
  std::atomic<size_t> next{0};
  auto worker = [&](int w) {
    for (size_t begin; (begin = next.fetch_add(chunk)) < n;)
      for (size_t i = begin, end = std::min(n, begin + chunk); i < end; ++i) fn(i, w);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (std::thread& t : pool) t.join();
}

// Calls fn(i) for i in [0, n) on `threads` threads, handing out indices in chunks.
template <class Fn>
void parallelFor(size_t n, int threads, size_t chunk, Fn fn) {
  parallelForWorker(n, threads, chunk, [&](size_t i, int) { fn(i); });
}

}  // namespace mhg
