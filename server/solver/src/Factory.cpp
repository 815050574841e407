// Backend selection: "cpu", "cuda" or "auto" (CUDA where built and a device is present).
#include <string>

#include "weldsph/solver/SolverBase.h"

namespace weldsph {

#ifndef WELDSPH_WITH_CUDA
bool cuda_built() { return false; }
int cuda_device_count() { return 0; }
std::string cuda_unavailable_reason() { return "this build has no CUDA backend (built without nvcc)"; }
std::string cuda_device_name(int) { return ""; }
std::unique_ptr<SolverBase> make_cuda_solver(const SolverConfig&, const InitialParticles&, int) {
  throw SolverError("CUDA backend requested but " + cuda_unavailable_reason());
}
#endif

std::unique_ptr<SolverBase> make_solver(const SolverConfig& c, const InitialParticles& p, const std::string& backend,
                                        int threads) {
  if (backend == "cpu") return make_cpu_solver(c, p, threads);
  if (backend == "cuda" || backend == "auto") {
    const bool usable = cuda_built() && cuda_device_count() > 0;
    if (usable) return make_cuda_solver(c, p, 0);
    if (backend == "auto") return make_cpu_solver(c, p, threads);
    throw SolverError("CUDA backend requested but " + cuda_unavailable_reason());
  }
  throw SolverError("unknown backend '" + backend + "' (expected 'cpu', 'cuda' or 'auto')");
}

}  // namespace weldsph
