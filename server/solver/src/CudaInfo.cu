// Device discovery. cudart is linked statically, so this runs (and reports 0 devices) on
// machines without a CUDA driver.
#include <cuda_runtime.h>

#include <string>

#include "weldsph/solver/SolverBase.h"

namespace weldsph {

namespace {
std::string g_reason;
}

bool cuda_built() { return true; }

int cuda_device_count() {
  int n = 0;
  const cudaError_t e = cudaGetDeviceCount(&n);
  if (e != cudaSuccess) {
    g_reason = std::string("cudaGetDeviceCount failed: ") + cudaGetErrorString(e);
    cudaGetLastError();
    return 0;
  }
  if (n == 0) g_reason = "no CUDA device present";
  return n;
}

std::string cuda_unavailable_reason() {
  if (cuda_device_count() > 0) return "";
  return g_reason;
}

std::string cuda_device_name(int device) {
  cudaDeviceProp p;
  if (cudaGetDeviceProperties(&p, device) != cudaSuccess) {
    cudaGetLastError();
    return "";
  }
  return p.name;
}

}  // namespace weldsph
