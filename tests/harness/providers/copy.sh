#!/bin/sh
# copy.sh FROM OUT: a provider standing in for a model whose output was made
# beforehand: copies FROM's contents into OUT.
set -e
cp -R "$1"/. "$2"/
