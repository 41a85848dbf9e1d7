#!/usr/bin/env bash
# Registration benchmarks (issue 4, the paper's Table 3): lfdrr evaluate with 20 seeded poses and 2 on the
# box boundary, 256^2 radiographs rendered by lfdrr and by plastimatch, MI and CC, light field, light field
# with ray-cast correction, and ray cast.
#   bash benchmark/run_registration_benchmarks.sh [build folder] [volumes...]
set -euo pipefail
build=$(realpath "${1:-build}")
shift || true
data=$(realpath "${LFDRR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
lfdrr="${LFDRR:-$build/bin/lfdrr}"
[ -x "$lfdrr" ] || lfdrr="$build/examples/lfdrr" # a build from before the tool moved to apps/
volumes=("${@:-chest_ct_1p5mm.nii.gz}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores; threads: $(nproc)"
for v in "${volumes[@]}"; do
  echo
  echo "#### $v: 256² radiographs at 1 mm, SAD 1000, SID 1500, AP, ±5 mm / ±5°, slab 32² × 512²"
  echo
  "$lfdrr" geometry --sad 1000 --sid 1500 --detector 256x256 --spacing 1 --ct "$data/$v" -o "$work/g.json" >/dev/null
  "$lfdrr" slab --ct "$data/$v" --geometry "$work/g.json" --image-size 512x512 -o "$work/slab.nrrd" | sed 's/^/    /'
  "$lfdrr" evaluate --ct "$data/$v" --geometry "$work/g.json" --slab "$work/slab.nrrd" --poses 20 --seed 1 \
    --methods lf,lfc,rc -o "$work/table.md" --csv "$work/table.csv" >/dev/null
  cat "$work/table.md"
done
