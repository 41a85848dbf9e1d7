#!/usr/bin/env bash
# Registration of simulated detector images ("two views and detector images"): lfdrrDetectorBenchmark with its
# documented defaults — chest, head and abdomen; AP + lateral and the +45/-45 obliques; 20 seeded poses within
# ±5 mm / ±5°; intensity radiographs from plastimatch's exact DRR plus the detector model of
# test/lfdrrDetectorSimulator.h; both views and each alone; MI, CC and GC; light field (32² × 256² slab per view)
# and the exact ray cast (MI, first 5 poses); the clean plastimatch DRRs as reference rows; 2 threads.
# Builds nothing: build the target lfdrrDetectorBenchmark first (-DLightFieldDRR_BUILD_BENCHMARKS=ON).
#   bash benchmark/run_detector_benchmarks.sh [build folder] [extra options, e.g. --poses 2 --volumes chest]
# Writes detector_benchmarks.md and detector_benchmarks.csv in the current folder (LFDRR_OUT overrides the
# prefix); the tables also go to standard output, progress to standard error.
set -euo pipefail
build=$(realpath "${1:-build}")
shift || true
data=$(realpath "${LFDRR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
bench="${LFDRR_DETECTOR_BENCHMARK:-$build/benchmark/lfdrrDetectorBenchmark}"
out="${LFDRR_OUT:-detector_benchmarks}"
[ -x "$bench" ] || { echo "no $bench: build the target lfdrrDetectorBenchmark" >&2; exit 1; }
echo "machine: $(nproc) cores; $(plastimatch --version 2>&1 | head -1)"
"$bench" --data "$data" --threads 2 --output "$out.md" --csv "$out.csv" "$@"
cat "$out.md"
