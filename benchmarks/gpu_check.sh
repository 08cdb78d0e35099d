#!/usr/bin/env bash
# GPU check of the NVIDIA Warp backend of the DEM engine (issue 18), for the day a GPU
# machine is lent (15 min of device time in all): one short script, ~8 min in all.
#
#   bash benchmarks/gpu_check.sh            # from the repository root
#
# 1. install: nothing if `import hislo, warp` works already; else the wheels in
#    $HISLO_WHEELS (pip --no-index --no-deps, then `pip install --no-deps -e .`), else
#    `pip install -e '.[test,gpu]'` from this checkout (needs a package index);
# 2. the GPU and Warp's view of it;
# 3. the warp validation tests on device cuda (HISLO_TEST_WARP_DEVICE=cuda: against the
#    numba backend on the CPU, 1e-6 relative; the device rebuild is the default there;
#    the coupled-body cases of test_dem_warp_cosim.py too);
#    on a fresh machine this stage also compiles the numba kernels (~1 min) and the Warp
#    kernels for the GPU (float64, the rebuild, float32), cached for the stages after it;
# 4. benchmarks/dem_scaling.py --backend warp --device cuda at 1e6, 1e5, 1e4 particles,
#    1000 steps, in float64 and float32 (one JSON line a size);
# 5. benchmarks/dem_warp_precision.py on cuda (float32 drift on the slump case; the
#    shipped 500-sphere subset where the shared bed is not there) if time is left;
# 6. benchmarks/dem_warp_coupled_copies.py on cuda (a one-step coupled run of 32,768
#    spheres, the state kept on the device against copied every interval) if time is left.
# Every stage runs under what is left of HISLO_GPU_CHECK_S (default 480 s); the log also
# goes to $OUT/gpu_check.log (or /tmp/hislo_gpu_check/) with the JSON lines in
# gpu_check.jsonl.
#
# On this workplace's GPU machines nothing outside can be reached, and the warp-lang wheel
# (~150 MB) is larger than the 64 MiB one device call carries: place the wheels on the
# machine first (e.g. split over warm calls) and point HISLO_WHEELS at them. The wheels
# the image lacks (Python 3.12, 2026-11): warp-lang, pydantic, pydantic-core,
# annotated-types, typing-inspection, tomli-w, trimesh, meshio.
set -u
START=$(date +%s)
LIMIT=${HISLO_GPU_CHECK_S:-480}
PY=${PYTHON:-python3}
LOGDIR=${OUT:-/tmp/hislo_gpu_check}
mkdir -p "$LOGDIR"
LOG="$LOGDIR/gpu_check.log"
JSONL="$LOGDIR/gpu_check.jsonl"
: >"$LOG"
: >"$JSONL"
export PYTHONUNBUFFERED=1 MPLBACKEND=Agg

left() { echo $((LIMIT - ($(date +%s) - START))); }
say() { echo "== $* (t = $(($(date +%s) - START)) s)" | tee -a "$LOG"; }
# run a stage under min(its own limit, what is left)
stage() {
    local cap=$1
    shift
    local t
    t=$(left)
    [ "$cap" -lt "$t" ] && t=$cap
    if [ "$t" -le 5 ]; then
        say "skipped (time is up): $*"
        return 124
    fi
    timeout --kill-after=5 "$t" "$@" 2>&1 | tee -a "$LOG"
    return "${PIPESTATUS[0]}"
}

say "1. install"
if ! $PY -c "import hislo, warp" 2>/dev/null; then
    if [ -n "${HISLO_WHEELS:-}" ]; then
        stage 120 $PY -m pip install -q --no-index --no-deps "$HISLO_WHEELS"/*.whl
        stage 120 $PY -m pip install -q --no-index --no-deps --no-build-isolation -e .
    else
        stage 180 $PY -m pip install -q -e '.[test,gpu]'
    fi
fi
if ! $PY -c "import hislo, warp" 2>&1 | tee -a "$LOG"; then
    say "hislo or warp cannot be imported: stop"
    exit 2
fi

say "2. device"
nvidia-smi --query-gpu=name,memory.total,driver_version,clocks.max.sm --format=csv 2>&1 |
    tee -a "$LOG"
stage 60 $PY -c "import warp as wp; wp.init(); print('warp', wp.__version__, 'cuda:', wp.is_cuda_available(), [str(d) for d in wp.get_cuda_devices()])"

say "3. warp validation tests on cuda"
export HISLO_TEST_WARP_DEVICE=cuda
PER_TEST=()
$PY -c "import pytest_timeout" 2>/dev/null && PER_TEST=(--timeout=120)
stage 200 $PY -m pytest -q -p no:cacheprovider "${PER_TEST[@]}" \
    tests/validation/test_dem_warp_backend.py tests/validation/test_dem_warp_rebuild.py \
    tests/validation/test_dem_warp_precision.py tests/validation/test_dem_warp_cosim.py
say "tests: exit status $?"
unset HISLO_TEST_WARP_DEVICE

say "4. scaling on cuda (largest first: the issue's figure is at 1e6)"
for prec in float64 float32; do
    cap=140
    [ "$prec" = float32 ] && cap=120
    stage "$cap" $PY benchmarks/dem_scaling.py --backend warp --device cuda \
        --particles 1e6,1e5,1e4 --steps 1000 --precision "$prec" --timeout-s 90 |
        grep '^{' >>"$JSONL"
done
cat "$JSONL"

# the slump bed (../shared does not travel to a lent machine: then the shipped 500 spheres)
BED=${HISLO_SLUMP_BED:-../shared/benchmarks/slump/bed.csv}
[ -f "$BED" ] || BED=tests/data/slump_bed_lowest500.csv
if [ "$(left)" -gt 90 ]; then
    say "5. float32 drift on cuda ($BED)"
    stage 90 $PY benchmarks/dem_warp_precision.py --bed "$BED" --device cuda |
        grep '^{' >>"$JSONL"
fi
if [ "$(left)" -gt 60 ]; then
    say "6. a coupled run's copies on cuda (state kept on the device against copied every interval)"
    stage 60 $PY benchmarks/dem_warp_coupled_copies.py --device cuda --side 32 --layers 32 \
        --steps 100 --rounds 3 | grep '^{' >>"$JSONL"
fi
say "done"
