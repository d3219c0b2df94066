"""run_tests.py - the Python client (python/) and its modules, end to end
(the ctest tests python_*; tests/CMakeLists.txt registers them).

usage: python3 run_tests.py TEST --marie EXE --source DIR [--plugin SO]

TEST is one of:
  unit     the package's own tests (python/tests), with NumPy and with
           NumPy hidden;
  types    mypy --strict over the package and the SBC module;
  protocol what the package makes of the server's answers, end to end,
           with marie run starting the module (ipc) and with marie serve
           waiting for one started by hand (tcp on loopback): a hello
           contradicting the scenario refused (ServerError), the welcome,
           a call the cart refuses back in the next tick, the PMC
           registers against the pose, the end;
  plugin   the SBC module (with NumPy and without) and the SBC plugin it
           mirrors (examples/sbc, --plugin) for 120 s among the boxes:
           the same log.csv byte for byte, the same decisions in events.csv;
  repeat   the SBC module (examples/sbc_module) in the hall with 20 boxes
           for 20 s, twice: log.csv, events.csv and sensors.jsonl byte for
           byte the same;
  kill     a module killed with SIGKILL while the run waits for its reply:
           the module_fault event at that tick's time, the cart braked by
           its board (stopped within a braking distance), and the run ending
           as the entry's on_fault says (continue: to the duration; end:
           failed at the fault);
  sbc      the SBC module driven into a dead end stops short of the end
           wall between half its clearance plus one step of its arc check
           and half its clearance plus a blocked arc's free length, on
           ground truth, touching nothing;
  install  pip install --no-build-isolation of python/ with no index, into
           a virtual environment (with Debian's system packages) and into a
           --prefix folder; the installed package imported, typed (py.typed)
           and driving a run.

It runs with the interpreter that CMake found able to import zmq; the
modules marie starts find that same interpreter first on PATH (as
python3), and the package on PYTHONPATH (the source's python/), except in
`install`, where it is the installed one.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence

HERE = os.path.dirname(os.path.abspath(__file__))


class Failure(Exception):
    pass


def check(cond: bool, what: str) -> None:
    if not cond:
        raise Failure(what)
    print(f"ok: {what}")


class Env:
    """A scratch folder, and the environment of the runs made in it."""

    def __init__(self, marie: str, source: str) -> None:
        self.marie = os.path.abspath(marie)
        self.source = os.path.abspath(source)
        self.tmp = tempfile.mkdtemp(prefix="marie-python.")
        self.plugin: Optional[str] = None
        self.bin = os.path.join(self.tmp, "bin")
        os.mkdir(self.bin)
        os.symlink(sys.executable, os.path.join(self.bin, "python3"))
        self.use_python(self.bin, os.path.join(self.source, "python"))

    def use_python(self, bindir: str, pythonpath: Optional[str]) -> None:
        """Modules run by `python3` find bindir's first on PATH; the package
        is found on pythonpath (None: only where that python has it
        installed)."""
        env = dict(os.environ)
        env.pop("MARIE_PATH", None)
        env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        if pythonpath:
            env["PYTHONPATH"] = pythonpath
        else:
            env.pop("PYTHONPATH", None)
        self.env = env

    def close(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)

    def scenario(self, example: str, name: str, edits: Sequence[tuple] = (), extra: Sequence[str] = ()) -> str:
        """A copy of examples/EXAMPLE/NAME in a folder of its own, with the
        files it names beside it, each (old, new) of edits applied to its
        text (each must match once)."""
        src = os.path.join(self.source, "examples", example)
        dst = tempfile.mkdtemp(prefix="scenario.", dir=self.tmp)
        with open(os.path.join(src, name)) as f:
            text = f.read()
        for old, new in edits:
            if text.count(old) != 1:
                raise Failure(f"{example}/{name}: '{old}' is not in it once")
            text = text.replace(old, new)
        with open(os.path.join(dst, name), "w") as f:
            f.write(text)
        for extra_file in extra:
            shutil.copy2(os.path.join(self.source, extra_file), dst)
        return os.path.join(dst, name)

    def run(self, scenario: str, out: str, expect: Optional[int] = 0, timeout: float = 600) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [self.marie, "run", scenario, "--out", out],
            env=self.env, capture_output=True, text=True, timeout=timeout,
        )
        sys.stdout.write(p.stderr)
        if expect is not None and p.returncode != expect:
            for f in sorted(os.listdir(out)) if os.path.isdir(out) else []:
                if f.endswith(".stderr") or f == "modules":
                    show = os.path.join(out, f)
                    for g in [show] if os.path.isfile(show) else [os.path.join(show, x) for x in os.listdir(show)]:
                        print(f"--- {g}\n{open(g).read()}")
            raise Failure(f"marie run {scenario}: exit status {p.returncode}, expected {expect}")
        return p


def rows(path: str) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def events(out: str) -> List[Dict[str, str]]:
    return rows(os.path.join(out, "events.csv"))


def summary(out: str) -> dict:
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


# --- unit -------------------------------------------------------------------


def test_unit(e: Env) -> None:
    tests = os.path.join(e.source, "python", "tests")
    for hidden in ("0", "1"):
        env = dict(e.env, MARIE_TEST_NO_NUMPY=hidden)
        p = subprocess.run([sys.executable, "-m", "unittest", "discover", "-v", "-s", tests],
                           env=env, capture_output=True, text=True)
        sys.stdout.write(p.stderr)
        check(p.returncode == 0, f"the package's unit tests pass {'without' if hidden == '1' else 'with'} NumPy")


# --- repeat -----------------------------------------------------------------


def test_repeat(e: Env) -> None:
    world = os.path.join(e.source, "examples", "sbc", "hall_boxes.yaml")
    sc = e.scenario("sbc_module", "sbc_module.yaml", [
        ("world: ../sbc/hall_boxes.yaml", f"world: {world}"),
        ("duration: 120", "duration: 20"),
        ("sensors: {log: false}   # no sensors.jsonl", "sensors: {log: true}"),
    ], ["examples/sbc_module/sbc_module.py"])
    outs = [os.path.join(e.tmp, f"repeat{i}") for i in (1, 2)]
    for out in outs:
        e.run(sc, out)
    s = summary(outs[0])
    print(f"summary: {json.dumps(s)[:400]}")
    ev = events(outs[0])
    sbc = [r for r in ev if r["detail"].startswith("module 'sbc': sbc: ")]
    check(any("24 sonars; avoidance on; seed 1" in r["detail"] for r in ev),
          "the module ran: its set-up is in events.csv")
    log = rows(os.path.join(outs[0], "log.csv"))
    driven = sum(math.hypot(float(b["x"]) - float(a["x"]), float(b["y"]) - float(a["y"]))
                 for a, b in zip(log, log[1:]))
    print(f"the cart drove {driven:.2f} m in 20 s; {len(sbc)} sbc events")
    check(driven > 3.0, "the module drove the cart (more than 3 m in 20 s)")
    for name in ("log.csv", "events.csv", "sensors.jsonl"):
        a = open(os.path.join(outs[0], name), "rb").read()
        b = open(os.path.join(outs[1], name), "rb").read()
        check(len(a) > 0 and a == b, f"{name}: both runs the same {len(a)} bytes")


# --- plugin -----------------------------------------------------------------


def test_plugin(e: Env) -> None:
    if not e.plugin:
        raise Failure("plugin: no --plugin given (the SBC plugin built from examples/sbc/sbc.c)")
    world = os.path.join(e.source, "examples", "sbc", "hall_boxes.yaml")
    outs = {}
    # The whole 120 s: the SBC is blocked once and backs off, near the end.
    sc = e.scenario("sbc", "sbc.yaml", [
        ("world: hall_boxes.yaml", f"world: {world}"),
        ("plugin: ./libsbc.so", f"plugin: {e.plugin}"),
    ])
    outs["the plugin"] = os.path.join(e.tmp, "plugin")
    e.run(sc, outs["the plugin"])
    for numpy in (True, False):
        script = os.path.join(e.source, "examples", "sbc_module", "sbc_module.py")
        first = script if numpy else f"python3, {os.path.join(HERE, 'no_numpy.py')}, {script}"
        sc = e.scenario("sbc_module", "sbc_module.yaml", [
            ("world: ../sbc/hall_boxes.yaml", f"world: {world}"),
            ("command: [./sbc_module.py,", f"command: [{first},"),
        ])
        what = f"the module {'with' if numpy else 'without'} NumPy"
        outs[what] = os.path.join(e.tmp, "numpy" if numpy else "no_numpy")
        e.run(sc, outs[what])
    ref = open(os.path.join(outs["the plugin"], "log.csv"), "rb").read()
    for what, out in list(outs.items())[1:]:
        log = open(os.path.join(out, "log.csv"), "rb").read()
        check(len(ref) > 0 and log == ref,
              f"log.csv of {what}: {len(log)} bytes, the same as the plugin's {len(ref)}")
    # The decisions, told in events.csv under the plugin's kind or as the module's log.
    said = []
    for what, out in outs.items():
        said.append([(r["t"], r["detail"].replace("module 'sbc': sbc: ", ""))
                     for r in events(out) if r["event"] in ("sbc", "module")])
    print("\n".join(f"  {t} {d}" for t, d in said[0]))
    check(len(said[0]) >= 3 and said[0] == said[1] == said[2],
          f"the same {len(said[0])} decisions at the same times in events.csv")


# --- kill -------------------------------------------------------------------

KILL_SCENARIO = """# A module that hangs at its tick HANG and is killed there (run_tests.py kill).
world: {world}
duration: 12
seed: 1
log: {{rate: 100}}
sensors: {{log: false}}
modules:
  - name: straight
    command: [python3, {module}, {marker}, {hang}]
    rate: 10
    timeout: 300
    on_fault: {on_fault}
