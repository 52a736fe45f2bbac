#!/bin/sh
# The hierarchy's initialisation from the ground-truth motion of the built-in scenes, seeds 1-3:
# mhg-synth (20K Gaussians, 100x100), mhg-train --stages init --deform-source gt, mhg-eval --bundle
# per node (as served) and per Gaussian. Usage: tests/bench/hierarchy_init_gt.sh [BUILD_DIR]
set -eu
build=${1:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
score() {  # mIoU, PSNR, nodes, layers and per-part IoU from mhg-eval --json
  python3 -c "import json,sys; j=json.load(sys.stdin); print('%.3f %.2f %d %d' % (j['miou'], j['psnr'], j['nodes'], j['layers']), ' '.join('%.2f' % p['iou'] for p in j['parts']))"
}
for scene in robot_arm pendulum; do
  for seed in 1 2 3; do
    data=$work/$scene$seed out=$work/$scene${seed}_out
    "$build/tools/synth/mhg-synth" --scene $scene --seed $seed --width 100 --height 100 --out "$data" >/dev/null 2>&1
    start=$(date +%s.%N)
    "$build/server/train/mhg-train" --data "$data" --out "$out" --stages init --deform-source gt >/dev/null 2>&1
    seconds=$(python3 -c "import time; print('%.1f' % (time.time() - $start))")
    node=$("$build/server/train/mhg-eval" --bundle "$out/bundle" --split test --json 2>/dev/null | score)
    gauss=$("$build/server/train/mhg-eval" --bundle "$out/bundle" --split test --json --motion per-gaussian 2>/dev/null | score)
    echo "$scene seed $seed: ${seconds} s; per node (mIoU PSNR nodes layers, IoU per true part) $node; per Gaussian $gauss"
  done
done
