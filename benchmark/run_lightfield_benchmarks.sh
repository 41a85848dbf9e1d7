#!/usr/bin/env bash
# Light-field benchmarks (issue 3), side by side in one run with the same threads:
#  Table 1: RC, LF, PRC, PLF (mean and sd of the render time) and plastimatch drr -i exact, for a 256^2 DRR of
#           chest_ct_1p5mm.nii.gz and a 512^2 DRR of chest_ct_dicom, with the PSNR of the light-field DRRs;
#  Table 2: slab computation time (min, max, mean over gantry 0, 45, 90) and memory for focal 16^2, 32^2, 64^2
#           x image 128^2, 256^2 of chest_ct_1p5mm.nii.gz;
#  PSNR against slab resolution (5 seeded poses in the +/-5 mm, 5 degree range).
#   bash benchmark/run_lightfield_benchmarks.sh [build folder]      (LFDRR_TABLES="1" or "2" runs one table)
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
poses=("1.2,-3.1,2.4,-0.8,3.9,-2.2" "-4.1,0.6,-1.9,2.7,-1.3,4.4" "3.3,4.2,-3.8,-4.6,0.2,1.1" "-0.4,-2.5,4.7,1.8,-4.2,-3.3" "2.9,1.4,0.3,4.1,2.6,-0.9")

