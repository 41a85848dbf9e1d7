#!/bin/bash
# The tracking benchmark (docs/BENCHMARKS.md, "Tracking a cine"): a cine of the 1.5 mm chest, AP + lateral 256x256
# detectors (1.5 mm pixels, 1 mm at the isocenter), default slabs, N frames at 15 frames/s of breathing
# (1.5 sin(2 pi t / 4 s) mm superior-inferior, tz), drift (0.05 mm a frame in tx), a sudden 3 mm shift in ty from
# frame 10 on and seeded rotation jitter (+/- 0.2 deg), ray cast exactly; tracked with 2 threads, each frame's mTRE
# by benchmark/tracking_mtre.py.
# Usage: benchmark/run_tracking_benchmark.sh BUILD_DIR CT WORK_DIR [N] [track options...]
set -e
BUILD=$(realpath "$1"); CT=$(realpath "$2"); WORK=$3; N=${4:-20}; shift 4 || shift $#
HERE=$(dirname "$(realpath "$0")")
L=$BUILD/bin/lfdrr
mkdir -p "$WORK" && cd "$WORK"
python3 - "$N" <<'PY' > poses.csv
import math, random, sys
n = int(sys.argv[1]); r = random.Random(29)
for k in range(n):
    t = k / 15.0
    p = [0.05 * k, 3.0 if k >= 10 else 0.0, 1.5 * math.sin(2 * math.pi * t / 4.0)] + [r.uniform(-0.2, 0.2) for _ in range(3)]
    print(",".join("%.4f" % v for v in p))
PY
for g in 0 90; do
  [ -f g$g.json ] || $L geometry --gantry $g --detector 256x256 --spacing 1.5 --ct "$CT" -o g$g.json
  [ -f s$g.nrrd ] || $L slab --ct "$CT" --geometry g$g.json --threads 2 -o s$g.nrrd
  rm -rf v$g && mkdir -p v$g
  k=0
  while read -r p; do
    $L drr --ct "$CT" --geometry g$g.json --pose "$p" --threads 2 -o v$g/f$(printf %03d $k).mha > /dev/null
    k=$((k + 1))
  done < poses.csv
done
uptime
$L track --xray v0 --geometry g0.json --slab s0.nrrd --xray v90 --geometry g90.json --slab s90.nrrd --threads 2 \
  "$@" -o track.csv
uptime
"${PYTHON:-/usr/bin/python3}" "$HERE/tracking_mtre.py" poses.csv track.csv
