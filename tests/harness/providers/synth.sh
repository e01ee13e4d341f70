#!/bin/sh
# synth.sh GDBENCH REQUEST OUT: a generator provider for the tests:
# `gdbench demo synth` of the request's object and task (small, unrendered).
# The profile, strength and seed come from the request, else from $PROFILE,
# $STRENGTH and $FIRST_SEED + the request's "attempt".
set -e
gdbench=$1 request=$2 out=$3
field() { sed -n "s/.*\"$1\": *\"\{0,1\}\([^\",}]*\).*/\1/p" "$request"; }
seed=$(field seed)
[ -n "$seed" ] || seed=$((${FIRST_SEED:-0} + $(field attempt)))
profile=$(field profile)
strength=$(field strength)
exec "$gdbench" demo synth --object "$(field object)" --task "$(field task)" \
  --profile "${profile:-${PROFILE:-clean}}" --strength "${strength:-${STRENGTH:-1}}" \
  --seed "$seed" --frames 6 --grasp-frame 4 --no-render --out "$out"
