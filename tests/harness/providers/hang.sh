#!/bin/sh
# hang.sh PIDFILE: never finishes. Its child ignores SIGTERM, so only the
# SIGKILL to the whole process group ends it; the child's pid is appended to
# PIDFILE so that a test can check it is gone.
sh -c 'trap "" TERM; exec sleep 60' &
echo $! >> "$1"
sleep 60
