#!/usr/bin/env bash
# Renders the figures of docs/rendering.md into docs/images/ afresh: the same
# task across hands (graspdreamer on the mini mug), TaskGrasp's figure (the
# heuristic's grasp and its top-3 matched candidates on the mini hammer's
# scan) and a TaskGrasp object without a mesh, drawn as its scan. Needs a
# built gdbench (scripts/build.sh); under a minute on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
gdbench=${GDBENCH:-build/bin/gdbench}
out=out/doc_figures
rm -rf "$out"
mkdir -p "$out"
render='{enabled: true, width: 480, height: 360, cameras: [front, iso]}'

cat >"$out/across.yaml" <<YAML
suite: doc-figures-across-hands
benchmarks: [{name: mini, split: mini, objects: [mini-mug]}]
hands: [allegro, robotiq-2f85, shadow]
methods: [graspdreamer]
render: $render
YAML
"$gdbench" run "$out/across.yaml" --out "$out/across" >/dev/null
"$gdbench" figures "$out/across" --camera iso >/dev/null
cp "$out/across/renders/figures/mini-mug_drink_graspdreamer_full_clean.png" docs/images/across_hands.png

cat >"$out/taskgrasp.yaml" <<YAML
suite: doc-figures-taskgrasp
benchmarks: [{name: mini-taskgrasp, split: t/0, objects: [002_hammer], protocol: jaw-lift-shake}]
hands: [robotiq-2f85]
methods: [heuristic-palm-facing]
render: $render
YAML
"$gdbench" run "$out/taskgrasp.yaml" --out "$out/taskgrasp" >/dev/null
cp "$out"/taskgrasp/renders/*/iso_matches.png docs/images/taskgrasp_matches.png

# The same tree with its meshes removed, as TaskGrasp ships its objects.
cp -r "$out/taskgrasp/inputs/mini-taskgrasp" "$out/scans-only"
find "$out/scans-only" -name 'mesh*' -delete
cat >"$out/cloud.yaml" <<YAML
suite: doc-figures-cloud
benchmarks: [{name: taskgrasp, root: $PWD/$out/scans-only, split: t/0, objects: [002_hammer]}]
hands: [robotiq-2f85]
methods: [random-candidate]
render: $render
YAML
"$gdbench" run "$out/cloud.yaml" --out "$out/cloud" >/dev/null
cp "$out"/cloud/renders/*/iso.png docs/images/taskgrasp_scan_view.png
echo "wrote docs/images/across_hands.png, taskgrasp_matches.png, taskgrasp_scan_view.png"
