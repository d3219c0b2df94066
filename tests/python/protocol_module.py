#!/usr/bin/env python3
"""protocol_module.py - a module for the protocol test (tests/python/run_tests.py):
what the package makes of the server's answers, written as JSON lines to
OUT for the test to check.

1. A hello whose rate contradicts the scenario's entry (20 Hz against 10):
   the server's refusal, as marie.ServerError.
2. Then a proper hello, subscribing pose, status, events, pmc and truth; at tick 0
   a segment with acceleration 0, which the cart refuses (VCART_E_INVALID),
   and a valid one after it; at tick 1 what came back in `refused`.
3. At tick 10 (1 s), the drive axes' registers and ground truth against
   the pose: the encoders counted the distance the estimate says, the
   cart is where it says.
4. The end: its reason, after the last tick.

usage: protocol_module.py OUT
"""

import json
import sys

import marie


def main() -> int:
    out = open(sys.argv[1], "w")

    def say(**kw: object) -> None:
        out.write(json.dumps(kw) + "\n")
        out.flush()

    try:
        marie.connect(rate=20)
        say(step="contradicting hello", error=None)
    except marie.ServerError as e:
        say(step="contradicting hello", code=e.code, error=e.error)
    m = marie.connect(subscribe=["pose", "status", "events", "pmc", "truth"])
    w = m.welcome
    first = w.sensors[0].mount if w.sensors else None
    say(step="welcome", name=w.name, robot=w.robot, rate=w.rate, vcart_period=w.vcart_period,
        pmc_sample_period=w.pmc_sample_period, sensors=len(w.sensors), outline=len(w.outline),
        max_speed=w.limits.get("max_speed"), first_mount=[first.x, first.y] if first else None)
    last = None
    for tick in m.ticks():
        last = tick
        if tick.seq == 0:
            m.bicycle(length=1.0, velocity=0.5, acceleration=0.0)
            m.bicycle(length=1.0, velocity=0.5, acceleration=0.5)
        elif tick.seq == 1:
            say(step="refused", refused=[[r.index, r.call, r.code, r.error] for r in tick.refused])
        elif tick.seq == 10:
            p = m.estimate()
            say(step="registers", x=p.x, theta=p.theta, true_x=m.truth().x, left=m.pmc.read_position(0),
                right=m.pmc.read_position(1), remaining=m.get_state().remaining,
                active=m.get_state().segment_active)
    say(step="end", reason=m.end.reason if m.end else None, time=m.end.time if m.end else None,
        last_seq=last.seq if last else None)
    m.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
