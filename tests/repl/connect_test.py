#!/usr/bin/env python3
"""connect_test.py - `marie repl --connect` on a `marie serve --console`.

usage: connect_test.py MARIE DRIVE_MODULE WORK

Each case serves a scenario with --console on an ipc:// socket file and
drives it: a script given to `marie repl --connect` must print, byte for
byte, what the same script prints with `marie repl SCENARIO` (same
interpreter, same instance state), its errors and exit status included;
quit, a failing line or the end of the script end the served run, whose
folder then holds its summary.json. With a module of the scenario driving
the cart (tests/serve/drive_module.c: 0.5 m/s, a stop of 0.5 m/s^2 from
the first 10 Hz tick at x >= 1 m), a console's `step 6` goes on in
lockstep: 61 exchanges (ticks at 0, 0.1, ..., 6 s) and the cart at rest
1 m + 0.25 m of braking on, within a tick's travel. The messages of the
protocol are then sent by hand (pyzmq): a second console is refused, bad
messages get the error reply, a command sent while a line runs is refused,
and the run goes on. On a pseudo-terminal, TAB completes a command and a
sensor mounted over the connection (the names the server sends after
each line).
"""
import json
import os
import pty
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time

MARIE, DRIVE, WORK = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])

WORLD = """name: open
materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6,
             friction: 0.9, color: [0.6, 0.6, 0.6]}
floor: {extent: [[-5, -5], [20, 5]], material: concrete}
robots:
  - {name: cart1, type: marie, pose: [0, 0, 0]}
"""

# A script only: cart1 on a 2 m segment at 0.5 m/s from t = 0.
PLAIN = """world: open.yaml
duration: 20
sensors: {log: false}
robots:
  cart1:
    script:
      - {at: 0, bicycle: {length: 2, velocity: 0.5, acceleration: 0.25, curvature: 0}}
"""

MODULE = """world: open.yaml
duration: 20
sensors: {log: false}
modules:
  - name: drive
    command: [%s, --stop-at, "1.0"]
    rate: 10
    latency: 0
    on_fault: end
"""

# Events, a bad line, a refused placement, a mount seen by `sensors`, a
# reading, a run to an event, the cart's state.
SCRIPT = """truth cart1
log on
step 2.5
status cart1
bogus 1
place cart1 nowhere 0 0
mount cart1 probe ideal 0.5 0 0.2 90
sensors cart1
step 0.2
read cart1 probe
run until event segment_complete
truth cart1
quit
step 1
"""

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL: " + what)


def write(name, text):
    with open(os.path.join(WORK, name), "w") as f:
        f.write(text)


def endpoint(name):
    """An ipc:// endpoint for a socket file of at most 107 bytes."""
    path = os.path.join(WORK, name + ".sock")
    if len(path) > 100:
        path = os.path.join(tempfile.mkdtemp(prefix="marie-console-"), name + ".sock")
    return "ipc://" + path


def serve(scenario, out, ep):
    err = open(os.path.join(WORK, out + ".serve.err"), "w")
    return subprocess.Popen([MARIE, "serve", scenario, "--console", "--quiet", "--endpoint", ep,
                             "--out", out], cwd=WORK, stderr=err)


