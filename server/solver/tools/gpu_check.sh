#!/usr/bin/env bash
# On a GPU host: build the CUDA backend, run the solver tests on every backend and the GPU
# benchmark. Usage: server/solver/tools/gpu_check.sh [OUTDIR] [bench args...]
# Uses a throwaway venv on top of the system Python (nanobind, scikit-build-core, numpy, pytest).
set -uo pipefail
OUT=${1:-bench/out}
shift || true
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
nvcc --version | tail -1
python3 -m venv --system-site-packages /tmp/wsvenv >/dev/null 2>&1 || true
PY=/tmp/wsvenv/bin/python
# Offline GPU hosts: pure-Python packages and a numpy wheel carried in .whl/py312 (see README).
if [ -d .whl/py312/site ]; then
  for w in .whl/py312/*.whl; do [ -e "$w" ] && $PY -m zipfile -e "$w" .whl/py312/site; done
  export PYTHONPATH="$PWD/.whl/py312/site${PYTHONPATH:+:$PYTHONPATH}"
fi
$PY -c "import numpy, nanobind, scikit_build_core; print('numpy', numpy.__version__, 'nanobind', nanobind.__version__)"
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-16}
t0=$(date +%s)
WELDSPH_CUDA=ON $PY -m pip install -q --no-index --no-build-isolation --no-deps -C build-dir=build/cuda -e server \
  >"$OUT/build.log" 2>&1 || { tail -60 "$OUT/build.log"; exit 1; }
echo "build: $(( $(date +%s) - t0 )) s"
$PY -c "from weldsph.solver import available_backends; from weldsph import _core; print('backends', available_backends(), _core.cuda_device_name(0))"
$PY -m pytest -q -o addopts="" -p no:cacheprovider tests/solver -rs -s -k "${PYTEST_K:-cuda or gpu}" \
  2>&1 | tee "$OUT/pytest.log" | grep -E "^\[cuda|cuda|passed|failed|FAILED|Error|SKIP" | head -80
BENCH_OUT="$OUT/bench.json" $PY -m weldsph.bench --backend cuda "$@" 2>&1 | tee "$OUT/bench.log"
