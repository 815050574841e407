// CUDA instantiation of the solver template: the same passes, compiled for the device.
#include "weldsph/backend/CudaBackend.cuh"
#include "weldsph/solver/Solver.h"

namespace weldsph {

template class Solver<CudaBackend>;

std::unique_ptr<SolverBase> make_cuda_solver(const SolverConfig& c, const InitialParticles& p, int device) {
  return std::make_unique<Solver<CudaBackend>>(c, p, device);
}

}  // namespace weldsph
