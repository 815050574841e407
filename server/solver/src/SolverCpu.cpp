// CPU instantiation of the solver template.
#include "weldsph/backend/CpuBackend.h"
#include "weldsph/solver/Solver.h"

namespace weldsph {

template class Solver<CpuBackend>;

std::unique_ptr<SolverBase> make_cpu_solver(const SolverConfig& c, const InitialParticles& p, int threads) {
  return std::make_unique<Solver<CpuBackend>>(c, p, threads);
}

}  // namespace weldsph
