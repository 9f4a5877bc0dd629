#!/usr/bin/env bash
# GPU check (issues 10 §5 and 13 §6): one script, under 10 minutes on one GPU, no network.
#
#   OUT=/some/dir benchmarks/gpu_check.sh            # on a GPU machine, from the repo root
#   OUT=/tmp/gpu-dry benchmarks/gpu_check.sh --dry   # dry run on a CPU (CPU platform, --quick)
#
# 1. makes sure OpenMM's CUDA platform is there (pip install -e '.[cuda]' if missing: first
#    from the configured index, then offline from $WHEELHOUSE, default shared/wheels);
# 2. runs the kernel route's force tests on CUDA (pytest -k CUDA: the `platform` fixture of
#    tests/conftest.py parametrizes Reference/CPU/CUDA/OpenCL), in the platform's default
#    precision;
# 3. runs benchmarks/gpu_throughput.py: force and one-step checks in single, mixed and double
#    precision, a pABP <u^2> check against theory.disk_u2, and the throughput of pABP and ABP
#    at N = 16384 ... 1048576 against OpenMM's BrownianIntegrator on the same GPU and the CPU
#    numba route (the CPU default);
# writing everything to $OUT: gpu_check.md (the table), gpu_check.json, pytest_cuda.txt,
# environment.txt, log.txt. Record the table afterwards with
#   python benchmarks/gpu_throughput.py --record "$OUT/gpu_check.json"
set -uo pipefail

DRY=0
[[ "${1:-}" == "--dry" ]] && DRY=1
OUT="${OUT:-$PWD/gpu-check-out}"
mkdir -p "$OUT"
cd "$(dirname "$0")/.."
exec > >(tee "$OUT/log.txt") 2>&1

if [[ -n "${PYTHON:-}" ]]; then PY="$PYTHON"
elif [[ -x .venv/bin/python ]]; then PY=.venv/bin/python
else PY=python3
fi
START=$(date +%s)
echo "gpu_check: $(date -u +%FT%TZ), python $PY, dry=$DRY, out=$OUT"

{
  echo "date: $(date -u +%FT%TZ)"
  echo "host: $(uname -a)"
  command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version \
    --format=csv,noheader
  "$PY" -c "import openmm, sys; print('python', sys.version.split()[0]); \
print('openmm', openmm.__version__); \
print('platforms', [openmm.Platform.getPlatform(i).getName() for i in range(openmm.Platform.getNumPlatforms())])"
  git rev-parse HEAD 2>/dev/null || true
} > "$OUT/environment.txt" 2>&1
cat "$OUT/environment.txt"

has_platform() {
  "$PY" -c "import openmm, sys; openmm.Platform.getPlatformByName(sys.argv[1])" "$1" \
    >/dev/null 2>&1
}

if ! "$PY" -c "import openactive" >/dev/null 2>&1; then
  echo "installing openactive (editable) ..."
  "$PY" -m pip install -q -e '.[test]' || \
    "$PY" -m pip install -q --no-index --find-links "${WHEELHOUSE:-shared/wheels}" -e '.[test]'
fi

if [[ $DRY == 1 ]]; then
  PLATFORM=CPU
  QUICK=--quick
  PYTEST_K="CPU and kernel"
else
  PLATFORM=CUDA
  QUICK=
  PYTEST_K="CUDA"
  if ! has_platform CUDA; then
    echo "CUDA platform missing: pip install -e '.[cuda]' ..."
    "$PY" -m pip install -q -e '.[cuda]' || \
      "$PY" -m pip install -q --no-index --find-links "${WHEELHOUSE:-shared/wheels}" -e '.[cuda]'
  fi
  if ! has_platform CUDA; then
    echo "FAILED: OpenMM's CUDA platform is still not available (see environment.txt)" \
      | tee "$OUT/gpu_check.md"
    exit 2
  fi
fi
DEVICE=$(command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name --format=csv,noheader \
  | head -1 || echo "$PLATFORM platform (no GPU)")

echo "== kernel-route force tests on $PLATFORM (pytest -k '$PYTEST_K')"
timeout 150 "$PY" -m pytest -q -p no:cacheprovider tests/particles/test_particle_forces.py \
  -k "$PYTEST_K" 2>&1 | tee "$OUT/pytest_cuda.txt"
PYTEST_RC=${PIPESTATUS[0]}

echo "== checks and throughput on $PLATFORM"
timeout 420 "$PY" benchmarks/gpu_throughput.py --platform "$PLATFORM" $QUICK --out "$OUT" \
  --device "$DEVICE"
BENCH_RC=$?

echo "gpu_check: pytest rc=$PYTEST_RC, checks/throughput rc=$BENCH_RC, $(( $(date +%s) - START )) s"
[[ $PYTEST_RC == 0 && $BENCH_RC == 0 ]]
