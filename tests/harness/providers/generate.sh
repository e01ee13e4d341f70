#!/bin/sh
# generate.sh REQUEST OUT: a video generator that shows the wrong part (the
# blade) on attempts before the request's "right_from" and the handle after.
set -e
attempt=$(sed -n 's/.*"attempt": *\([0-9]*\).*/\1/p' "$1")
right_from=$(sed -n 's/.*"right_from": *\([0-9]*\).*/\1/p' "$1")
if [ "$attempt" -ge "$right_from" ]; then part=handle; else part=blade; fi
echo "$part" > "$2/grasped_part.txt"
