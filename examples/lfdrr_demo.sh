#!/usr/bin/env bash
# The demo: the built-in phantom, an AP and a lateral geometry, and their DRRs as PNG, with the times.
#   bash examples/lfdrr_demo.sh [path/to/lfdrr] [output folder]
set -euo pipefail
lfdrr=$(realpath "${1:-build/bin/lfdrr}")
out=${2:-demo}
mkdir -p "$out"
cd "$out"
"$lfdrr" phantom --size 160 -o phantom.mha
"$lfdrr" geometry --sad 1000 --sid 1500 --gantry 0 --detector 384x384 --spacing 1.4 --ct phantom.mha -o ap.json
"$lfdrr" geometry --sad 1000 --sid 1500 --gantry 90 --detector 384x384 --spacing 1.4 --ct phantom.mha -o lateral.json
"$lfdrr" drr --ct phantom.mha --geometry ap.json -o drr_ap.png --repeat 5
"$lfdrr" drr --ct phantom.mha --geometry lateral.json -o drr_lateral.png --repeat 5
"$lfdrr" drr --ct phantom.mha --geometry ap.json --serial -o drr_ap_serial.mha --repeat 3
# 2D-3D registration: AP and lateral radiographs at a known pose, a light slab per view, and MI + light field from
# the nominal pose. Two views: one alone sees the depth only through magnification, which the tool reports (weak,
# exit status 4).
pose=2.5,-1.5,3,-2,1.5,3.5
for view in ap:0 lateral:90; do
  name=${view%%:*}
  "$lfdrr" geometry --sad 1000 --sid 1500 --gantry "${view##*:}" --detector 192x192 --spacing 2 --ct phantom.mha \
    -o "xray_$name.json"
  "$lfdrr" slab --ct phantom.mha --geometry "xray_$name.json" --focal-size 16x16 --image-size 256x256 -o "slab_$name.nrrd"
  "$lfdrr" drr --ct phantom.mha --geometry "xray_$name.json" --pose $pose -o "xray_$name.mha"
done
"$lfdrr" register --xray xray_ap.mha xray_lateral.mha --geometry xray_ap.json xray_lateral.json \
  --slab slab_ap.nrrd slab_lateral.nrrd --metric mi --true-pose $pose -o registration.json \
  --drr-out registered_drr.png registered_drr_lateral.png --overlay overlay.png overlay_lateral.png
# Pictures with VTK, off-screen (under a virtual X server when there is no display): the scene of the registration
# (CT at the true pose, source, slab planes, detector, rays) and the similarity curves (the paper's Figures 5-8).
vtk=()
if [ -z "${DISPLAY:-}" ]; then
  vtk=(xvfb-run -a -s "-screen 0 1280x1024x24")
fi
"${vtk[@]}" "$lfdrr" show-geometry --ct phantom.mha --geometry xray_ap.json --slab slab_ap.nrrd --pose $pose -o scene.png
"${vtk[@]}" "$lfdrr" similarity --ct phantom.mha --geometry xray_ap.json --slabs 8x8x128x128 --steps 17 \
  -o curves.csv --plot curves.png >/dev/null
echo "demo images: $(pwd)/drr_ap.png $(pwd)/drr_lateral.png $(pwd)/overlay.png $(pwd)/scene.png $(pwd)/curves.png"
