#!/bin/sh
# ok.sh REQUEST OUT: a provider that works. Copies the request into OUT and
# appends a line to the file named by the request's "counter", so that a test
# can count how often it really ran.
set -e
counter=$(sed -n 's/.*"counter": *"\([^"]*\)".*/\1/p' "$1")
echo ran >> "$counter"
cp "$1" "$2/result.json"
