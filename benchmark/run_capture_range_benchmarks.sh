#!/usr/bin/env bash
# Capture range (van de Kraats et al. 2005) on simulated detector images: lfdrrDetectorBenchmark --starts, chest, head
# and abdomen, AP + lateral. (1) The wide range ±20 mm / ±15°: slabs with the automatic focal size (their PSNR against
# the ray cast at 10 poses in the range), 100 starts per volume at initial mTRE 0–20 mm around 10 true poses, MI+GC;
# two views with the automatic pyramid and without one, each view alone, the exact ray cast on 20 of the starts.
# (2) The paper's ±5 mm / ±5° for comparison: 100 starts at initial mTRE 0–10 mm (what the ±5 box holds around true
# poses in ±2.5), two views. 2 threads.
# Builds nothing: build the target lfdrrDetectorBenchmark first (-DLightFieldDRR_BUILD_BENCHMARKS=ON).
#   bash benchmark/run_capture_range_benchmarks.sh [build folder] [extra options, e.g. --starts 10 --volumes chest]
# Writes capture_range_wide.{md,csv} and capture_range_paper.{md,csv} in the current folder (LFDRR_OUT overrides the
# prefix); progress on standard error.
set -euo pipefail
build=$(realpath "${1:-build}")
shift || true
data=$(realpath "${LFDRR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
bench="${LFDRR_DETECTOR_BENCHMARK:-$build/benchmark/lfdrrDetectorBenchmark}"
out="${LFDRR_OUT:-capture_range}"
[ -x "$bench" ] || { echo "no $bench: build the target lfdrrDetectorBenchmark" >&2; exit 1; }
echo "machine: $(nproc) cores; $(plastimatch --version 2>&1 | head -1)"
common=(--data "$data" --threads 2 --pairs ap-lateral --metrics mi+gc --no-clean --truths 10)
"$bench" "${common[@]}" --range 20,20,20,15,15,15 --starts 100 --start-mtre 0:20 --methods lf,rc --rc-metrics mi+gc \
  --rc-starts 20 --views both,single --shrink auto/1 --output "$out"_wide.md --csv "$out"_wide.csv "$@"
"$bench" "${common[@]}" --range 5 --starts 100 --start-mtre 0:10 --methods lf --views both \
  --output "$out"_paper.md --csv "$out"_paper.csv "$@"
cat "$out"_wide.md "$out"_paper.md
here=$(dirname "$0")
/usr/bin/python3 "$here/summarise_capture_range.py" "$out"_wide.csv 20
/usr/bin/python3 "$here/summarise_capture_range.py" "$out"_paper.csv 10
