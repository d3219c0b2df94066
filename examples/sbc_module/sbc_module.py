#!/usr/bin/env python3
"""sbc_module.py - sensor-based collision avoidance on the sonar ring, as a
module: a process of its own that marie runs and talks to over the module
protocol (docs/protocol.md, docs/python.md).

It is the SBC of examples/sbc/sbc.c, the controller plugin, moved out of
the simulator's process: the same echoes, arcs, choice and way out, the
same seeded wander, the same events (as ``module`` events of the robot).
examples/sbc/README.md describes the method; in short, every tick:

1. Echoes. Each sonar that pinged since the last tick gives its range as a
   point on the transducer's axis, placed in the world with the
   dead-reckoned pose at the ping's time; crosstalk (a reading that matches
   a shorter echo's path of a transducer fired with it) is dropped, and a
   point counts once another ping heard something within 0.2 m of it in
   the last 0.6 s. A point that counts is kept ``memory`` seconds with two
   more ``spread`` degrees to either side.
2. Arcs. The cart's outline (its bounding box) grown by ``clearance`` is
   moved along a fan of 15 arcs; an arc's free length is how far the cart
   gets on it, up to ``horizon``, before a point is inside.
3. Choice. The best free length (its first 1.5 m counting three times),
   less a cost for leaving the wander, plus a bonus for turning away from
   the nearest point; the speed lets the cart stop within the free
   length, and the segment ends there.
4. Way out. No arc free: the fan again with half the clearance, creeping;
   none even so: back off on the reverse arc that swings the nose away,
   further each time it is blocked again.

What differs from the plugin is what a process must be told: the cart's
outline, its sonar ring and its limits (``--outline``, ``--ring-centre``,
``--max-curvature``, ``--max-acceleration``; the MARIE cart's by default,
as the plugin has them built in; the welcome also carries them, see
docs/protocol.md) and the seed (the run's, from the welcome,
unless ``--seed`` says otherwise). A call the
cart refuses comes back in the next tick: a blocked segment (a latched
bumper or following error) stops the SBC for good, as in the plugin.

Run by marie from sbc_module.yaml (``modules:`` names it); by hand:
``MARIE_ENDPOINT=... MARIE_MODULE=sbc python3 sbc_module.py [options]``.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import marie

np: Any  # NumPy checks the arcs against every point at once; the same without it, slower
try:
    import numpy

    np = numpy
except ImportError:
    np = None

Points = Any  # the echo points in the robot frame: n x 2 array, or list of pairs

ARCS = 15  # the fan of curvatures
STEP = 0.05  # m, path step of the arc check
MAX_POINTS = 4096  # remembered echo points
BLOCKED = 0.10  # m: a free length below this blocks an arc
BACKOFF = 0.6  # m, how far the cart backs off ...
BACKOFF_STEP = 0.3  # m, ... and further each time it is blocked again ...
BACKOFF_MAX = 1.5  # m, ... up to this
REPEAT = 15.0  # s: blocked again within this, "again"
AWAY = 4.0  # s, wandering toward the escape side afterwards
NEAR = 1.5  # m: an echo this close to the outline pushes the arc away
XTALK = 0.10  # m: a reading this close to a neighbour's path is crosstalk
CONFIRM = 0.20  # m: two echoes this close confirm each other ...
CONFIRM_AGE = 0.6  # s: ... when heard within this time
BACKOFF_SPEED = 0.2  # m/s
CREEP_SPEED = 0.15  # m/s, with half the clearance
VCART_E_BLOCKED = -2  # the cart refused a motion: a latched exception

FORWARD, BACKING, STOPPED = 0, 1, 2

MASK64 = (1 << 64) - 1


class SplitMix64:
    """The wander's seeded stream (the plugin's splitmix64)."""

    def __init__(self, seed: int) -> None:
        self.s = seed & MASK64

    def next(self) -> int:
        self.s = (self.s + 0x9E3779B97F4A7C15) & MASK64
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def uniform(self) -> float:
        """Uniform in [0, 1)."""
        return (self.next() >> 11) * 2.0**-53


@dataclass
class Sonar:
    name: str
    x: float  # m, mount in the robot frame
    y: float  # m
    yaw: float  # rad
    last: float = -1.0  # s, time of the last ping taken in


def ring(
    names: Sequence[str], box: Tuple[float, float, float, float], centre: Tuple[float, float]
) -> List[Sonar]:
    """The transducers in the robot frame, as a robot type's sonar_ring
    puts them (docs/worlds.md): n of them 360/n degrees apart from
    straight ahead, on the outline (here its bounding box) as seen from
    centre, each facing away from it."""
    out = []
    cx, cy = centre
    for i, name in enumerate(names):
        a = 2.0 * math.pi * i / len(names)
        dx, dy = math.cos(a), math.sin(a)
        # The nearest side of the box the ray from the centre crosses.
        r = math.inf
        for edge, d in ((box[0] - cx, dx), (box[1] - cx, dx), (box[2] - cy, dy), (box[3] - cy, dy)):
            if d != 0.0 and edge / d > 0.0:
                r = min(r, edge / d)
        out.append(Sonar(name, cx + r * dx, cy + r * dy, a))
    return out


class Sbc:
    """The SBC's state between ticks."""

    def __init__(self, a: argparse.Namespace, seed: int, sonars: Sequence[str]) -> None:
        self.box: Tuple[float, float, float, float] = a.outline  # m: xmin, xmax, ymin, ymax
        self.k_max: float = a.max_curvature  # 1/m
        self.a_max: float = a.max_acceleration  # m/s^2
        self.avoid_on: bool = a.avoid
        self.speed: float = a.speed  # m/s
        self.acceleration: float = a.acceleration  # m/s^2
        self.clearance: float = a.clearance  # m
        self.horizon: float = a.horizon  # m
        self.memory: float = a.memory  # s
        self.spread = math.radians(a.spread)  # rad
        self.wander_k: float = a.wander_curvature  # 1/m
        self.seed = seed
        self.rng = SplitMix64(seed)
        self.sonars = ring(sonars, self.box, a.ring_centre)
        self.pts: List[Tuple[float, float, float]] = []  # x, y (world, dead-reckoned), t
        self.cand: List[Tuple[float, float, float, int]] = []  # x, y, t, the sonar
        self.prev: Optional[marie.Pose] = None
        self.wander = 0.0  # 1/m
        self.next_wander = 0.0  # s
        self.mode = FORWARD
        self.back_from = (0.0, 0.0)
        self.backoff = 0.0
        self.escape = 0
        self.back_k = 0.0
        self.blocked_at = -math.inf
        self.boxed = False
        self._arcs: Dict[Tuple[float, int], Tuple[Any, ...]] = {}

    # --- the echo memory -----------------------------------------------------

    def remember(self, x: float, y: float, t: float) -> None:
        if len(self.pts) == MAX_POINTS:
            del self.pts[0]
        self.pts.append((x, y, t))

    def forget(self, now: float) -> None:
        self.pts = [p for p in self.pts if now - p[2] <= self.memory]
        self.cand = [c for c in self.cand if now - c[2] <= CONFIRM_AGE]

    def pose_at(self, now: marie.Pose, t: float) -> Tuple[float, float, float]:
        """The dead-reckoned pose at time t, between the previous tick and this one."""
        p = self.prev
        if p is None or now.time <= p.time or t >= now.time:
            return now.x, now.y, now.theta
        f = max((t - p.time) / (now.time - p.time), 0.0)
        return (
            p.x + f * (now.x - p.x),
            p.y + f * (now.y - p.y),
            p.theta + f * (now.theta - p.theta),
        )

    def crosstalk(self, rd: List[Optional[marie.Reading]], j: int) -> bool:
        """Reading j matches the path of a shorter echo of a transducer that
        pinged at the same instant: (r_i + |q_i - m_j|) / 2."""
        b, rj = self.sonars[j], rd[j]
        assert rj is not None and rj.range is not None
        for i, a in enumerate(self.sonars):
            ri = rd[i]
            if i == j or ri is None or ri.t != rj.t or ri.range is None:
                continue
            if not math.isfinite(ri.range):
                continue
            if not ri.range < rj.range:
                continue
            qx, qy = a.x + ri.range * math.cos(a.yaw), a.y + ri.range * math.sin(a.yaw)
            heard = (ri.range + math.hypot(qx - b.x, qy - b.y)) / 2
            if abs(rj.range - heard) < XTALK:
                return True
        return False

    def confirmed(self, x: float, y: float, t: float, src: int) -> bool:
        """Another ping heard something within CONFIRM of the point lately;
        the echo is kept as a candidate either way."""
        yes = any(
            (ct != t or cs != src) and math.hypot(cx - x, cy - y) < CONFIRM
            for cx, cy, ct, cs in self.cand
        )
        if len(self.cand) == MAX_POINTS:
            del self.cand[0]
        self.cand.append((x, y, t, src))
        return yes

    def take_echoes(self, tick: marie.Tick, est: marie.Pose) -> None:
        fresh: List[Optional[marie.Reading]] = []
        for so in self.sonars:
            r = tick.sensors.get(so.name)
            if r is not None and r.t >= 0 and r.t > so.last:
                so.last = r.t
                fresh.append(r)
            else:
                fresh.append(None)
        for i, r in enumerate(fresh):
            if r is None or r.range is None or not math.isfinite(r.range):
                continue  # nothing came back
            if self.crosstalk(fresh, i):
                continue  # a neighbour's echo
            so = self.sonars[i]
            px, py, th = self.pose_at(est, r.t)
            ax, ay = so.x + r.range * math.cos(so.yaw), so.y + r.range * math.sin(so.yaw)
            qx = px + ax * math.cos(th) - ay * math.sin(th)
            qy = py + ax * math.sin(th) + ay * math.cos(th)
            if not self.confirmed(qx, qy, r.t, i):
                continue
            for side in (-1, 0, 1):
                a = so.yaw + side * self.spread
                xr, yr = so.x + r.range * math.cos(a), so.y + r.range * math.sin(a)
                wx = px + xr * math.cos(th) - yr * math.sin(th)
                wy = py + xr * math.sin(th) + yr * math.cos(th)
                self.remember(wx, wy, r.t)

    # --- arcs ----------------------------------------------------------------

    def local_points(self, p: marie.Pose) -> Points:
        """The points in the present robot frame, within reach of the horizon
        (an n x 2 array with NumPy, a list of pairs without)."""
        cs, sn, reach = math.cos(p.theta), math.sin(p.theta), self.horizon + 2
        out = []
        for x, y, _ in self.pts:
            dx, dy = x - p.x, y - p.y
            xr, yr = dx * cs + dy * sn, -dx * sn + dy * cs
            if abs(xr) < reach and abs(yr) < reach:
                out.append((xr, yr))
        if np is not None:
            return np.array(out, dtype=np.float64).reshape(len(out), 2)
        return out

    def arc(self, k: float, direction: int) -> Tuple[Any, ...]:
        """The path steps of one arc, cached: s (m, as the loop adds them up)
        and, at each, the outline's offset x, y (m) and heading's cos, sin."""
        key = (k, direction)
        a = self._arcs.get(key)
        if a is None:
            ss_, xs, ys, cs, sn = [], [], [], [], []
            s = 0.0
            while s <= self.horizon + 1e-9:
                ss = direction * s
                th = k * ss
                if abs(k) > 1e-9:
                    x, y = math.sin(th) / k, (1 - math.cos(th)) / k
                else:
                    x, y = ss, 0.0
                ss_.append(s)
                xs.append(x)
                ys.append(y)
                cs.append(math.cos(th))
                sn.append(math.sin(th))
                s += STEP
            a = (ss_, xs, ys, cs, sn)
            if np is not None:
                a = tuple(np.array(v, dtype=np.float64) for v in a)
            self._arcs[key] = a
        return a

    def free_length(self, pt: Points, k: float, direction: int, g: float) -> float:
        """How far (m, up to the horizon) the outline grown by g goes on the
        arc of curvature k, forward (1) or back (-1), before a point is inside."""
        x0, x1 = self.box[0] - g, self.box[1] + g
        y0, y1 = self.box[2] - g, self.box[3] + g
        S, X, Y, C, N = self.arc(k, direction)
        if np is not None:  # every step and point at once
            if not len(pt):
                return self.horizon
            dx = pt[:, 0][None, :] - X[:, None]
            dy = pt[:, 1][None, :] - Y[:, None]
            qx = dx * C[:, None] + dy * N[:, None]
            qy = -dx * N[:, None] + dy * C[:, None]
            hit = ((qx > x0) & (qx < x1) & (qy > y0) & (qy < y1)).any(axis=1)
            if not hit.any():
                return self.horizon
            s = float(S[int(np.argmax(hit))])
            return s - STEP if s > STEP else 0.0
        for s, x, y, cs, sn in zip(S, X, Y, C, N):
            for px, py in pt:
                dx, dy = px - x, py - y
                qx, qy = dx * cs + dy * sn, -dx * sn + dy * cs
                if x0 < qx < x1 and y0 < qy < y1:
                    return s - STEP if s > STEP else 0.0
        return self.horizon

    def nearest_side(self, pt: Points) -> Tuple[int, float]:
        """The side of the point nearest the outline (+1 left, -1 right, 0
        none) and its distance from the outline (m)."""
        best, side = math.inf, 0
        for x, y in pt.tolist() if np is not None else pt:
            dx = max(self.box[0] - x, x - self.box[1], 0.0)
            dy = max(self.box[2] - y, y - self.box[3], 0.0)
            d = math.hypot(dx, dy)
            if d < best:
                best, side = d, (1 if y >= 0 else -1)
        return side, best

    # --- the step ------------------------------------------------------------

    def drive(self, m: marie.Module, now_speed: float, length: float, v: float, k: float) -> None:
        """A segment, its acceleration raised (up to the cart's limit) when
        the present speed cannot be braked within its length."""
        a = self.acceleration
        if length > 1e-6:
            need = now_speed * now_speed / (2 * length) * 1.05
            if need > a:
                a = min(need, self.a_max)
        k = max(-self.k_max, min(self.k_max, k))
        m.bicycle(length=length, velocity=v, acceleration=a, curvature=k, curvature_rate=0.0)

    def best_arc(
        self, pt: Points, side: int, near: float, g: float
    ) -> Optional[Tuple[float, float]]:
        best, found = -math.inf, None
        for i in range(ARCS):
            k = self.k_max * (2.0 * i / (ARCS - 1) - 1)
            f = self.free_length(pt, k, 1, g)
            if f < BLOCKED:
                continue
            score = f + 2 * min(f, NEAR) - 0.5 * abs(k - self.wander)
            if side and near < NEAR:
                score += 0.3 * (-side) * k / self.k_max * (NEAR - near)
            if score > best:
                best, found = score, (k, f)
        return found

    def avoid(self, m: marie.Module, tick: marie.Tick, p: marie.Pose, st: marie.Status) -> None:
        now, v_now = tick.tick, abs(st.speed)
        pt = self.local_points(p)
        side, near = self.nearest_side(pt)
        tight = self.clearance / 2
        if self.mode == BACKING:
            back = self.free_length(pt, self.back_k, -1, tight)
            backed = math.hypot(p.x - self.back_from[0], p.y - self.back_from[1])
            left = self.backoff - backed
            if back >= BLOCKED and left > 0.02 and st.segment_active:
                self.drive(m, v_now, min(back, left), -BACKOFF_SPEED, self.back_k)
                return
            self.mode = FORWARD
            m.log(f"sbc: backed off {backed:.3f} m; going on")

        arc = self.best_arc(pt, side, near, self.clearance)
        creep = False
        if arc is None:
            arc = self.best_arc(pt, side, near, tight)
            creep = arc is not None
        if arc is not None:
            k, f = arc
            self.boxed = False
            length = max(f - STEP, 0.0)
            v = max(min(self.speed, math.sqrt(2 * self.acceleration * length)), 0.05)
            if creep:
                v = min(v, CREEP_SPEED)
            self.drive(m, v_now, length, v, k)
            return

        # No forward arc: back off, the nose turning away from the nearest echo.
        if now - self.blocked_at < REPEAT:
            self.backoff = min(self.backoff + BACKOFF_STEP, BACKOFF_MAX)
        else:
            self.escape = -1 if side >= 0 else 1
            self.backoff = BACKOFF
        self.blocked_at = now
        back, k = -1.0, 0.0
        for i, turn in enumerate((1, 0.5, 0, -0.5, -1)):
            ki = -self.escape * turn * self.k_max
            f = self.free_length(pt, ki, -1, tight)
            if f > back + 1e-9:
                back, k = f, ki
            if i == 0 and f >= BLOCKED:
                break
        if back < BLOCKED:
            if not self.boxed:
                m.log("sbc: boxed in: no arc free forward or back; standing")
            self.boxed = True
            m.stop(0)
            return
        self.boxed = False
        self.mode = BACKING
        self.back_k = k
        self.back_from = (p.x, p.y)
        self.wander = self.escape * self.wander_k
        self.next_wander = now + AWAY
        m.log(
            f"sbc: blocked (nearest echo {near:.3f} m off the outline, on the "
            f"{'left' if side >= 0 else 'right'}); backing off {self.backoff:.2f} m, "
            f"turning {'left' if self.escape > 0 else 'right'}"
        )
        self.drive(m, v_now, min(back, self.backoff), -BACKOFF_SPEED, k)

    def step(self, m: marie.Module, tick: marie.Tick) -> None:
        p, st = tick.pose, tick.status
        if p is None or st is None:
            raise RuntimeError("the virtual cart is gone (detached)")
        for ev in tick.events:
            if self.mode != STOPPED and ev.kind in ("bumper", "following_error"):
                m.log(f"sbc: stopped for good: {ev.detail}")
                self.mode = STOPPED
        for r in tick.refused:
            if r.code != VCART_E_BLOCKED:
                raise RuntimeError(f"the cart refused {r.call}: {r.error}")
            if self.mode != STOPPED:
                m.log(f"sbc: stopped for good: {r.error}")
                self.mode = STOPPED
        if self.mode == STOPPED:
            return
        now = tick.tick
        if now >= self.next_wander:
            self.wander = (2 * self.rng.uniform() - 1) * self.wander_k
            self.next_wander = now + 2 + 4 * self.rng.uniform()
        self.take_echoes(tick, p)
        self.forget(now)
        self.prev = p
        if self.avoid_on:
            self.avoid(m, tick, p, st)
        else:
            self.drive(m, abs(st.speed), self.horizon, self.speed, self.wander)


