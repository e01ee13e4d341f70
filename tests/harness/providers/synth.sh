#!/bin/sh
# synth.sh GDBENCH REQUEST OUT: a generator provider for the verification test:
# `gdbench demo synth` with the request's object, task, profile, strength and
# seed (small frames, so the test stays fast).
set -e
gdbench=$1 request=$2 out=$3
field() { sed -n "s/.*\"$1\": *\"\{0,1\}\([^\",}]*\).*/\1/p" "$request"; }
exec "$gdbench" demo synth --object "$(field object)" --task "$(field task)" \
  --profile "$(field profile)" --strength "$(field strength)" --seed "$(field seed)" \
  --frames 6 --grasp-frame 4 --no-render --out "$out"
