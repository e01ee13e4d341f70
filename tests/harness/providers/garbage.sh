#!/bin/sh
# garbage.sh REQUEST OUT: exits 0 but writes a result that is not JSON.
printf 'not json {' > "$2/result.json"