def _outline(text: str) -> Tuple[float, float, float, float]:
    v = [float(x) for x in text.split(",")]
    if len(v) != 4 or not all(math.isfinite(x) for x in v) or v[0] >= v[1] or v[2] >= v[3]:
        raise argparse.ArgumentTypeError(
            "XMIN,XMAX,YMIN,YMAX in m, finite, XMIN < XMAX, YMIN < YMAX"
        )
    return (v[0], v[1], v[2], v[3])


def _pair(text: str) -> Tuple[float, float]:
    v = [float(x) for x in text.split(",")]
    if len(v) != 2 or not all(math.isfinite(x) for x in v):
        raise argparse.ArgumentTypeError("X,Y in m, finite")
    return (v[0], v[1])


def _ranged(lo: float, hi: float):  # type: ignore[no-untyped-def]
    def parse(text: str) -> float:
        v = float(text)
        if not (lo <= v <= hi):  # NaN fails too
            raise argparse.ArgumentTypeError(f"a number in [{lo:g}, {hi:g}], got {text}")
        return v

    return parse


def arguments(argv: Sequence[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="sbc_module.py",
        description="Sensor-based collision avoidance on the sonar ring, as a marie module.",
    )
    add = ap.add_argument
    add("--seed", type=int, default=None, help="the wander's stream (default: the run's seed)")
    add("--avoid", action=argparse.BooleanOptionalAction, default=True,
        help="collision avoidance on (default)")
    add("--speed", type=_ranged(0.05, 1.5), default=0.5, help="m/s, cruise speed (0.5)")
    add("--acceleration", type=_ranged(0.05, 1.0), default=0.5,
        help="m/s^2, ramps and stops (0.5)")
    add("--clearance", type=_ranged(0, 2), default=0.2,
        help="m kept free around the outline (0.2)")
    add("--horizon", type=_ranged(0.5, 10), default=3.0, help="m of each arc checked (3)")
    add("--memory", type=_ranged(0, 10), default=1.5, help="s an echo is kept (1.5)")
    add("--spread", type=_ranged(0, 45), default=7.5,
        help="degrees either side of an axis (7.5)")
    add("--wander-curvature", type=_ranged(0, 10), default=0.5,
        help="1/m, largest wander curvature (0.5)")
    add("--outline", type=_outline, default=(-0.2, 0.8, -0.3, 0.3),
        help="m, the outline's bounding box in the robot frame "
        "(the MARIE cart's: -0.2,0.8,-0.3,0.3)")
    add("--ring-centre", type=_pair, default=(0.3, 0.0),
        help="m, where the sonar ring's transducers are seen from on the outline "
        "(the MARIE cart's: 0.3,0)")
    add("--max-curvature", type=_ranged(0.01, 100), default=1.0772423664764765,
        help="1/m, the cart's limit (the MARIE cart's: tan(35 deg) / 0.65)")
    add("--max-acceleration", type=_ranged(0.05, 100), default=1.0,
        help="m/s^2, the cart's limit (the MARIE cart's: 1)")
    a = ap.parse_args(argv)
    if a.wander_curvature > a.max_curvature:
        ap.error("--wander-curvature is over --max-curvature")
    if a.acceleration > a.max_acceleration:
        ap.error("--acceleration is over --max-acceleration")
    return a


def main(argv: Sequence[str]) -> int:
    a = arguments(argv)
    with marie.connect(subscribe=["pose", "status", "events", "sensors"], sensors=["sonar*"]) as m:
        w = m.welcome
        sonars = [s.name for s in w.sensors if s.kind == "sonar"]
        if a.avoid and not sonars:
            print(f"sbc_module: robot {w.robot} has no sonar", file=sys.stderr)
            return 1
        seed = a.seed if a.seed is not None else w.seed
        sbc = Sbc(a, seed, sonars)
        for tick in m.ticks():
            if tick.seq == 0:
                m.log(
                    f"sbc: {len(sonars)} sonars; avoidance {'on' if a.avoid else 'off'}; "
                    f"seed {seed}; speed {a.speed:.3f} m/s; clearance {a.clearance:.3f} m"
                )
            sbc.step(m, tick)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
