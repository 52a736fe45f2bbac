#!/usr/bin/env bash
# The main job: build mhg, serve the built-in robot arm with mhg-server, drive it with a short
# mhg-ctl session that selects, freezes, offsets, scales and time-warps nodes (printing after
# each edit which nodes moved and by how much), then show it in the desktop client: a window
# when a display exists, else headless frames, edited by a command script, in a folder.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
build="${MHG_BUILD_DIR:-$root/build}"
server_bin="$build/server/mhg-server"
ctl_bin="$build/tools/ctl/mhg-ctl"
desktop_bin="$build/client_desktop/mhg-desktop"
cache="${MHG_CACHE_DIR:-$build/demo-cache}"
python=/usr/bin/python3

log="$(mktemp -d)"
cleanup() {
  [ -n "${server_pid:-}" ] && kill -INT "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null || true
  rm -rf "$log"
}
trap cleanup EXIT

step() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

step "starting mhg-server on the built-in robot_arm (networks fitted once, cached in $cache)"
"$server_bin" --scene robot_arm --seed 1 --cache "$cache" --listen 127.0.0.1:0 >"$log/out" 2>"$log/err" &
server_pid=$!
for _ in $(seq 600); do
  grep -q '^listening on ' "$log/out" 2>/dev/null && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$log/err" >&2; exit 1; }
  sleep 0.2
done
addr="$(sed -n 's/^listening on //p' "$log/out")"
grep -E 'fit done|loaded fitted' "$log/err" | sed 's/^.*\] //' || true
ctl() { "$ctl_bin" --server "$addr" --client demo "$@"; }

# Where each node's anchor (the centroid of its Gaussians) is at scene time $at, as
# "id x y z" lines: the global transform x -> R x + t applied to the anchor.
at=0.35
snapshot() { ctl frame --time "$at" --json | "$python" -c '
import json, sys
anchors = {int(l.split()[0]): list(map(float, l.split()[2:])) for l in open(sys.argv[1])}
for n in json.load(sys.stdin)["nodes"]:
    (w, x, y, z), t, p = n["global"]["q"], n["global"]["t"], anchors[n["id"]]
    u = [y * p[2] - z * p[1], z * p[0] - x * p[2], x * p[1] - y * p[0]]
    uu = [y * u[2] - z * u[1], z * u[0] - x * u[2], x * u[1] - y * u[0]]
    print(n["id"], *(p[i] + 2 * (w * u[i] + uu[i]) + t[i] for i in range(3)))' "$names"; }
# Which nodes moved between two snapshots.
changes() { "$python" - "$1" "$2" "$names" "$at" <<'PY'
import sys
a = {l.split()[0]: list(map(float, l.split()[1:])) for l in open(sys.argv[1])}
b = {l.split()[0]: list(map(float, l.split()[1:])) for l in open(sys.argv[2])}
names = {l.split()[0]: l.split()[1] for l in open(sys.argv[3])}
moved = []
for k in a:
    d = sum((x - y) ** 2 for x, y in zip(a[k], b[k])) ** 0.5
    moved.append("%s %s" % (names[k], ("moved %.3f" % d) if d > 5e-4 else "still"))
print("   anchors at t=%s: " % sys.argv[4] + "; ".join(moved))
PY
}
names="$log/names"
ctl nodes --json | "$python" -c '
import json, sys
for n in json.load(sys.stdin)["nodes"]:
    print(n["id"], n["name"], *n["anchor"])' >"$names"

edit() {  # edit DESCRIPTION -- mhg-ctl arguments
  local what="$1"; shift
  snapshot >"$log/before"
  local v; v="$(ctl "$@")"
  snapshot >"$log/after"
  step "$what  ->  $v"
  changes "$log/before" "$log/after"
}

step "scene"
ctl info
ctl nodes
step "streaming: 90 frames a second for one second"
ctl watch --seconds 1 --rate 90 >/dev/null

edit "select layer 3, node 3 (link3) for client 'demo'" select --layer 3 --node 3
edit "freeze link3 (rest): its MLP is off; link4 and the fingers ride along with it" freeze 3 --mode rest
edit "scale link2: twice its rotation; everything above it follows" scale 2 --rot 2
edit "offset link4: turn its local rotation by 0.6 rad about z" offset 4 --rot 0,0,0.6
edit "time-warp finger_left: double speed, delayed by 0.1" timewarp 5 --speed 2 --delay 0.1
edit "freeze finger_right in hold: it keeps its current pose" freeze 6 --mode hold
step "the control state every client sees"
ctl state
edit "reset every node" reset

frames="${MHG_DEMO_FRAMES_DIR:-$build/demo-frames}"
cat >"$log/script" <<'EOF_SCRIPT'
# frame  command (mhg-ctl's words)
0   select --layer 3 --node 3
8   freeze 3 --mode hold
16  offset 4 --rot 0,0,0.8
24  timewarp 5 --speed 3
32  reset
EOF_SCRIPT
if [ -n "${DISPLAY:-}" ] && [ -z "${MHG_DEMO_HEADLESS:-}" ]; then
  step "desktop client: a window on $DISPLAY (drag to orbit, click a part to select it; close it to finish)"
  "$desktop_bin" --server "$addr" --client demo-desktop || echo "mhg-desktop exited with $?"
else
  step "desktop client, headless (no display): 40 frames with a command script, into $frames"
  sed 's/^/   /' "$log/script"
  rm -rf "$frames"
  "$desktop_bin" --server "$addr" --client demo-desktop --headless --frames 40 --width 960 --height 540 \
    --script "$log/script" --out "$frames" | grep -E '^frame|frame_00(00|08|16|24|32|39)' | sed 's/^/   /'
  echo "   $(ls "$frames" | wc -l) PNG frames written to $frames"
fi
step "stopping the server"
kill -INT "$server_pid"
wait "$server_pid" || true
server_pid=""
tail -2 "$log/err" | sed 's/^.*\] //'
