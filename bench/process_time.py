#!/usr/bin/env python3
# Runs a command and prints its user and system CPU time and its wall time in seconds, to the
# microsecond (GNU time's %U and %S are in hundredths): `process_time.py CMD [ARGS...]`.
import os
import sys
import time

if len(sys.argv) < 2:
    sys.exit("usage: process_time.py CMD [ARGS...]")
start = time.monotonic()
pid = os.fork()
if pid == 0:
    os.execvp(sys.argv[1], sys.argv[1:])
_, status, usage = os.wait4(pid, 0)
wall = time.monotonic() - start
print(f"{usage.ru_utime:.6f} {usage.ru_stime:.6f} {wall:.6f}")
sys.exit(os.waitstatus_to_exitcode(status))
