#!/usr/bin/env python3
"""straight_module.py - a module for the fault test (tests/python/run_tests.py):
drives its cart straight ahead at 0.5 m/s and, at its tick number HANG,
writes its pid and that tick's times to MARKER and stops answering (it
sleeps), so that the test can kill it with SIGKILL while the run waits for
its reply at a known simulated time.

usage: straight_module.py MARKER HANG
"""

import os
import sys
import time

import marie


def main() -> int:
    marker, hang = sys.argv[1], int(sys.argv[2])
    with marie.connect() as m:
        for tick in m.ticks():
            if tick.seq == 0:
                m.bicycle(length=100.0, velocity=0.5, acceleration=0.5)
            if tick.seq == hang:
                tmp = marker + ".tmp"
                with open(tmp, "w") as f:
                    f.write(f"{os.getpid()} {tick.seq} {tick.tick!r} {tick.now!r}\n")
                os.rename(tmp, marker)
                time.sleep(600)  # the test kills the process in this sleep
    return 0


if __name__ == "__main__":
    sys.exit(main())
