#include "weldsph/backend/CpuBackend.h"

#include <fstream>

namespace weldsph {

std::string CpuBackend::device_name() const {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      if (p != std::string::npos) return line.substr(p + 2);
    }
  }
  return "cpu";
}

void CpuBackend::sort_by_key(uint32_t n, const uint32_t* keys, uint32_t num_keys, uint32_t* perm,
                             uint32_t* cell_start) {
  const int T = threads_;
  const size_t K = num_keys;
  hist_.assign(size_t(T) * K, 0u);
  uint32_t* hist = hist_.data();
#pragma omp parallel num_threads(T)
  {
    // Chunks are tied to T (not to the threads OpenMP actually gave) so the order is fixed.
    for (int c = omp_get_thread_num(); c < T; c += omp_get_num_threads()) {
      const uint64_t b = uint64_t(n) * c / T, e = uint64_t(n) * (c + 1) / T;
      uint32_t* h = hist + size_t(c) * K;
      for (uint64_t i = b; i < e; ++i) ++h[keys[i]];
    }
  }
  // Exclusive prefix over (key major, thread minor): blocked parallel scan over keys.
  std::vector<uint64_t> block_sum(T + 1, 0);
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const size_t kb = K * t / nt, ke = K * (t + 1) / nt;
    uint64_t s = 0;
    for (size_t k = kb; k < ke; ++k)
      for (int u = 0; u < T; ++u) s += hist[size_t(u) * K + k];
    block_sum[t + 1] = s;
#pragma omp barrier
#pragma omp single
    for (int u = 1; u <= nt; ++u) block_sum[u] += block_sum[u - 1];
    uint64_t run = block_sum[t];
    for (size_t k = kb; k < ke; ++k) {
      cell_start[k] = static_cast<uint32_t>(run);
      for (int u = 0; u < T; ++u) {
        uint32_t& c = hist[size_t(u) * K + k];
        const uint32_t cnt = c;
        c = static_cast<uint32_t>(run);  // becomes the scatter offset of thread u for key k
        run += cnt;
      }
    }
  }
  cell_start[K] = n;
#pragma omp parallel num_threads(T)
  {
    for (int c = omp_get_thread_num(); c < T; c += omp_get_num_threads()) {
      const uint64_t b = uint64_t(n) * c / T, e = uint64_t(n) * (c + 1) / T;
      uint32_t* h = hist + size_t(c) * K;
      for (uint64_t i = b; i < e; ++i) perm[h[keys[i]]++] = static_cast<uint32_t>(i);
    }
  }
}

}  // namespace weldsph
