#!/usr/bin/env bash
# DRR benchmarks side by side in one run, same input, geometry and thread count: ours (lfdrr drr, parallel and
# serial), plastimatch drr -i exact, and ITK's RayCastInterpolateImageFunction through ResampleImageFilter
# (with ours again, in Google Benchmark). Prints Markdown for docs/BENCHMARKS.md.
#   bash benchmark/run_benchmarks.sh [build folder]        (needs plastimatch and /usr/bin/time)
#   LFDRR_BASELINE=/path/to/older/lfdrr bash benchmark/run_benchmarks.sh build   (adds the older build's rows)
set -euo pipefail
build=$(realpath "${1:-build}")
data=$(realpath "${LFDRR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
lfdrr="${LFDRR:-$build/bin/lfdrr}"
[ -x "$lfdrr" ] || lfdrr="$build/examples/lfdrr" # a build from before the tool moved to apps/
threads=$(nproc)
export OMP_NUM_THREADS=$threads
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3

median() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }

# NCC of our float DRR (.mha) and plastimatch's raw float output.
ncc() {
  "$py" - "$1" "$2" <<'PY'
import struct, sys, math
m = open(sys.argv[1], 'rb').read()
key = b'ElementDataFile = LOCAL\n'
ours = m[m.index(key) + len(key):]
theirs = open(sys.argv[2], 'rb').read()
n = len(theirs) // 4
a = struct.unpack('<%df' % n, ours[:4 * n]); b = struct.unpack('<%df' % n, theirs)
ma = sum(a) / n; mb = sum(b) / n
sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
saa = sum((x - ma) ** 2 for x in a); sbb = sum((y - mb) ** 2 for y in b)
print('%.6f' % (sab / math.sqrt(saa * sbb)))
PY
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); threads: $threads"
echo "plastimatch: $(plastimatch --version 2>&1 | head -1)"
echo
plastimatch convert --input "$data/chest_ct_dicom" --output-img "$work/chest_dicom.mha" >/dev/null 2>&1

echo "| case | renderer | median render (ms) | process wall (s) | peak RSS (MiB) | ratio to plastimatch render | NCC to plastimatch |"
echo "|---|---|---|---|---|---|---|"
# 512 and 256: AP; 512o: oblique, the gantry at 30 degrees (rays cross the x and y voxel planes alike).
for name in 512 512o 256; do
  case=${name%o}; gantry=0; [ "$name" = 512o ] && gantry=30
  if [ "$case" = 512 ]; then
    ct="$data/chest_ct_dicom"; pct="$work/chest_dicom.mha"; spacing=0.8; size=409.6
  else
    ct="$data/chest_ct_1p5mm.nii.gz"; pct="$ct"; spacing=1.0; size=256
  fi
  "$lfdrr" geometry --sad 1000 --sid 1500 --gantry $gantry --detector ${case}x${case} --spacing $spacing --ct "$ct" \
    -o "$work/g.json" >/dev/null
  iso=$("$py" -c "import json,sys; print(' '.join('%.6f' % v for v in json.load(open(sys.argv[1]))['isocenter']))" "$work/g.json")
  # plastimatch's --nrm: the unit vector from the isocenter towards the source.
  nrm=$("$py" -c "
import json, math, sys
g = json.load(open(sys.argv[1])); d = [s - i for s, i in zip(g['source'], g['isocenter'])]
n = math.sqrt(sum(v * v for v in d)); print(' '.join('%.9f' % (v / n) for v in d))" "$work/g.json")
  # plastimatch: its printed "Total time" (render, HU conversion included) over 5 runs, and the process.
  label_case="${case}²"; if [ "$gantry" != 0 ]; then label_case="$label_case, gantry ${gantry}°"; fi
  pm() { # $1: extra options, $2: input, $3: prefix
    for k in 1 2 3 4 5; do
      /usr/bin/time -f "%e %M" -o "$work/time.txt" plastimatch drr -i exact -r "$case $case" -z "$size $size" \
        --sad 1000 --sid 1500 --nrm "$nrm" -o "$iso" -t raw $1 -O "$3" "$2" >"$work/pm.log" 2>&1
      echo "$(awk '/Total time/ {print $3 * 1000}' "$work/pm.log") $(cat "$work/time.txt")"
    done
  }
  pm "" "$pct" "$work/pm_" >"$work/pm_runs.txt"
  pm_ms=$(awk '{print $1}' "$work/pm_runs.txt" | median)
  pm_wall=$(awk '{print $2}' "$work/pm_runs.txt" | median)
  pm_rss=$(awk '{print $3}' "$work/pm_runs.txt" | sort -n | tail -1)
  # The exact comparison: plastimatch fed 10 mu with its conversion off (see README, "Comparing with plastimatch").
  plastimatch adjust --input "$pct" --output "$work/mu10.mha" --pw-linear "-inf,0,-1000,0,0,0.2,inf,0.0002" >/dev/null 2>&1
  pm "-P none" "$work/mu10.mha" "$work/pmmu_" >"$work/pmmu_runs.txt"
  pmmu_ms=$(awk '{print $1}' "$work/pmmu_runs.txt" | median)
  # LFDRR_BASELINE=<an earlier build's lfdrr> adds its parallel render, for a before/after in one run.
  for mode in parallel serial ${LFDRR_BASELINE:+baseline}; do
    flag=""; [ $mode = serial ] && flag="--serial"
    tool="$lfdrr"; [ $mode = baseline ] && tool="$LFDRR_BASELINE"
    /usr/bin/time -f "%e %M" -o "$work/time.txt" "$tool" drr --ct "$ct" --geometry "$work/g.json" $flag \
      --repeat 11 -o "$work/ours_$mode.mha" >"$work/ours.log"
    ms=$(awk '/median render time/ {print $4}' "$work/ours.log")
    read -r wall rss <"$work/time.txt"
    label="ours $mode ($([ $mode = serial ] && echo "1 thread" || echo "$threads threads"))"
    [ $mode = baseline ] && label="ours before, parallel ($threads threads; $LFDRR_BASELINE)"
    printf "| %s | %s | %.1f | %.2f (11 renders) | %d | %.2f× faster | %s |\n" "$label_case" "$label" "$ms" "$wall" \
      $((rss / 1024)) "$(echo "$pm_ms / $ms" | bc -l)" "$(ncc "$work/ours_$mode.mha" "$work/pmmu_0000.raw")"
  done
  printf "| %s | plastimatch drr -i exact, HU (%s threads) | %.1f | %.2f | %d | 1 | %s (HU conversions differ) |\n" \
    "$label_case" "$threads" "$pm_ms" "$pm_wall" $((pm_rss / 1024)) "$(ncc "$work/ours_parallel.mha" "$work/pm_0000.raw")"
  printf "| %s | plastimatch drr -i exact, -P none on 10μ (%s threads) | %.1f | | | | 1 (reference) |\n" \
    "$label_case" "$threads" "$pmmu_ms"
done
echo
echo "Google Benchmark (ours and ITK's built-in ray caster, in-process, same geometry):"
echo '```'
"$build/benchmark/lfdrrBenchmark" 2>&1 | grep -E "^BM_|^Benchmark|^---"
echo '```'