def repl(args, script):
    p = subprocess.run([MARIE, "repl"] + args, cwd=WORK, input=script.encode(),
                       capture_output=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def finished(server, out):
    """The server's exit status, its stderr and summary.json, once it ends."""
    rc = server.wait(timeout=120)
    with open(os.path.join(WORK, out + ".serve.err")) as f:
        err = f.read()
    path = os.path.join(WORK, out, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else None
    return rc, err, summary


def same_as_local(name, scenario, args, want_rc, want_time):
    ep = endpoint(name)
    server = serve(scenario, name, ep)
    remote = repl(["--connect", ep] + args, SCRIPT)
    local = repl([scenario] + args, SCRIPT)
    rc, err, summary = finished(server, name)
    if want_time is None:  # the time of the last `truth`
        want_time = float(re.findall(r"cart1 at t ([0-9.]+) s", remote[1].decode())[-1])
    check(remote[0] == local[0] == want_rc,
          "%s: exit status %d remote, %d local, want %d" % (name, remote[0], local[0], want_rc))
    check(remote[1] == local[1], "%s: stdout differs from the local session's" % name)
    check(remote[2] == local[2], "%s: stderr differs from the local session's:\n%s\n--\n%s"
          % (name, remote[2].decode(), local[2].decode()))
    check(rc == 0, "%s: marie serve exited %d: %s" % (name, rc, err))
    check(summary is not None and summary["status"] == "completed" and
          abs(summary["sim_time"] - want_time) < 1e-9,
          "%s: summary.json %s, want completed at t = %g s" % (name, summary, want_time))
    return remote


def test_scripts():
    # --keep-going: the bad lines are said and the session goes on to quit.
    r = same_as_local("keep", "plain.yaml", ["--keep-going"], 2, None)
    out = r[1].decode()
    check(re.search(r"^event 0\.000000 cart1 script", out, re.M) is not None,
          "keep: no script event printed by `log on`: " + out[:300])
    check(" probe " in out, "keep: the mounted sensor is not listed")
    check(r[2].decode().startswith("marie repl: line 5: repl: 'bogus' is no command"),
          "keep: stderr: " + r[2].decode())
    # The segment (2 m) ends with the cart near x = 2 m.
    m = re.findall(r"cart1 at t ([0-9.]+) s: x ([0-9.]+) m", out)
    check(len(m) == 2 and abs(float(m[1][1]) - 2.0) < 0.05,
          "keep: cart1 not near x = 2 m at the segment's end: %s" % m)
    # Without it, the first failing line ends the console and the run.
    same_as_local("stop", "plain.yaml", [], 2, 2.5)


def test_lockstep():
    ep = endpoint("lock")
    server = serve("module.yaml", "lock", ep)
    rc_r, out, err_r = repl(["--connect", ep], "step 6\ntruth cart1\nquit\n")
    rc, err, summary = finished(server, "lock")
    text = out.decode()
    check(rc_r == 0 and rc == 0, "lock: exit status %d (repl), %d (serve): %s %s" %
          (rc_r, rc, err_r.decode(), err))
    check("61 exchanges with 1 module" in err, "lock: not 61 exchanges: " + err)
    m = re.search(r"cart1 at t 6\.000000 s: x ([0-9.]+) m", text)
    check(m is not None and 1.2 < float(m.group(1)) < 1.4,
          "lock: cart1 not at rest near x = 1.25 m: " + text)
    check(summary is not None and abs(summary["sim_time"] - 6) < 1e-9,
          "lock: summary.json: %s" % summary)


def test_terminal():
    ep = endpoint("tty")
    server = serve("plain.yaml", "tty", ep)
    pid, fd = pty.fork()
    if pid == 0:
        os.environ["MARIE_HISTORY"] = os.path.join(WORK, "tty.history")
        os.environ["TERM"] = "xterm"
        os.execv(MARIE, [MARIE, "repl", "--connect", ep])
    seen = [b""]

    def expect(what):
        end = time.time() + 60
        while what not in seen[0]:
            r, _, _ = select.select([fd], [], [], max(0, end - time.time()))
            chunk = b""
            if r:
                try:
                    chunk = os.read(fd, 4096)
                except OSError:
                    pass
            if not chunk:
                check(False, "tty: no %r on the terminal; it showed %r" % (what, seen[0]))
                return False
            seen[0] += chunk
        seen[0] = seen[0][seen[0].index(what) + len(what):]
        return True

    ok = expect(b"marie repl on plain.yaml") and expect(b"marie> ")
    for keys, want in [(b"mount cart1 probe ideal 0.5 0 0.2 90\r", b"mounted in slot"),
                       (b"step 0.2\r", b""),
                       (b"read cart1 pro\t\r", b"cart1/probe (ideal)"),
                       (b"ti\t\r", b"t 0.200000 s, physics step 0.001 s")]:
        if ok:
            os.write(fd, keys)
            ok = expect(want) and expect(b"marie> ")
    os.write(fd, b"quit\r")
    _, status = os.waitpid(pid, 0)
    check(os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, "tty: status %d" % status)
    rc, err, summary = finished(server, "tty")
    check(rc == 0 and summary is not None and abs(summary["sim_time"] - 0.2) < 1e-9,
          "tty: serve %d, summary.json %s" % (rc, summary))


def test_messages():
    try:
        import zmq
    except ImportError:
        print("no pyzmq: the messages by hand are left out")
        return
    ep = endpoint("raw")
    server = serve("module.yaml", "raw", ep)
    ctx = zmq.Context()

    def dealer():
        s = ctx.socket(zmq.DEALER)
        s.setsockopt(zmq.LINGER, 1000)
        s.setsockopt(zmq.RCVTIMEO, 30000)
        s.connect(ep)
        return s

    def ask(s, text):
        s.send(text.encode() if isinstance(text, str) else text)
        return json.loads(s.recv())

    con = dealer()
    w = ask(con, '{"v":1,"type":"console"}')
    check(w["type"] == "console_welcome" and w["time"] == 0 and w["duration"] == 20,
          "raw: welcome: %s" % w)
    check("step" in w["commands"] and "set_filter" in w["pmc_calls"] and
          w["robots"][0]["name"] == "cart1" and "sonar23" in w["robots"][0]["sensors"],
          "raw: welcome's names: %s" % w)
    other = dealer()
    e = ask(other, '{"v":1,"type":"console"}')
    check(e["type"] == "error" and e["code"] == "refused" and "one at a time" in e["error"],
          "raw: a second console: %s" % e)
    e = ask(other, '{"v":1,"type":"command","line":"step 1"}')
    check(e["type"] == "error" and e["code"] == "unexpected", "raw: another's command: %s" % e)
    for bad, code in [("not json", "malformed"),
                      ('{"v":1,"type":"command"}', "invalid"),
                      ('{"v":1,"type":"command","line":"step 1\\nstep 2"}', "invalid"),
                      ('{"v":1,"type":"command","line":"%s"}' % ("x" * 5000), "invalid"),
                      (b"x" * 70000, "oversized"),
                      ('{"v":1,"type":"reply","seq":0}', "unexpected")]:
        e = ask(con, bad)
        check(e["type"] == "error" and e["code"] == code,
              "raw: %.40s: %s, want %s" % (bad, e, code))
    o = ask(con, '{"v":1,"type":"command","line":"bogus"}')
    check(o["type"] == "output" and o["status"] == 2 and "'bogus' is no command" in o["error"],
          "raw: a bad line: %s" % o)
    # A command while the line runs (its modules exchanging) is refused;
    # the line's output follows.
    con.send(b'{"v":1,"type":"command","line":"step 2"}')
    con.send(b'{"v":1,"type":"command","line":"step 1"}')
    e, o = json.loads(con.recv()), json.loads(con.recv())
    check(e["type"] == "error" and e["code"] == "unexpected" and "line runs" in e["error"],
          "raw: a command during a step: %s" % e)
    check(o["type"] == "output" and o["status"] == 0 and o["time"] == 2 and o["end"] is None,
          "raw: the step's output: %s" % o)
    o = ask(con, '{"v":1,"type":"command","line":"quit"}')
    check(o["type"] == "output" and o["quit"] is True, "raw: quit: %s" % o)
    rc, err, summary = finished(server, "raw")
    check(rc == 0 and "21 exchanges with 1 module" in err, "raw: serve: %d %s" % (rc, err))
    check(summary is not None and summary["sim_time"] == 2, "raw: summary.json: %s" % summary)
    con.close()
    other.close()
    ctx.term()


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    write("open.yaml", WORLD)
    write("plain.yaml", PLAIN)
    write("module.yaml", MODULE % json.dumps(DRIVE))
    test_scripts()
    test_lockstep()
    test_terminal()
    test_messages()
    if failures:
        print("%d failure(s)" % len(failures))
        return 1
    print("all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
