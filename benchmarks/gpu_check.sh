#!/usr/bin/env bash
# GPU check: one script, under 10 minutes on one GPU, no network.
#
#   OUT=/some/dir benchmarks/gpu_check.sh                    # CUDA (the default), repo root
#   OUT=/some/dir benchmarks/gpu_check.sh --platform OpenCL  # any OpenCL device: GPU or PoCL
#   OUT=/some/dir benchmarks/gpu_check.sh --platform HIP     # AMD GPUs
#   OUT=/tmp/gpu-dry benchmarks/gpu_check.sh --dry           # dry run on a CPU (CPU, --quick)
#   ... --quick                                              # small sizes on any platform
#
# 1. makes sure the OpenMM platform is there (CUDA / HIP: pip install -e '.[cuda]' / '.[hip]'
#    if missing, first from the configured index, then offline from $WHEELHOUSE, default
#    shared/wheels; OpenCL needs only a driver, see the README);
# 2. runs the kernel route's platform tests there (pytest -k PLATFORM: the `platform` fixture
#    of tests/conftest.py and tests/particles/test_platforms.py, test_gpu_checks.py), every
#    precision the platform offers;
# 3. runs benchmarks/gpu_throughput.py: force and one-step checks in single, mixed and double
#    precision, a pABP <u^2> check against theory.disk_u2, and the throughput of pABP and ABP
#    at N = 16384 ... 1048576 against OpenMM's BrownianIntegrator on the same GPU and the CPU
#    numba route (the CPU default);
# writing everything to $OUT: gpu_check.md (the table), gpu_check.json, pytest_platform.txt,
# environment.txt, log.txt. Record the table afterwards with
#   python benchmarks/gpu_throughput.py --record "$OUT/gpu_check.json"
set -uo pipefail

DRY=0
PLATFORM=CUDA
QUICK=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --dry) DRY=1; shift ;;
    --quick) QUICK=--quick; shift ;;
    --platform) PLATFORM="${2:?--platform needs a name: CUDA, OpenCL or HIP}"; shift 2 ;;
    *) echo "gpu_check.sh: unknown argument $1 (--dry, --quick, --platform CUDA|OpenCL|HIP)"
       exit 2 ;;
  esac
done
case "$PLATFORM" in
  CUDA|OpenCL|HIP) ;;
  *) echo "gpu_check.sh: --platform $PLATFORM: choose CUDA, OpenCL or HIP"; exit 2 ;;
esac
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
  PYTEST_K="$PLATFORM"
  EXTRA=$([[ $PLATFORM == HIP ]] && echo hip || echo cuda)
  if ! has_platform "$PLATFORM" && [[ $PLATFORM != OpenCL ]]; then
    echo "$PLATFORM platform missing: pip install -e '.[$EXTRA]' ..."
    "$PY" -m pip install -q -e ".[$EXTRA]" || \
      "$PY" -m pip install -q --no-index --find-links "${WHEELHOUSE:-shared/wheels}" -e ".[$EXTRA]"
  fi
  if ! has_platform "$PLATFORM"; then
    echo "FAILED: OpenMM's $PLATFORM platform is still not available (see environment.txt;" \
      "OpenCL needs a driver: apt-get install -y ocl-icd-libopencl1 pocl-opencl-icd)" \
      | tee "$OUT/gpu_check.md"
    exit 2
  fi
fi
DEVICE=$(command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name --format=csv,noheader \
  | head -1 || echo "$PLATFORM platform")
if [[ $PLATFORM == OpenCL ]]; then
  DEVICE=$("$PY" -c "import openmm as mm; s = mm.System(); s.addParticle(1.0); \
c = mm.Context(s, mm.VerletIntegrator(1.0), mm.Platform.getPlatformByName('OpenCL')); \
print('OpenCL:', c.getPlatform().getPropertyValue(c, 'DeviceName'))" 2>/dev/null | tail -1)
fi

echo "== kernel-route platform tests on $PLATFORM (pytest -k '$PYTEST_K')"
timeout 240 "$PY" -m pytest -q -p no:cacheprovider tests/particles/test_particle_forces.py \
  tests/particles/test_platforms.py tests/particles/test_gpu_checks.py \
  -k "$PYTEST_K" 2>&1 | tee "$OUT/pytest_platform.txt"
PYTEST_RC=${PIPESTATUS[0]}

echo "== checks and throughput on $PLATFORM"
timeout 420 "$PY" benchmarks/gpu_throughput.py --platform "$PLATFORM" $QUICK --out "$OUT" \
  --device "$DEVICE"
BENCH_RC=$?

echo "gpu_check: pytest rc=$PYTEST_RC, checks/throughput rc=$BENCH_RC, $(( $(date +%s) - START )) s"
[[ $PYTEST_RC == 0 && $BENCH_RC == 0 ]]
