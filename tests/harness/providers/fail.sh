#!/bin/sh
# fail.sh: fails the way a model does when it is misconfigured.
echo "loading the video model" >&2
echo "error: weights not found at /nowhere/model.safetensors" >&2
exit 3
