#!/usr/bin/python3
"""pty_test.py - `marie repl` on a pseudo-terminal, as a user meets it.

Checks that TAB completes a command ("ti" -> "time") and a sensor name
("front" -> "front_range"), that a double TAB lists the robots ("cart1
cart2"), that a bad line prints its message and the session goes on, that
the up arrow recalls the line before, and that the history file
(MARIE_HISTORY) holds the lines typed, in order.

usage: pty_test.py MARIE WORLD HISTORY_FILE
"""
import os
import pty
import select
import sys
import time

marie, world, history = sys.argv[1:4]
if os.path.exists(history):
    os.remove(history)

pid, fd = pty.fork()
if pid == 0:
    os.environ["MARIE_HISTORY"] = history
    os.environ["TERM"] = "xterm"
    os.execv(marie, [marie, "repl", world])

seen = b""


def expect(what, timeout=60):
    """Reads until what has appeared after everything expected before."""
    global seen
    end = time.time() + timeout
    while what not in seen:
        left = end - time.time()
        if left <= 0:
            sys.exit("pty_test: no %r on the terminal; it showed:\n%r" % (what, seen))
        r, _, _ = select.select([fd], [], [], left)
        if r:
            try:
                chunk = os.read(fd, 4096)
            except OSError:
                chunk = b""
            if not chunk:
                sys.exit("pty_test: the session ended before %r; it showed:\n%r" % (what, seen))
            seen += chunk
    seen = seen[seen.index(what) + len(what):]


def send(keys):
    os.write(fd, keys)


expect(b"marie> ")
# A command completed by TAB, then run: "ti" alone is no command, so the
# time printed shows the completion (the terminal redraws the line, so
# what it shows of the line itself is not compared).
send(b"ti\t\r")
expect(b"t 0.000000 s, physics step 0.001 s")
expect(b"marie> ")
# A bad line: its message names the argument and the form, the session goes on.
send(b"place cart1 x 0 0\r")
expect(b"place: X 'x' is not a number (place ROBOT X Y YAW: m m degrees)")
expect(b"marie> ")
# Robot names: two candidates, listed by a second TAB; a sensor name completed.
send(b"read ca\t\t")
expect(b"cart1")
expect(b"cart2")
send(b"1 front\t\r")
expect(b"cart1/front_range (ideal)")
expect(b"marie> ")
# The up arrow recalls the last line; run again, it prints again.
send(b"\x1b[A")
expect(b"read cart1 front_range")
send(b"\r")
expect(b"cart1/front_range (ideal)")
expect(b"marie> ")
send(b"quit\r")

_, status = os.waitpid(pid, 0)
if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
    sys.exit("pty_test: marie repl ended with status %d" % status)
with open(history, encoding="utf-8", errors="replace") as f:
    text = f.read()
lines = [l for l in text.splitlines() if l and not l.startswith("_HiStOrY")]
# libedit's history file escapes blanks as \040.
lines = [l.replace("\\040", " ") for l in lines]
want = ["time", "place cart1 x 0 0", "read cart1 front_range", "read cart1 front_range", "quit"]
if lines != want:
    sys.exit("pty_test: history file %s holds %r, expected %r" % (history, lines, want))
print("pty_test: completion, history and a bad line: ok")
