#!/usr/bin/env bash
# Runs the paper suites of benchmarks/paper/ at the shared data's scale and
# writes each table in Markdown and LaTeX, and the ablation figures as SVG
# and PNG, under out/paper/ (README "Paper tables"), afresh. Needs
# ../shared/data beside the checkout and a built gdbench (scripts/build.sh).
# About 20 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
gdbench=${GDBENCH:-build/bin/gdbench}
out=out/paper
rm -rf "$out" out/dexmv
mkdir -p "$out"

# Table II's imported row: the heuristic's grasps on the same objects,
# exported and re-imported (no other method's outputs exist for them).
"$gdbench" run benchmarks/paper/table2_dex.yaml --out "$out/heuristic" \
  methods='[heuristic-palm-facing]' > /dev/null
"$gdbench" export-plans "$out/heuristic" --out "$out/heuristic-plans.jsonl"

run() {  # suite, run folder, layout, report options
  "$gdbench" run "benchmarks/paper/$1.yaml" --out "$out/$2" > /dev/null
  "$gdbench" report "$out/$2" --layout "$3" --format tex --n --ci > "$out/$2.tex"
  "$gdbench" report "$out/$2" --layout "$3" --n --ci "${@:4}" > "$out/$2.md"
  echo "== $2 ($3)"; cat "$out/$2.md"
}
run table1_taskgrasp table1 taskgrasp
run table2_dex table2 dex
run ablation_components ablation ablation --figure "$out/ablation.svg" --figure "$out/ablation.png"
run ablation_generators generators generators --figure "$out/generators.svg" \
  --figure "$out/generators.png"

# graspdreamer on the real DexMV recording.
"$gdbench" demo import-dexmv ../shared/data/real_demos/dexmv_mustard/relocate_mustard_example_seq \
  --object ycb/006_mustard_bottle --task "pick up" --part body \
  --instruction "Pick up the mustard bottle to move it." \
  --out "out/dexmv/ycb/006_mustard_bottle/pick up" > /dev/null
"$gdbench" run benchmarks/paper/dexmv_mustard.yaml --out "$out/dexmv" > "$out/dexmv.md"
echo "== dexmv"; cat "$out/dexmv.md"
