// nanobind module weldsph._core: the solver, kernel evaluation (for tests) and device info.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <cstring>

#include "weldsph/core/Config.h"
#include "weldsph/kernels/SphKernel.h"
#include "weldsph/solver/SolverBase.h"

namespace nb = nanobind;
using namespace nb::literals;
using weldsph::SolverBase;
using weldsph::SolverConfig;
using weldsph::SolverError;

namespace {

template <class T>
nb::ndarray<nb::numpy, T> owned_array(size_t rows, size_t cols, T** data) {
  const size_t count = rows * (cols ? cols : 1);
  T* buf = new T[count ? count : 1];
  nb::capsule owner(buf, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  *data = buf;
  if (cols) return nb::ndarray<nb::numpy, T>(buf, {rows, cols}, owner);
  return nb::ndarray<nb::numpy, T>(buf, {rows}, owner);
}

nb::object field_to_numpy(SolverBase& s, const std::string& name) {
  const weldsph::FieldInfo info = s.field_info(name);
  const size_t n = s.count_total();
  const size_t cols = info.components > 1 ? info.components : 0;
  switch (info.type) {
    case weldsph::kF32: {
      float* d;
      auto a = owned_array<float>(n, cols, &d);
      s.copy_field(name, d);
      return nb::cast(a);
    }
    case weldsph::kU32: {
      uint32_t* d;
      auto a = owned_array<uint32_t>(n, cols, &d);
      s.copy_field(name, d);
      return nb::cast(a);
    }
    case weldsph::kU16: {
      uint16_t* d;
      auto a = owned_array<uint16_t>(n, cols, &d);
      s.copy_field(name, d);
      return nb::cast(a);
    }
    default: {
      uint8_t* d;
      auto a = owned_array<uint8_t>(n, cols, &d);
      s.copy_field(name, d);
      return nb::cast(a);
    }
  }
}

using F3 = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using U8 = nb::ndarray<const uint8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

std::unique_ptr<SolverBase> create(const SolverConfig& cfg, F3 positions, nb::object velocities, U8 kinds,
                                   const std::string& backend, int threads) {
  const size_t n = positions.shape(0);
  if (kinds.shape(0) != n) throw SolverError("kinds must have one entry per particle");
  weldsph::InitialParticles p{positions.data(), nullptr, kinds.data(), static_cast<uint32_t>(n)};
  F3 vel;
  if (!velocities.is_none()) {
    vel = nb::cast<F3>(velocities);
    if (vel.shape(0) != n) throw SolverError("velocities must have one row per particle");
    p.velocities = vel.data();
  }
  nb::gil_scoped_release release;
  return weldsph::make_solver(cfg, p, backend, threads);
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "weldsph SPH solver core (CPU backend always, CUDA backend when built)";
  nb::exception<SolverError>(m, "SolverError", PyExc_RuntimeError);

  m.def("cuda_built", &weldsph::cuda_built, "True when the CUDA backend was compiled in");
  m.def("cuda_device_count", &weldsph::cuda_device_count, "CUDA devices usable (0 without a driver; never raises)");
  m.def("cuda_unavailable_reason", &weldsph::cuda_unavailable_reason);
  m.def("cuda_device_name", &weldsph::cuda_device_name, "device"_a = 0);

  m.def(
      "kernel_eval",
      [](const std::string& kind, F3 r, float h) {
        int type;
        if (kind == "cubic") type = weldsph::kKernelCubic;
        else if (kind == "wendland") type = weldsph::kKernelWendland;
        else throw SolverError("unknown kernel '" + kind + "' (cubic, wendland)");
        const weldsph::SphKernel k = weldsph::SphKernel::make(type, h);
        const size_t n = r.shape(0);
        float *w, *g;
        auto W = owned_array<float>(n, 0, &w);
        auto G = owned_array<float>(n, 3, &g);
        for (size_t i = 0; i < n; ++i) {
          const weldsph::Vec3 d{r(i, 0), r(i, 1), r(i, 2)};
          const float rr = sqrtf(weldsph::norm2(d));
          w[i] = k.W(rr);
          const weldsph::Vec3 gw = k.gradW(d, rr);
          g[3 * i] = gw.x;
          g[3 * i + 1] = gw.y;
          g[3 * i + 2] = gw.z;
        }
        return nb::make_tuple(W, G);
      },
      "kind"_a, "r"_a, "h"_a, "W and grad W at offsets r (N,3) for support radius h");

  nb::class_<SolverConfig>(m, "SolverConfig")
      .def(nb::init<>())
      .def_rw("method", &SolverConfig::method)
      .def_rw("kernel", &SolverConfig::kernel)
      .def_rw("spacing", &SolverConfig::spacing)
      .def_rw("support_factor", &SolverConfig::support_factor)
      .def_rw("rest_density", &SolverConfig::rest_density)
      .def_rw("kinematic_viscosity", &SolverConfig::kinematic_viscosity)
      .def_rw("viscosity_model", &SolverConfig::viscosity_model)
      .def_rw("viscosity_coefficient", &SolverConfig::viscosity_coefficient)
      .def_rw("gravity", &SolverConfig::gravity)
      .def_rw("sound_speed", &SolverConfig::sound_speed)
      .def_rw("eos_gamma", &SolverConfig::eos_gamma)
      .def_rw("cfl", &SolverConfig::cfl)
      .def_rw("dt_min", &SolverConfig::dt_min)
      .def_rw("dt_max", &SolverConfig::dt_max)
      .def_rw("body_force_factor", &SolverConfig::body_force_factor)
      .def_rw("density_tolerance", &SolverConfig::density_tolerance)
      .def_rw("divergence_tolerance", &SolverConfig::divergence_tolerance)
      .def_rw("min_iterations", &SolverConfig::min_iterations)
      .def_rw("max_iterations", &SolverConfig::max_iterations)
      .def_rw("max_divergence_iterations", &SolverConfig::max_divergence_iterations)
      .def_rw("divergence_solver", &SolverConfig::divergence_solver)
      .def_rw("density_limit", &SolverConfig::density_limit)
      .def_rw("domain_min", &SolverConfig::domain_min)
      .def_rw("domain_max", &SolverConfig::domain_max)
      .def_rw("face_mode", &SolverConfig::face_mode)
      .def_rw("restitution", &SolverConfig::restitution)
      .def_rw("capacity", &SolverConfig::capacity)
      .def_rw("max_cells", &SolverConfig::max_cells)
      .def_rw("profile", &SolverConfig::profile);

  nb::class_<SolverBase>(m, "Solver")
      .def("step", &SolverBase::step, "n"_a = 1, nb::call_guard<nb::gil_scoped_release>())
      .def("advance", &SolverBase::advance, "duration"_a, nb::call_guard<nb::gil_scoped_release>())
      .def_prop_ro("time", &SolverBase::time)
      .def_prop_ro("steps", &SolverBase::steps)
      .def_prop_ro("dt", &SolverBase::dt)
      .def_prop_ro("dt_limit", &SolverBase::dt_limit)
      .def_prop_ro("count_total", &SolverBase::count_total)
      .def_prop_ro("count_fluid", &SolverBase::count_fluid)
      .def_prop_ro("count_boundary", &SolverBase::count_boundary)
      .def_prop_ro("count_dropped", &SolverBase::count_dropped)
      .def_prop_ro("capacity", &SolverBase::capacity)
      .def_prop_ro("backend", &SolverBase::backend)
      .def_prop_ro("device_name", &SolverBase::device_name)
      .def_prop_ro("threads", &SolverBase::threads)
      .def("pass_list", &SolverBase::pass_list)
      .def("timings",
           [](SolverBase& s) {
             nb::dict d;
             for (const auto& t : s.timings()) {
               nb::dict e;
               e["ms"] = t.ms;
               e["calls"] = t.calls;
               d[t.name.c_str()] = e;
             }
             return d;
           })
      .def("reset_timings", &SolverBase::reset_timings)
      .def("stats",
           [](SolverBase& s) {
             const weldsph::SolverStats st = s.stats();
             nb::dict d;
             d["neighbours_avg"] = st.neighbours_avg;
             d["neighbours_max"] = st.neighbours_max;
             d["pressure_iterations"] = st.pressure_iterations;
             d["divergence_iterations"] = st.divergence_iterations;
             d["pressure_iterations_avg"] = st.pressure_iterations_avg;
             d["divergence_iterations_avg"] = st.divergence_iterations_avg;
             d["density_error"] = st.density_error;
             d["divergence_error"] = st.divergence_error;
             d["rho_max"] = st.rho_max;
             d["vmax"] = st.vmax;
             d["particle_mass"] = st.particle_mass;
             d["wanted_dt"] = st.wanted_dt;
             d["grid_cells"] = nb::make_tuple(st.grid_cells[0], st.grid_cells[1], st.grid_cells[2]);
             d["cell_keys"] = st.cell_keys;
             return d;
           })
      .def("field_names", &SolverBase::field_names)
      .def("field", [](SolverBase& s, const std::string& name) { return field_to_numpy(s, name); }, "name"_a,
           "raw field in the solver's current (sorted) order, all count_total entries")
      .def(
          "set_field",
          [](SolverBase& s, const std::string& name, F3 values) {
            if (values.shape(0) != s.count_total())
              throw SolverError("set_field: need " + std::to_string(s.count_total()) + " rows");
            s.set_field(name, values.data());
          },
          "name"_a, "values"_a)
      .def(
          "export_quantized",
          [](SolverBase& s, std::array<float, 3> lo, std::array<float, 3> hi, int bits) {
            const size_t n = s.count_total();
            uint16_t* q;
            uint8_t* alive;
            auto Q = owned_array<uint16_t>(n, 3, &q);
            auto A = owned_array<uint8_t>(n, 0, &alive);
            s.export_quantized(lo.data(), hi.data(), bits, q, alive);
            return nb::make_tuple(Q, A);
          },
          "lo"_a, "hi"_a, "bits"_a = 16)
      .def("neighbour_pairs",
           [](SolverBase& s) {
             std::vector<uint32_t> a, b;
             s.neighbour_pairs(a, b);
             uint32_t *pa, *pb;
             auto A = owned_array<uint32_t>(a.size(), 0, &pa);
             auto B = owned_array<uint32_t>(b.size(), 0, &pb);
             if (!a.empty()) std::memcpy(pa, a.data(), a.size() * sizeof(uint32_t));
             if (!b.empty()) std::memcpy(pb, b.data(), b.size() * sizeof(uint32_t));
             return nb::make_tuple(A, B);
           });

  m.def("create_solver", &create, "config"_a, "positions"_a, "velocities"_a.none(), "kinds"_a, "backend"_a = "auto",
        "threads"_a = 0);
}
