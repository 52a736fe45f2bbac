#!/usr/bin/env bash
# mhg-xr at headset size on the headless runtime and Mesa lavapipe: two 1440x1584 eyes, a
# 100K-Gaussian built-in scene served by a real mhg-server on loopback, 600 frames. Prints
# mhg-xr's summary (p50/p99 per stage, CPU and GPU) and keeps the frame log.
#   tests/bench/xr_client_bench.sh [BUILD_DIR]   (FRAMES, GAUSSIANS, VIEW, RATE, RASTER, OUT override)
set -euo pipefail
build="$(cd "${1:-build}" && pwd)"
frames="${FRAMES:-600}"
gaussians="${GAUSSIANS:-100000}"
view="${VIEW:-1440x1584}"
out="${OUT:-$(mktemp -d)}"
mkdir -p "$out"
"$build/server/mhg-server" --scene robot_arm --gaussians "$gaussians" --sh-degree 3 --fit-steps 300 \
  --cache "$out/cache" --listen 127.0.0.1:0 > "$out/server.out" 2> "$out/server.err" &
server=$!
trap 'kill $server 2> /dev/null || true' EXIT
for _ in $(seq 1 600); do
  grep -q "listening on" "$out/server.out" && break
  sleep 0.5
done
address="$(sed -n 's/^listening on //p' "$out/server.out")"
[ -n "$address" ] || { echo "mhg-server did not start: $(cat "$out/server.err")" >&2; exit 1; }
echo "server $address: $gaussians Gaussians; mhg-xr: two ${view} eyes, $frames frames, ${RASTER:-auto} raster"
XR_RUNTIME_JSON="$build/client_xr/runtime/mhg_xr_runtime.json" MHG_XR_VIEW_SIZE="$view" MHG_XR_RATE_HZ="${RATE:-90}" \
  "$build/client_xr/mhg-xr" --server "$address" --frames "$frames" --raster "${RASTER:-auto}" \
  --frame-log "$out/frames.jsonl" 2> "$out/xr.err"
grep "frames: " "$out/xr.err" | sed 's/.*frames: //'
echo "frame log: $out/frames.jsonl"
