#!/usr/bin/env bash
# Prints deploy/k8s/scene.yaml for another scene: NAME (a DNS label) and the server's scene
# arguments, e.g.
#   deploy/k8s/new-scene.sh lego --model=/models/lego > lego.yaml
# then add NAME.mhg.example.org to ingress.yaml's hosts and rules.
set -euo pipefail
if [ $# -lt 2 ] || ! [[ "$1" =~ ^[a-z0-9]([-a-z0-9]*[a-z0-9])?$ ]]; then
  echo "usage: $0 NAME SCENE-ARGS... (NAME: lower-case letters, digits and -)" >&2
  exit 2
fi
name="$1"
shift
args=""
for a in "$@"; do args+="            - $a\n"; done
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sed -e "s/robot-arm/$name/g" "$here/scene.yaml" |
  awk -v args="$args" '/^            - --scene=robot_arm$/ { printf "%s", args; next } { print }'
