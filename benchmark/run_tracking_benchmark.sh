#!/bin/bash
# The tracking benchmark (docs/BENCHMARKS.md, "Tracking a cine"): a cine of the chest CT, AP + lateral detectors of
# SIZE^2 pixels over the same field (256: 1.5 mm pixels, 1 mm at the isocenter; 512: 0.75 mm), default slabs, N
# frames at 15 frames/s of breathing (1.5 sin(2 pi t / 4 s) mm superior-inferior, tz: 3 mm from peak to peak), drift
# (0.05 mm a frame in tx), a sudden 3 mm shift in ty from frame 10 on and seeded rotation jitter (+/- 0.2 deg).
# RADIOGRAPHS: exact (our exact ray cast, line integrals) or detector (plastimatch's exact DRR through the detector
# model of test/lfdrrDetectorSimulator.h, detector intensities: benchmark/lfdrrTrackingCine). Tracked with 2 threads
# with both views, then with the AP view alone; each frame's mTRE, the frames to recover from the shift and a table
# row by benchmark/tracking_mtre.py; the two views once more through --stream. Frames and slabs already in WORK_DIR for the same N and SIZE are reused.
# Usage: benchmark/run_tracking_benchmark.sh BUILD_DIR CT WORK_DIR [N [SIZE [RADIOGRAPHS]]] [track options...]
set -e
BUILD=$(realpath "$1"); CT=$(realpath "$2"); WORK=$3; shift 3
N=20; SIZE=256; KIND=exact # each taken where given before the first option
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then N=$1; shift; fi
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then SIZE=$1; shift; fi
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then KIND=$1; shift; fi
HERE=$(dirname "$(realpath "$0")")
L=${LFDRR:-$BUILD/bin/lfdrr}
CINE=${LFDRR_CINE:-$BUILD/benchmark/lfdrrTrackingCine}
PY=${PYTHON:-/usr/bin/python3}
SPACING=$("$PY" -c "print(1.5 * 256 / $SIZE)")
mkdir -p "$WORK" && cd "$WORK"
"$PY" - "$N" <<'PY' > poses.csv
import math, random, sys
n = int(sys.argv[1]); r = random.Random(29)
for k in range(n):
    t = k / 15.0
    p = [0.05 * k, 3.0 if k >= 10 else 0.0, 1.5 * math.sin(2 * math.pi * t / 4.0)] + [r.uniform(-0.2, 0.2) for _ in range(3)]
    print(",".join("%.4f" % v for v in p))
PY
for g in 0 90; do
  [ -f g$g.json ] || $L geometry --gantry $g --detector ${SIZE}x$SIZE --spacing "$SPACING" --ct "$CT" -o g$g.json
  [ -f s$g.nrrd ] || $L slab --ct "$CT" --geometry g$g.json --image-size ${SIZE}x$SIZE --threads 2 -o s$g.nrrd
done
TYPE=line-integral
if [ "$KIND" = detector ]; then
  TYPE=intensity
  if [ "$(ls v0 2>/dev/null | wc -l)" != "$N" ] || [ "$(ls v90 2>/dev/null | wc -l)" != "$N" ]; then
    rm -rf cine v0 v90
    "$CINE" --ct "$CT" --poses poses.csv --geometry g0.json --geometry g90.json -o cine
    mv cine/v0 v0 && mv cine/v1 v90 && rmdir cine
  fi
else
  for g in 0 90; do
    if [ "$(ls v$g 2>/dev/null | wc -l)" != "$N" ]; then
      rm -rf v$g && mkdir -p v$g
      k=0
      while read -r p; do
        $L drr --ct "$CT" --geometry g$g.json --pose "$p" --threads 2 -o v$g/f$(printf %03d $k).mha > /dev/null
        k=$((k + 1))
      done < poses.csv
    fi
  done
fi
# Threads that wait by sleeping, not spinning: on a machine others share, a spinning thread that lost its core
# made the frames 10 times slower (docs/BENCHMARKS.md, "Tracking a cine").
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
echo "load before: $(cat /proc/loadavg) (OMP_WAIT_POLICY=$OMP_WAIT_POLICY)"
$L track --xray v0 --geometry g0.json --slab s0.nrrd --xray v90 --geometry g90.json --slab s90.nrrd --threads 2 \
  --xray-type $TYPE "$@" -o track2.csv > track2.out 2> track2.err || true
$L track --xray v0 --geometry g0.json --slab s0.nrrd --threads 2 --xray-type $TYPE "$@" -o track1.csv \
  > track1.out 2> track1.err || true
# The same frame sets through --stream (one line a frame set, the paths tab-separated): the same rows but the times.
paste <(ls -d v0/*) <(ls -d v90/*) | $L track --stream --geometry g0.json --slab s0.nrrd --geometry g90.json \
  --slab s90.nrrd --threads 2 --xray-type $TYPE "$@" > stream.csv 2> stream.err || true
if cmp -s <(cut -d, -f1-7,9- track2.csv) <(cut -d, -f1-7,9- stream.csv); then
  echo "--stream: the same rows as the folders"
else
  echo "--stream: rows differ from the folders'"
fi
echo "load after: $(cat /proc/loadavg)"
"$PY" "$HERE/tracking_mtre.py" poses.csv track2.csv track2.out "AP + lateral, $SIZE², $KIND"
"$PY" "$HERE/tracking_mtre.py" poses.csv track1.csv track1.out "AP alone, $SIZE², $KIND"