"""

BRAKE = 0.5**2 / (2 * 3.69)  # m: 0.5 m/s braked at the board's 3.69 m/s^2 (docs/vcart.md)


def killed_run(e: Env, on_fault: str, hang: int) -> tuple:
    """A run whose module hangs at its tick HANG and is killed there: its
    folder, that tick's reply time (s) and marie's exit status."""
    marker = os.path.join(e.tmp, f"marker-{on_fault}")
    sc = os.path.join(e.tmp, f"kill-{on_fault}.yaml")
    with open(sc, "w") as f:
        f.write(KILL_SCENARIO.format(world=os.path.join(e.source, "examples", "sbc_module", "dead_end_world.yaml"),
                                     module=os.path.join(HERE, "straight_module.py"), marker=marker,
                                     hang=hang, on_fault=on_fault))
    out = os.path.join(e.tmp, f"kill-{on_fault}")
    p = subprocess.Popen([e.marie, "run", sc, "--out", out], env=e.env,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 120
    while not os.path.exists(marker):
        if p.poll() is not None or time.monotonic() > deadline:
            p.kill()
            print(p.communicate()[0])
            raise Failure(f"the module never reached its tick {hang}")
        time.sleep(0.01)
    pid, seq, tick, now = open(marker).read().split()
    os.kill(int(pid), signal.SIGKILL)
    print(f"killed module pid {pid} at its tick {seq} (tick {tick} s, now {now} s)")
    output = p.communicate(timeout=120)[0]
    print(output)
    return out, float(now), p.returncode


def test_kill(e: Env) -> None:
    hang = 40  # tick 4.0 s: the cart cruises at 0.5 m/s (reached after 1 s)
    for on_fault in ("continue", "end"):
        out, now, rc = killed_run(e, on_fault, hang)
        if on_fault == "continue":
            check(rc == 0, f"continue: marie run exits with 0 (got {rc})")
        else:
            check(rc != 0, f"end: marie run exits with a failure status (got {rc})")
        ev = events(out)
        faults = [r for r in ev if r["event"] == "module_fault"]
        print("\n".join(f"  {r}" for r in faults))
        check(len(faults) == 1, f"{on_fault}: one module_fault event")
        f = faults[0]
        check(abs(float(f["t"]) - now) < 1e-6, f"{on_fault}: the fault at the tick's reply time, {now} s")
        check("straight" in f["detail"] and "signal 9" in f["detail"],
              f"{on_fault}: the event names the module and SIGKILL: {f['detail']}")
        log = [r for r in rows(os.path.join(out, "log.csv"))]
        at = min(log, key=lambda r: abs(float(r["t"]) - now))
        s = summary(out)
        if on_fault == "continue":
            check(abs(float(at["v"]) - 0.5) < 0.02, f"cruising at the fault: v = {float(at['v']):.4f} m/s")
            last = log[-1]
            travel = float(last["x"]) - float(at["x"])
            print(f"travel after the fault {travel:.4f} m; braking distance {BRAKE:.4f} m; final v {float(last['v']):.5f} m/s")
            check(abs(float(last["v"])) < 1e-3, "the cart braked to a stop")
            check(BRAKE - 0.005 <= travel <= BRAKE + 0.02,
                  f"stopped {travel:.4f} m past the fault: the board's braking distance {BRAKE:.4f} m, "
                  f"less 5 mm or plus 20 mm for the last set-point's lead on the cart (one 10 ms cycle "
                  f"at 0.5 m/s) and the cart's lag behind its set-points")
            check(abs(float(last["t"]) - 12) < 0.02, f"continue: the run went on to its duration ({last['t']} s)")
            print(f"summary: {json.dumps(s)[:300]}")
        else:
            check(float(log[-1]["t"]) <= now + 1e-6, f"end: the run stopped at the fault ({log[-1]['t']} s)")
            text = json.dumps(s)
            check("failed" in text and "straight" in text, "end: summary.json says failed, naming the module")


# --- types ------------------------------------------------------------------


def test_types(e: Env) -> None:
    paths = [os.path.join(e.source, "python", "marie"),
             os.path.join(e.source, "examples", "sbc_module", "sbc_module.py")]
    env = dict(e.env, MYPYPATH=os.path.join(e.source, "python"))
    p = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir",
                        os.path.join(e.tmp, "mypy-cache")] + paths,
                       env=env, capture_output=True, text=True)
    print(p.stdout, p.stderr)
    check(p.returncode == 0, "mypy --strict finds nothing in the package and the SBC module")


# --- protocol ---------------------------------------------------------------

PROTOCOL_SCENARIO = """# What the package makes of the server's answers (run_tests.py protocol).
world: {world}
duration: 3
seed: 1
log: {{rate: 50}}
sensors: {{log: false}}
modules:
  - name: probe
{command}    rate: 10
"""

# Encoder counts per metre of a drive wheel: 2000 counts a motor turn, 16
# motor turns a wheel turn, a wheel of 0.10 m radius (worlds/robots/marie.yaml).
COUNTS_PER_M = 2000 * 16 / (2 * math.pi * 0.10)


def free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_protocol(e: Env) -> None:
    world = os.path.join(e.source, "examples", "sbc_module", "dead_end_world.yaml")
    module = os.path.join(HERE, "protocol_module.py")
    # marie run starts the module, on the default ipc:// endpoint.
    result = os.path.join(e.tmp, "probe.jsonl")
    sc = os.path.join(e.tmp, "probe.yaml")
    with open(sc, "w") as f:
        f.write(PROTOCOL_SCENARIO.format(world=world, command=f"    command: [python3, {module}, {result}]\n"))
    e.run(sc, os.path.join(e.tmp, "probe"))
    probe_checks(result)
    ev = events(os.path.join(e.tmp, "probe"))
    check(any(r["event"] == "module" and "truth" in r["detail"] for r in ev),
          "the grant of ground truth is in events.csv")
    # marie serve waits for it on a loopback tcp:// endpoint; it is started
    # by hand, finding the endpoint and its name in its environment.
    result = os.path.join(e.tmp, "probe-tcp.jsonl")
    sc = os.path.join(e.tmp, "probe-tcp.yaml")
    with open(sc, "w") as f:
        f.write(PROTOCOL_SCENARIO.format(world=world, command=""))
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    server = subprocess.Popen([e.marie, "serve", sc, "--out", os.path.join(e.tmp, "probe-tcp"),
                               "--endpoint", endpoint], env=e.env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    client = subprocess.run([sys.executable, module, result], capture_output=True, text=True, timeout=120,
                            env=dict(e.env, MARIE_ENDPOINT=endpoint, MARIE_MODULE="probe"))
    said = server.communicate(timeout=120)[0]
    print(said, client.stdout, client.stderr)
    check(server.returncode == 0 and client.returncode == 0,
          f"marie serve --endpoint {endpoint} and the module started by hand: exit {server.returncode} and "
          f"{client.returncode}")
    check(f"waiting for module probe (robot cart1) at {endpoint}" in said, "marie serve said where it waits")
    probe_checks(result)


def probe_checks(result: str) -> None:
    said = {}
    for line in open(result):
        d = json.loads(line)
        said[d.pop("step")] = d
        print(f"  {line.strip()}")
    h = said["contradicting hello"]
    check(h["code"] == "refused" and "rate" in h["error"],
          f"a hello at 20 Hz against the entry's 10 Hz: ServerError {h['code']}: {h['error']}")
    w = said["welcome"]
    check((w["name"], w["robot"], w["rate"], w["vcart_period"]) == ("probe", "cart1", 10, 0.01),
          "welcomed as probe on cart1 at 10 Hz, the cart's cycle 0.01 s")
    check(w["outline"] >= 3 and (w["max_speed"] or 0) > 0 and w["first_mount"] is not None,
          f"the welcome has the outline ({w['outline']} points), the limits (max_speed "
          f"{w['max_speed']} m/s) and the sensors' mounts in the robot frame ({w['first_mount']})")
    r = said["refused"]["refused"]
    check(len(r) == 1 and r[0][:3] == [0, "bicycle", -1],
          f"the segment with acceleration 0 refused as VCART_E_INVALID (-1), the next one not: {r}")
    g = said["registers"]
    # The valid segment began at t = 0 (latency 0): 1 s at 0.5 m/s^2 is 0.25 m.
    check(0.23 <= g["x"] <= 0.26, f"at 1 s the estimate is {g['x']:.4f} m along (0.25 m by hand)")
    for side in ("left", "right"):
        counts = abs(g[side])
        check(abs(counts - g["x"] * COUNTS_PER_M) <= 0.01 * counts + 20,
              f"{side} drive encoder {g[side]} counts: {g['x']:.4f} m x {COUNTS_PER_M:.1f} counts/m "
              f"= {g['x'] * COUNTS_PER_M:.0f}, within 1%")
    check(abs(g["true_x"] - g["x"]) < 0.005, f"ground truth {g['true_x']:.4f} m, the estimate within 5 mm")
    check(g["active"] and abs(g["remaining"] - (1 - g["x"])) < 0.01,
          f"the segment runs with {g['remaining']:.4f} m left of 1 m")
    end = said["end"]
    check(end["reason"] == "completed" and end["time"] == 3, f"the end: {end}")


# --- sbc --------------------------------------------------------------------


def test_sbc(e: Env) -> None:
    sc = e.scenario("sbc_module", "dead_end.yaml", [], [
        "examples/sbc_module/sbc_module.py", "examples/sbc_module/dead_end_world.yaml"])
    out = os.path.join(e.tmp, "dead_end")
    e.run(sc, out)
    # The geometry: the end wall's face at x = 6 (dead_end_world.yaml); the
    # cart's front at 0.8 m ahead of the rear axle, 0.3 m to either side
    # (worlds/robots/marie.yaml, shape).
    wall, front, half = 6.0, 0.8, 0.3
    # The SBC's figures (sbc_module.py, dead_end.yaml): near the wall it
    # creeps with half its clearance, each segment ending one step of the
    # arc check short of the free length, and backs off once no arc has
    # BLOCKED metres free: it stops between c/2 + STEP and c/2 + BLOCKED
    # short of the echoes. 2 cm more either way for where the echoes put the
    # wall (the sonar's range noise, points spread either side of a
    # transducer's axis) and for the dead reckoning.
    clearance, step, blocked, slack = 0.2, 0.05, 0.10, 0.02
    lo, hi = clearance / 2 + step - slack, clearance / 2 + blocked + slack
    log = rows(os.path.join(out, "log.csv"))

    def gap(r: Dict[str, str]) -> float:
        x, th = float(r["x"]), float(r["theta"])
        return wall - (x + front * math.cos(th) + half * abs(math.sin(th)))

    i = min(range(len(log)), key=lambda k: gap(log[k]))
    closest = log[i]
    print(f"closest: {gap(closest):.4f} m short of the wall at t = {closest['t']} s, "
          f"x = {float(closest['x']):.4f} m, v = {float(closest['v']):.4f} m/s")
    check(float(closest["x"]) > 4.5, "the cart went down the corridor to its end")
    check(lo <= gap(closest) <= hi,
          f"it stopped {gap(closest):.3f} m short of the wall: within [{lo:.2f}, {hi:.2f}] m")
    check(all(float(r["v"]) <= 1e-3 for r in log[i + 1:i + 50]), "then it backed off (1 s)")
    check(max(abs(float(r["y"])) for r in log[:i]) < 0.1, "straight down the corridor (|y| < 0.1 m)")
    check(all(int(r["exceptions"]) == 0 for r in log), "no bumper or following error, ever")
    ev = events(out)
    check(any(r["detail"].startswith("module 'sbc': sbc: blocked") for r in ev),
          "the SBC saw the dead end (its 'blocked' event)")


# --- install ----------------------------------------------------------------


def test_install(e: Env) -> None:
    src = os.path.join(e.tmp, "src")  # a copy: the build leaves build/ and *.egg-info behind
    shutil.copytree(os.path.join(e.source, "python"), src, ignore=shutil.ignore_patterns("__pycache__"))
    # No index, no cache, and no pip configuration of the machine's (no
    # extra places to look for packages): Debian's packages alone.
    env = dict(e.env, PIP_NO_INDEX="1", PIP_NO_CACHE_DIR="1", PIP_DISABLE_PIP_VERSION_CHECK="1",
               PIP_CONFIG_FILE=os.devnull, PIP_ROOT_USER_ACTION="ignore")
    env.pop("PYTHONPATH", None)
    venv = os.path.join(e.tmp, "venv")
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], check=True, env=env)
    vpy = os.path.join(venv, "bin", "python")
    prefix = os.path.join(e.tmp, "prefix")
    for what, cmd in (
        ("a virtual environment", [vpy, "-m", "pip", "install", "--no-build-isolation", "--no-index", src]),
        ("a --prefix folder", [sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-index",
                               "--prefix", prefix, src]),
    ):
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        print(p.stdout[-2000:], p.stderr[-2000:])
        check(p.returncode == 0, f"pip install --no-build-isolation --no-index into {what}")
    probe = ("import marie, os, sys; d = os.path.dirname(marie.__file__); "
             "print(d); print(os.path.isfile(os.path.join(d, 'py.typed'))); print(marie.__version__)")
    # Where the --prefix install put it: PREFIX/lib/pythonX.Y/site-packages,
    # or Debian's PREFIX/local/lib/pythonX.Y/dist-packages.
    found = [os.path.dirname(os.path.join(d, "marie")) for d, dirs, _ in os.walk(prefix) if "marie" in dirs]
    check(len(found) == 1, f"one package folder in the --prefix folder: {found}")
    for python, path, where in ((vpy, None, os.path.join(venv, "lib")), (sys.executable, found[0], found[0])):
        penv = dict(env)
        if path:
            penv["PYTHONPATH"] = path
        p = subprocess.run([python, "-c", probe], env=penv, capture_output=True, text=True, cwd=e.tmp)
        lines = p.stdout.split()
        check(p.returncode == 0 and lines[0].startswith(where) and lines[1] == "True",
              f"the installed package imports from {where}, with py.typed: {p.stdout.strip()} {p.stderr.strip()}")
    # The virtual environment's python drives a run: the dead end, 4 s.
    e.use_python(os.path.join(venv, "bin"), None)
    sc = e.scenario("sbc_module", "dead_end.yaml", [("duration: 20", "duration: 4")], [
        "examples/sbc_module/sbc_module.py", "examples/sbc_module/dead_end_world.yaml"])
    out = os.path.join(e.tmp, "installed_run")
    e.run(sc, out)
    log = rows(os.path.join(out, "log.csv"))
    check(float(log[-1]["x"]) > 1.0, f"the installed package drove the cart: x = {float(log[-1]['x']):.3f} m at 4 s")


TESTS = {"unit": test_unit, "types": test_types, "protocol": test_protocol, "plugin": test_plugin, "repeat": test_repeat, "kill": test_kill,
         "sbc": test_sbc, "install": test_install}


def main(argv: Sequence[str]) -> int:
    ap = argparse.ArgumentParser(description="marie's Python client, end to end")
    ap.add_argument("test", choices=sorted(TESTS))
    ap.add_argument("--marie", required=True, help="the marie program")
    ap.add_argument("--source", required=True, help="the source tree")
    ap.add_argument("--plugin", help="the SBC plugin built from examples/sbc/sbc.c (test plugin)")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder")
    a = ap.parse_args(argv)
    e = Env(a.marie, a.source)
    e.plugin = os.path.abspath(a.plugin) if a.plugin else None
    try:
        TESTS[a.test](e)
    except Failure as f:
        print(f"FAIL: {f}")
        return 1
    finally:
        if a.keep:
            print(f"scratch folder kept: {e.tmp}")
        else:
            e.close()
    print(f"python_{a.test}: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
