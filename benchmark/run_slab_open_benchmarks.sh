#!/usr/bin/env bash
# Whole-process times of `lfdrr drr --slab` and `lfdrr register --slab` with a 256 MiB and a 1 GiB slab, with the
# page cache warm and cold, and the proportional set size of four registrations at once on the 1 GiB slab
# (docs/BENCHMARKS.md, "Slabs that open in milliseconds").
#
# usage: benchmark/run_slab_open_benchmarks.sh BUILD_DIR CT WORK_DIR [LFDRR]
#   CT: a CT volume (the figures use the 1.5 mm chest); WORK_DIR keeps the slabs between runs.
#   LFDRR: the tool to time (default BUILD_DIR/bin/lfdrr), so that another build can be timed on the same files.
# Cold runs drop the page cache (root only: /proc/sys/vm/drop_caches); they are skipped otherwise.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd)
ct=$2
work=$3
lfdrr=${4:-$build/bin/lfdrr}
mkdir -p "$work"
cd "$work"

# An AP geometry of 256^2 1 mm pixels through the CT's centre, and a radiograph of a known pose.
[ -f g256.json ] || "$lfdrr" geometry --ct "$ct" --detector 256x256 --spacing 1 -o g256.json
[ -f xray.mha ] || "$lfdrr" drr --ct "$ct" --geometry g256.json --pose 2,-1.5,1,1.5,-1,2 -o xray.mha >/dev/null
[ -f slab256.nrrd ] || "$lfdrr" slab --ct "$ct" --geometry g256.json --focal-size 32x32 --image-size 256x256 -o slab256.nrrd
[ -f slab512.nrrd ] || "$lfdrr" slab --ct "$ct" --geometry g256.json --focal-size 32x32 --image-size 512x512 -o slab512.nrrd

cold() { [ "$(id -u)" = 0 ] && sync && echo 3 >/proc/sys/vm/drop_caches; }
# Prints "whole-process seconds, user, system, peak RSS (MB), the tool's last line" for one run.
timed() {
  /usr/bin/time -f "%e %U %S %M" -o time.txt "$@" >out.txt 2>&1 || { cat out.txt; exit 1; }
  read -r e u s m <time.txt
  printf '%s s (user %s, sys %s, peak RSS %d MB) | %s\n' "$e" "$u" "$s" $((m / 1024)) "$(tail -1 out.txt)"
}

for slab in slab256.nrrd slab512.nrrd; do
  drr=("$lfdrr" drr --slab "$slab" --geometry g256.json --pose 1,2,-1,2,-1,1 -o drr.mha)
  reg=("$lfdrr" register --xray xray.mha --geometry g256.json --slab "$slab" -o reg.json)
  echo "== $slab ($(du -m "$slab" | cut -f1) MB)"
  "${drr[@]}" >/dev/null
  for run in 1 2 3 4 5; do echo "drr warm:      $(timed "${drr[@]}")"; done
  for run in 1 2 3 4 5; do echo "register warm: $(timed "${reg[@]}")"; done
  if [ "$(id -u)" = 0 ]; then
    for run in 1 2 3; do cold; echo "drr cold:      $(timed "${drr[@]}")"; done
    for run in 1 2 3; do cold; echo "register cold: $(timed "${reg[@]}")"; done
  fi
done

echo "== four registrations at once on slab512.nrrd, page cache warm"
"$lfdrr" drr --slab slab512.nrrd --geometry g256.json -o drr.mha >/dev/null
/usr/bin/python3 "$here/concurrent_pss.py" 4 "$lfdrr" register --xray xray.mha --geometry g256.json \
  --slab slab512.nrrd -o 'reg{k}.json'
