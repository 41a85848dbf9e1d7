#!/usr/bin/env bash
# The demo: the built-in phantom, an AP and a lateral geometry, and their DRRs as PNG, with the times.
#   bash examples/lfdrr_demo.sh [path/to/lfdrr] [output folder]
set -euo pipefail
lfdrr=$(realpath "${1:-build/examples/lfdrr}")
out=${2:-demo}
mkdir -p "$out"
cd "$out"
"$lfdrr" phantom --size 160 -o phantom.mha
"$lfdrr" geometry --sad 1000 --sid 1500 --gantry 0 --detector 384x384 --spacing 1.4 --ct phantom.mha -o ap.json
"$lfdrr" geometry --sad 1000 --sid 1500 --gantry 90 --detector 384x384 --spacing 1.4 --ct phantom.mha -o lateral.json
"$lfdrr" drr --ct phantom.mha --geometry ap.json -o drr_ap.png --repeat 5
"$lfdrr" drr --ct phantom.mha --geometry lateral.json -o drr_lateral.png --repeat 5
"$lfdrr" drr --ct phantom.mha --geometry ap.json --serial -o drr_ap_serial.mha --repeat 3
echo "demo images: $(pwd)/drr_ap.png $(pwd)/drr_lateral.png"
