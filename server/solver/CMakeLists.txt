# weldsph._core: the SPH solver core. CPU backend (OpenMP) always; CUDA backend when the parent
# enabled CUDA (WELDSPH_HAVE_CUDA), compiled into a static library with cudart linked statically
# so the module still imports on machines without a CUDA driver.
set(WELDSPH_SOLVER_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)

nanobind_add_module(_core NB_STATIC NOMINSIZE
  src/bindings.cpp
  src/Factory.cpp
  src/CpuBackend.cpp
  src/SolverCpu.cpp)
target_include_directories(_core PRIVATE ${WELDSPH_SOLVER_INCLUDE})
target_link_libraries(_core PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(_core PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>)

if(WELDSPH_HAVE_CUDA)
  find_package(CUDAToolkit REQUIRED)
  add_library(weldsph_cuda STATIC
    src/CudaBackend.cu
    src/SolverCuda.cu
    src/CudaInfo.cu)
  target_include_directories(weldsph_cuda PRIVATE ${WELDSPH_SOLVER_INCLUDE})
  set_target_properties(weldsph_cuda PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CUDA_STANDARD 17
    CUDA_STANDARD_REQUIRED ON
    CUDA_RUNTIME_LIBRARY Static
    CUDA_SEPARABLE_COMPILATION OFF)
  target_compile_options(weldsph_cuda PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo -Xcompiler=-fvisibility=hidden>)
  target_link_libraries(weldsph_cuda PUBLIC CUDA::cudart_static)
  target_link_libraries(_core PRIVATE weldsph_cuda)
  target_compile_definitions(_core PRIVATE WELDSPH_WITH_CUDA=1)
endif()

install(TARGETS _core LIBRARY DESTINATION weldsph)