psnr() { # ray-cast.mha light-field.mha
  "$py" - "$1" "$2" <<'PY'
import struct, sys, math
def load(f):
    m = open(f, 'rb').read(); k = b'ElementDataFile = LOCAL\n'; d = m[m.index(k) + len(k):]
    return struct.unpack('<%df' % (len(d) // 4), d)
a = load(sys.argv[1]); b = load(sys.argv[2])
mse = sum((x - y) ** 2 for x, y in zip(a, b)) / len(a)
print('%.2f' % (20 * math.log10(max(a) / math.sqrt(mse))))
PY
}
times() { awk '/mean render time/ {gsub(/[(,]/, " "); print $4, $7}' "$1"; } # mean sd

echo "machine: $(nproc) cores; threads: $threads; plastimatch $(plastimatch --version 2>&1 | head -1 | awk '{print $3}')"
echo
plastimatch convert --input "$data/chest_ct_dicom" --output-img "$work/chest_dicom.mha" >/dev/null 2>&1

tables=${LFDRR_TABLES:-1 2} # which tables to run
if [[ " $tables " == *" 1 "* ]]; then
echo "### Table 1: DRR generation time (ms, mean ± sd over the renders after the first)"
echo
echo "| DRR | RC (serial ray cast) | LF (serial light field) | PRC (parallel ray cast) | PLF (parallel light field) | plastimatch exact | PLF speed-up vs PRC / vs RC | LF PSNR (dB, min over 5 poses) | slab |"
echo "|---|---|---|---|---|---|---|---|---|"
for case in 256 512; do
  if [ "$case" = 512 ]; then ct="$data/chest_ct_dicom"; pct="$work/chest_dicom.mha"; sp=0.8; size=409.6;
  else ct="$data/chest_ct_1p5mm.nii.gz"; pct="$ct"; sp=1.0; size=256; fi
  "$lfdrr" geometry --sad 1000 --sid 1500 --detector ${case}x${case} --spacing $sp --ct "$ct" -o "$work/g.json" >/dev/null
  iso=$("$py" -c "import json,sys; print(' '.join('%.6f' % v for v in json.load(open(sys.argv[1]))['isocenter']))" "$work/g.json")
  "$lfdrr" slab --ct "$ct" --geometry "$work/g.json" -o "$work/slab.nrrd" >"$work/slab.log"
  slabinfo=$(sed -E 's/.*slab ([0-9x ]+) \(([0-9.]+ MiB)\) computed in ([0-9.]+ s).*/\1, \2, \3/' "$work/slab.log")
  pose=${poses[0]}
  "$lfdrr" drr --ct "$ct" --geometry "$work/g.json" --pose "$pose" --serial --repeat 6 -o "$work/rc.mha" >"$work/rc.log"
  "$lfdrr" drr --ct "$ct" --geometry "$work/g.json" --pose "$pose" --repeat 11 -o "$work/prc.mha" >"$work/prc.log"
  "$lfdrr" drr --slab "$work/slab.nrrd" --geometry "$work/g.json" --pose "$pose" --serial --repeat 51 -o "$work/lf.mha" >"$work/lf.log"
  "$lfdrr" drr --slab "$work/slab.nrrd" --geometry "$work/g.json" --pose "$pose" --repeat 201 -o "$work/plf.mha" >"$work/plf.log"
  read -r rc rcsd < <(times "$work/rc.log"); read -r lf lfsd < <(times "$work/lf.log")
  read -r prc prcsd < <(times "$work/prc.log"); read -r plf plfsd < <(times "$work/plf.log")
  pm=$(for k in 1 2 3 4 5; do plastimatch drr -i exact -r "$case $case" -z "$size $size" --sad 1000 --sid 1500 \
         --nrm "0 -1 0" -o "$iso" -t raw -O "$work/pm_" "$pct" 2>&1 | awk '/Total time/ {print $3 * 1000}'; done |
       awk '{s+=$1; q+=$1*$1; n++} END {m=s/n; printf "%.1f ± %.1f", m, sqrt(q/n-m*m)}')
  worst=100
  for p in "${poses[@]}"; do
    "$lfdrr" drr --ct "$ct" --geometry "$work/g.json" --pose "$p" -o "$work/rcp.mha" >/dev/null
    "$lfdrr" drr --slab "$work/slab.nrrd" --geometry "$work/g.json" --pose "$p" -o "$work/lfp.mha" >/dev/null
    v=$(psnr "$work/rcp.mha" "$work/lfp.mha"); worst=$(echo "if ($v < $worst) $v else $worst" | bc -l)
  done
  printf "| %s² | %.1f ± %.1f | %.2f ± %.2f | %.1f ± %.1f | %.3f ± %.3f | %s | %.0f× / %.0f× | %.1f | %s |\n" "$case" \
    "$rc" "$rcsd" "$lf" "$lfsd" "$prc" "$prcsd" "$plf" "$plfsd" "$pm" "$(echo "$prc / $plf" | bc -l)" \
    "$(echo "$rc / $plf" | bc -l)" "$worst" "$slabinfo"
done

fi

if [[ " $tables " == *" 2 "* ]]; then
echo
echo "### Table 2: light-slab computation time, chest_ct_1p5mm.nii.gz, 256² detector at 1 mm, ±5 mm / 5°"
echo
echo "| focal × image | samples | memory (MiB) | min (s) | max (s) | mean (s) | PSNR at gantry 0 (dB: min / mean over 5 poses) |"
echo "|---|---|---|---|---|---|---|"
ct="$data/chest_ct_1p5mm.nii.gz"
for g in 0 45 90; do
  "$lfdrr" geometry --sad 1000 --sid 1500 --gantry $g --detector 256x256 --spacing 1 --ct "$ct" -o "$work/g$g.json" >/dev/null
done
for p in "${poses[@]}"; do "$lfdrr" drr --ct "$ct" --geometry "$work/g0.json" --pose "$p" -o "$work/rc_$p.mha" >/dev/null; done
for f in 16 32 64; do
  for i in 128 256; do
    ts=()
    for g in 0 45 90; do
      "$lfdrr" slab --ct "$ct" --geometry "$work/g$g.json" --focal-size ${f}x$f --image-size ${i}x$i -o "$work/s$g.nrrd" >"$work/s.log"
      ts+=("$(sed -E 's/.*computed in ([0-9.]+) s.*/\1/' "$work/s.log")")
      [ $g = 0 ] || rm -f "$work/s$g.nrrd"
    done
    sum=0; lo=1000000; hi=0
    for t in "${ts[@]}"; do sum=$(echo "$sum + $t" | bc -l); lo=$(echo "if ($t < $lo) $t else $lo" | bc -l); hi=$(echo "if ($t > $hi) $t else $hi" | bc -l); done
    ps=(); for p in "${poses[@]}"; do
      "$lfdrr" drr --slab "$work/s0.nrrd" --geometry "$work/g0.json" --pose "$p" -o "$work/lfp.mha" >/dev/null
      ps+=("$(psnr "$work/rc_$p.mha" "$work/lfp.mha")")
    done
    pmin=$(printf "%s\n" "${ps[@]}" | sort -g | head -1); pmean=$(printf "%s\n" "${ps[@]}" | awk '{s+=$1} END {printf "%.1f", s/NR}')
    printf "| %s² × %s² | %d | %d | %.2f | %.2f | %.2f | %s / %s |\n" $f $i $((f * f * i * i)) $((f * f * i * i * 4 / 1048576)) \
      "$lo" "$hi" "$(echo "$sum / 3" | bc -l)" "$pmin" "$pmean"
    rm -f "$work/s0.nrrd"
  done
done
fi
