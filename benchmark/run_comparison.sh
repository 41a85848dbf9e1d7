#!/usr/bin/env bash
# Two builds of lfdrr side by side in one run, same inputs, geometry and threads, the runs interleaved (A, B, A,
# B, ...) so that machine drift hits both: the ray-cast DRR (256² of chest_ct_1p5mm, 512² of chest_ct_dicom),
# the light-slab computation, the light-field DRR, and a light-field registration. Prints a Markdown table of
# medians for docs/BENCHMARKS.md.
#   bash benchmark/run_comparison.sh LFDRR_A LFDRR_B [rounds]
set -euo pipefail
a=$(realpath "$1"); b=$(realpath "$2"); rounds=${3:-3}
data=$(realpath "${LFDRR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=$(nproc)
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }

chest="$data/chest_ct_1p5mm.nii.gz"
"$a" geometry --sad 1000 --sid 1500 --gantry 0 --detector 256x256 --spacing 1 --ct "$chest" -o "$work/g256.json" >/dev/null
"$a" geometry --sad 1000 --sid 1500 --gantry 0 --detector 512x512 --spacing 0.8 --ct "$data/chest_ct_dicom" \
  -o "$work/g512.json" >/dev/null
"$a" slab --ct "$chest" --geometry "$work/g256.json" --focal-size 32x32 --image-size 256x256 -o "$work/slab.nrrd" >/dev/null
"$a" drr --ct "$chest" --geometry "$work/g256.json" --pose 1.2,-3.1,2.4,-0.8,3.9,-2.2 -o "$work/xray.mha" >/dev/null

# name | command (the lfdrr binary is prepended) | what to read: "render" (median render time, ms) or "wall" (s)
cases=(
  "ray-cast DRR 256², chest 1.5 mm|drr --ct $chest --geometry $work/g256.json --pose 1,2,3,4,-3,2 --repeat 11 -o $work/o.mha|render"
  "ray-cast DRR 512², chest DICOM|drr --ct $data/chest_ct_dicom --geometry $work/g512.json --pose 1,2,3,4,-3,2 --repeat 5 -o $work/o.mha|render"
  "light-field DRR 256² (32²×256² slab)|drr --slab $work/slab.nrrd --geometry $work/g256.json --pose 1,2,3,4,-3,2 --repeat 201 -o $work/o.mha|render"
  "slab 16²×256², chest 1.5 mm (whole process)|slab --ct $chest --geometry $work/g256.json --focal-size 16x16 --image-size 256x256 -o $work/s.nrrd|wall"
  "register, MI + light field (whole process)|register --xray $work/xray.mha --geometry $work/g256.json --slab $work/slab.nrrd -o $work/r.json|wall"
)
echo "| case | A | B | B / A |"
echo "|---|---|---|---|"
for c in "${cases[@]}"; do
  IFS='|' read -r name args kind <<<"$c"
  : >"$work/A.txt"; : >"$work/B.txt"
  for ((k = 0; k < rounds; ++k)); do
    for which in A B; do
      bin=$a; [ $which = B ] && bin=$b
      start=$(date +%s.%N)
      # shellcheck disable=SC2086
      "$bin" $args >"$work/log.txt" 2>&1
      end=$(date +%s.%N)
      if [ "$kind" = render ]; then
        awk '/median render time/ {print $4}' "$work/log.txt" >>"$work/$which.txt"
      else
        echo "$end - $start" | bc -l >>"$work/$which.txt"
      fi
    done
  done
  ma=$(median <"$work/A.txt"); mb=$(median <"$work/B.txt")
  unit=ms; [ "$kind" = wall ] && unit=s
  printf "| %s | %.3f %s | %.3f %s | %.3f |\n" "$name" "$ma" $unit "$mb" $unit "$(echo "$mb / $ma" | bc -l)"
done
