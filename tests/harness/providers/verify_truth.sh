#!/bin/sh
# verify_truth.sh REQUEST OUT: a verifier provider for the tests, standing in
# for a VLM: it accepts a synthetic bundle unless the generator's own record
# (synthetic_truth.json, which no real verifier has) says it hallucinated.
set -e
bundle=$(sed -n 's/.*"bundle": *"\([^"]*\)".*/\1/p' "$1")
if grep -q '"hallucinated": true' "$bundle/synthetic_truth.json"; then
  echo '{"accepted": false, "reason": "the hand holds another part"}' > "$2/verdict.json"
else
  echo '{"accepted": true, "reason": "the hand holds the task part"}' > "$2/verdict.json"
fi
