"""What the server sends, as plain objects.

Each message the server sends becomes a dataclass: :class:`Welcome`,
:class:`Tick` (with :class:`Pose`, :class:`Status`, :class:`Event`,
:class:`PmcAxis` and the sensors' readings) and :class:`End`. Their fields
are those of docs/protocol.md, in SI units and radians; each dataclass
keeps the message it came from, whole, in ``raw`` where a field of a later
protocol revision can be found.

A reading's arrays (a laser's ``ranges``, ``intensities`` and ``angles``)
are NumPy float arrays when NumPy can be imported, tuples of floats
otherwise (:data:`HAVE_NUMPY`). A range with no return, ``null`` in the
JSON, is ``math.inf``, as the C API has it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

from .protocol import ProtocolError

_np: Any  # NumPy is optional: arrays when present, tuples otherwise
try:
    import numpy

    _np = numpy
    HAVE_NUMPY = True
except ImportError:  # the tests hide NumPy to run this way too
    _np = None
    HAVE_NUMPY = False

__all__ = [
    "HAVE_NUMPY",
    "Pose",
    "Status",
    "Event",
    "PmcAxis",
    "Filter",
    "Truth",
    "Mount",
    "Reading",
    "Readings",
    "SensorInfo",
    "Refusal",
    "Welcome",
    "Tick",
    "End",
    "EXCEPTIONS",
]

EXCEPTIONS: Tuple[str, ...] = ("front", "rear", "left", "right", "following")
"""The virtual cart's latched exceptions, in the order of their bits
(VCART_EXC_*: bit 0 the front bumper ... bit 4 the following error)."""

Array = Any  # a NumPy float64 array, or a tuple of floats without NumPy


# --- field readers: what a message must hold ---------------------------------


def _get(d: Mapping[str, Any], where: str, key: str) -> Any:
    if key not in d:
        raise ProtocolError(f"{where}: no '{key}'")
    return d[key]


def _num(d: Mapping[str, Any], where: str, key: str, default: Optional[float] = None) -> float:
    """A finite number (required unless a default is given); null is inf."""
    if key not in d:
        if default is None:
            raise ProtocolError(f"{where}: no '{key}'")
        return default
    v = d[key]
    if v is None:
        return math.inf
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ProtocolError(f"{where}: '{key}' is not a number: {v!r}")
    return float(v)


def _opt_num(d: Mapping[str, Any], where: str, key: str) -> Optional[float]:
    """A number, or None when absent or null."""
    v = d.get(key)
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ProtocolError(f"{where}: '{key}' is not a number: {v!r}")
    return float(v)


def _int(d: Mapping[str, Any], where: str, key: str, default: Optional[int] = None) -> int:
    if key not in d or d[key] is None:
        if default is None:
            raise ProtocolError(f"{where}: no '{key}'")
        return default
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, int):
        raise ProtocolError(f"{where}: '{key}' is not an integer: {v!r}")
    return v


def _str(d: Mapping[str, Any], where: str, key: str, default: Optional[str] = None) -> str:
    if key not in d or d[key] is None:
        if default is None:
            raise ProtocolError(f"{where}: no '{key}'")
        return default
    v = d[key]
    if not isinstance(v, str):
        raise ProtocolError(f"{where}: '{key}' is not a string: {v!r}")
    return v


def _bool(d: Mapping[str, Any], where: str, key: str, default: bool = False) -> bool:
    v = d.get(key, default)
    if not isinstance(v, bool):
        raise ProtocolError(f"{where}: '{key}' is not true or false: {v!r}")
    return v


def _obj(d: Mapping[str, Any], where: str, key: str) -> Optional[Mapping[str, Any]]:
    v = d.get(key)
    if v is None:
        return None
    if not isinstance(v, dict):
        raise ProtocolError(f"{where}: '{key}' is not an object")
    return v


def _list(d: Mapping[str, Any], where: str, key: str) -> List[Any]:
    v = d.get(key)
    if v is None:
        return []
    if not isinstance(v, list):
        raise ProtocolError(f"{where}: '{key}' is not a list")
    return v


_NUMBER_TYPES = frozenset((int, float, type(None)))


def _array(values: Any, where: str) -> Array:
    """A list of numbers (null: inf) as a float array or tuple. The types
    are checked at once (a laser's 361 beams come ten times a second)."""
    if not isinstance(values, list):
        raise ProtocolError(f"{where} is not a list")
    if not set(map(type, values)) <= _NUMBER_TYPES:
        for i, v in enumerate(values):
            if type(v) not in _NUMBER_TYPES:
                raise ProtocolError(f"{where}[{i}] is not a number: {v!r}")
    if _np is not None:
        a = _np.array(values, dtype=_np.float64)  # null becomes NaN, which JSON has not
        a[_np.isnan(a)] = math.inf
        return a
    return tuple(math.inf if v is None else float(v) for v in values)


def exceptions_mask(names: Union[int, Sequence[str]]) -> int:
    """The VCART_EXC_* bit mask of exception names (or a mask as it is)."""
    if isinstance(names, bool):
        raise ValueError("exceptions: a mask or a list of names, not a bool")
    if isinstance(names, int):
        if names < 0 or names > 0x1F:
            raise ValueError(f"exceptions: mask {names} outside 0..31")
        return names
    mask = 0
    for n in names:
        if n == "bumpers":
            mask |= 0x0F
        elif n == "all":
            mask |= 0x1F
        elif n in EXCEPTIONS:
            mask |= 1 << EXCEPTIONS.index(n)
        else:
            raise ValueError(
                f"exceptions: unknown name {n!r}; expected {', '.join(EXCEPTIONS)}, bumpers or all"
            )
    return mask


def _names_or_mask(v: Any, where: str) -> Tuple[str, ...]:
    """Exceptions or bumpers sent as a list of names or as a bit mask."""
    if v is None:
        return ()
    if isinstance(v, bool):
        raise ProtocolError(f"{where} is not a list of names or a mask")
    if isinstance(v, int):
        return tuple(n for i, n in enumerate(EXCEPTIONS) if v & (1 << i))
    if isinstance(v, list) and all(isinstance(n, str) for n in v):
        return tuple(v)
    raise ProtocolError(f"{where} is not a list of names or a mask")


# --- the parts of a tick ------------------------------------------------------


@dataclass(frozen=True)
class Pose:
    """The dead-reckoned pose (vcart_pose): the rear axle midpoint."""

    x: float  #: m
    y: float  #: m
    theta: float  #: rad, heading, not wrapped (counts whole turns)
    v: float = 0.0  #: m/s, forward speed
    omega: float = 0.0  #: rad/s, yaw rate
    time: float = 0.0  #: s, when it held

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "pose") -> "Pose":
        return cls(
            x=_num(d, where, "x"),
            y=_num(d, where, "y"),
            theta=_num(d, where, "theta"),
            v=_num(d, where, "v", 0.0),
            omega=_num(d, where, "omega", 0.0),
            time=_num(d, where, "time", 0.0),
        )


@dataclass(frozen=True)
class Status:
    """The virtual cart's state (vcart_state) at the tick."""

    time: float  #: s, the last control cycle
    speed: float  #: m/s, commanded speed now (signed)
    acceleration: float  #: m/s^2, commanded acceleration now (signed)
    curvature: float  #: 1/m, commanded curvature now
    turn_rate: float  #: rad/s, speed * curvature
    remaining: float  #: m, path left before the cart stops
    knuckle_angle: float  #: rad, set-point of the driven knuckle
    segment_active: bool  #: a segment is still running
    exceptions: Tuple[str, ...]  #: latched exceptions by name (:data:`EXCEPTIONS`)
    bumpers: Tuple[str, ...]  #: bumper zones in contact by name
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "status") -> "Status":
        return cls(
            time=_num(d, where, "time", 0.0),
            speed=_num(d, where, "speed", 0.0),
            acceleration=_num(d, where, "acceleration", 0.0),
            curvature=_num(d, where, "curvature", 0.0),
            turn_rate=_num(d, where, "turn_rate", 0.0),
            remaining=_num(d, where, "remaining", 0.0),
            knuckle_angle=_num(d, where, "knuckle_angle", 0.0),
            segment_active=_bool(d, where, "segment_active"),
            exceptions=_names_or_mask(d.get("exceptions"), f"{where}: 'exceptions'"),
            bumpers=_names_or_mask(d.get("bumpers"), f"{where}: 'bumpers'"),
            raw=d,
        )


@dataclass(frozen=True)
class Event:
    """One virtual-cart event (vcart_event)."""

    t: float  #: s, the control cycle or bumper input where it happened
    kind: str  #: bumper, following_error, segment_complete, limit, invalid_command
    detail: str = ""  #: what happened, in words and SI numbers
    zone: int = -1  #: VCART_ZONE_* of a bumper event (0 front, 1 rear, 2 left, 3 right), else -1
    axis: int = -1  #: VCART_AXIS_* of a following error (0 left, 1 right, 2 steering), else -1
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def zone_name(self) -> Optional[str]:
        """The bumper zone's name (front, rear, left, right), or None."""
        return EXCEPTIONS[self.zone] if 0 <= self.zone < 4 else None

    @classmethod
    def from_json(cls, d: Any, where: str = "event") -> "Event":
        if not isinstance(d, dict):
            raise ProtocolError(f"{where} is not an object")
        return cls(
            t=_num(d, where, "t"),
            kind=_str(d, where, "kind"),
            detail=_str(d, where, "detail", ""),
            zone=_int(d, where, "zone", -1),
            axis=_int(d, where, "axis", -1),
            raw=d,
        )


@dataclass(frozen=True)
class Filter:
    """An axis's PID filter as the chip holds it (pmc_filter)."""

    kp: int  #: proportional gain, 0..32767
    ki: int  #: integral gain, 0..32767
    kd: int  #: derivative gain, 0..32767
    il: int  #: integration limit, 0..32767
    derivative_interval: float  #: s, a whole number of sample periods

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "filter") -> "Filter":
        return cls(
            kp=_int(d, where, "kp", 0),
            ki=_int(d, where, "ki", 0),
            kd=_int(d, where, "kd", 0),
            il=_int(d, where, "il", 0),
            derivative_interval=_num(d, where, "derivative_interval", 0.0),
        )


@dataclass(frozen=True)
class PmcAxis:
    """One axis's registers of the PMC board, in the chip's units."""

    axis: int
    position: int  #: ticks (RDRP)
    desired_position: int  #: ticks (RDDP)
    velocity: float  #: ticks/s (RDRV)
    desired_velocity: float  #: ticks/s (RDDV)
    integration_sum: int  #: (RDSUM)
    output: float  #: -1..1, the DAC
    status: int  #: the status byte (RDSTAT)
    index_position: int  #: ticks (RDIP)
    filter: Optional[Filter] = None  #: the PID the chip holds
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Any, where: str = "pmc") -> "PmcAxis":
        if not isinstance(d, dict):
            raise ProtocolError(f"{where} is not an object")
        return cls(
            axis=_int(d, where, "axis"),
            position=_int(d, where, "position", 0),
            desired_position=_int(d, where, "desired_position", 0),
            velocity=_num(d, where, "velocity", 0.0),
            desired_velocity=_num(d, where, "desired_velocity", 0.0),
            integration_sum=_int(d, where, "integration_sum", 0),
            output=_num(d, where, "output", 0.0),
            status=_int(d, where, "status", 0),
            index_position=_int(d, where, "index_position", 0),
            filter=Filter.from_json(f, where + " filter")
            if (f := _obj(d, where, "filter"))
            else None,
            raw=d,
        )


@dataclass(frozen=True)
class Mount:
    """Where a sensor sits on its robot, in the robot frame."""

    x: float  #: m
    y: float  #: m
    z: float  #: m
    yaw: float  #: rad


@dataclass(frozen=True)
class Reading:
    """One sensor's latest reading, as sensors.jsonl writes it.

    The fields common to all kinds come first; those of other kinds are
    None (docs/sensors.md describes each kind's):

    - ``ideal``: ``range``;
    - ``laser``: ``ranges``, ``intensities``, ``angles`` (arrays, rad);
    - ``sonar``: ``range``, ``threshold``, ``nechoes`` (and ``echoes``,
      the list of echo objects, when the server sends them);
    - ``collision``: ``zone``, ``contact``, ``obstacle``, ``other_robot``;
    - ``gridline``: ``on_line``, ``line``, ``family``, ``offset``, ``crossings``;
    - ``transponder``: ``found``, ``id``, ``rel_x``, ``rel_y``.

    A range with no return is ``math.inf``.
    """

    sensor: str  #: its name on the robot
    type: str  #: its kind: ideal, laser, sonar, collision, gridline, transponder
    t: float  #: s, when it was taken (< 0: never yet)
    mount: Mount  #: where it sits
    robot: str = ""  #: the robot's name
    range: Optional[float] = None  #: m
    threshold: Optional[float] = None  #: the sonar's detection threshold
    nechoes: Optional[int] = None
    echoes: Optional[List[Mapping[str, Any]]] = None
    ranges: Optional[Array] = None  #: m, one per beam
    intensities: Optional[Array] = None
    angles: Optional[Array] = None  #: rad, in the sensor frame
    zone: Optional[str] = None
    contact: Optional[bool] = None
    obstacle: Optional[str] = None
    other_robot: Optional[str] = None
    on_line: Optional[bool] = None
    line: Optional[int] = None
    family: Optional[int] = None
    offset: Optional[float] = None  #: m
    crossings: Optional[int] = None
    found: Optional[bool] = None
    id: Optional[int] = None
    rel_x: Optional[float] = None  #: m, the transponder in the robot frame
    rel_y: Optional[float] = None  #: m
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, name: str, d: Any) -> "Reading":
        where = f"sensors: '{name}'"
        if not isinstance(d, dict):
            raise ProtocolError(f"{where} is not an object")
        m = _obj(d, where, "mount") or {}
        mount = Mount(
            x=_num(m, where + " mount", "x", 0.0),
            y=_num(m, where + " mount", "y", 0.0),
            z=_num(m, where + " mount", "z", 0.0),
            yaw=_num(m, where + " mount", "yaw", 0.0),
        )
        kind = _str(d, where, "type", "")
        kw: Dict[str, Any] = {}
        if kind in ("ideal", "sonar"):
            kw["range"] = _num(d, where, "range", math.inf)
        if kind == "sonar":
            kw["threshold"] = _opt_num(d, where, "threshold")
            kw["nechoes"] = _int(d, where, "nechoes", 0)
            if "echoes" in d:
                kw["echoes"] = _list(d, where, "echoes")
        elif kind == "laser":
            for key in ("ranges", "intensities", "angles"):
                if key in d:
                    kw[key] = _array(d[key], f"{where}: '{key}'")
        elif kind == "collision":
            kw["zone"] = d.get("zone")
            kw["contact"] = _bool(d, where, "contact")
            kw["obstacle"] = d.get("obstacle")
            kw["other_robot"] = d.get("other_robot")
        elif kind == "gridline":
            kw["on_line"] = _bool(d, where, "on_line")
            kw["line"] = d.get("line")
            kw["family"] = d.get("family")
            kw["offset"] = _opt_num(d, where, "offset")
            kw["crossings"] = _int(d, where, "crossings", 0)
        elif kind == "transponder":
            kw["found"] = _bool(d, where, "found")
            kw["id"] = d.get("id")
            kw["rel_x"] = _opt_num(d, where, "x")
            kw["rel_y"] = _opt_num(d, where, "y")
        return cls(
            sensor=_str(d, where, "sensor", name),
            type=kind,
            t=_num(d, where, "t", -1.0),
            mount=mount,
            robot=_str(d, where, "robot", ""),
            raw=d,
            **kw,
        )


@dataclass(frozen=True)
class Truth:
    """Ground truth at the tick: for test harnesses only."""

    x: float  #: m, the rear axle midpoint
    y: float  #: m
    theta: float  #: rad
    v: float  #: m/s
    omega: float  #: rad/s
    steer_left: float  #: rad, the left front knuckle
    steer_right: float  #: rad, the right front knuckle
    contact: bool  #: the chassis touches an obstacle or a robot
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "truth") -> "Truth":
        return cls(
            x=_num(d, where, "x"),
            y=_num(d, where, "y"),
            theta=_num(d, where, "theta"),
            v=_num(d, where, "v", 0.0),
            omega=_num(d, where, "omega", 0.0),
            steer_left=_num(d, where, "steer_left", 0.0),
            steer_right=_num(d, where, "steer_right", 0.0),
            contact=_bool(d, where, "contact"),
            raw=d,
        )


class Readings(Mapping[str, "Reading"]):
    """A tick's readings by sensor name, each made a :class:`Reading` when
    first asked for (a tick may carry thirty sensors of which a module
    reads two). A malformed reading raises :class:`ProtocolError` then."""

    def __init__(self, raw: Mapping[str, Any], where: str = "tick: sensors") -> None:
        for k, v in raw.items():
            if not isinstance(v, dict):
                raise ProtocolError(f"{where}: '{k}' is not an object")
        self._raw = raw
        self._made: Dict[str, Reading] = {}

    def __getitem__(self, name: str) -> "Reading":
        r = self._made.get(name)
        if r is None:
            r = self._made[name] = Reading.from_json(name, self._raw[name])
        return r

    def __iter__(self) -> Iterator[str]:
        return iter(self._raw)

    def __len__(self) -> int:
        return len(self._raw)

    def __repr__(self) -> str:
        return f"Readings({list(self._raw)})"


@dataclass(frozen=True)
class SensorInfo:
    """A sensor of the module's robot, as the welcome lists it."""

    name: str
    kind: str
    mount: Optional[Mount] = None  #: where it sits in the robot frame (m, rad)
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)


@dataclass(frozen=True)
class Refusal:
    """A call of the previous reply that the cart or the board refused."""

    index: int  #: its place in the reply's calls, from 0
    call: str  #: its name (bicycle, ...; a pmc call's fn)
    code: int  #: the vcart_status_code or pmc_error it returned
    error: str  #: the cart's or the board's message
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Any, where: str = "refused") -> "Refusal":
        if not isinstance(d, dict):
            raise ProtocolError(f"{where} is not an object")
        return cls(
            index=_int(d, where, "index", -1),
            call=_str(d, where, "call", ""),
            code=_int(d, where, "code", 0),
            error=_str(d, where, "error", ""),
            raw=d,
        )


# --- the messages ------------------------------------------------------------


@dataclass(frozen=True)
class Welcome:
    """The server's answer to the hello: what the module was granted."""

    name: str  #: the module's name
    robot: str  #: its robot's name
    robot_index: int
    rate: float  #: Hz, its ticks
    latency: float  #: s, from a tick's inputs to its reply taking effect
    phase: float  #: s, offset of its first tick
    physics_dt: float  #: s, the physics step
    duration: float  #: s of simulated time the run lasts
    seed: int  #: the run's noise seed
    vcart_period: float  #: s, the virtual cart's control cycle
    pmc_sample_period: float  #: s, the board's servo sample
    sensors: Tuple[SensorInfo, ...]  #: the robot's sensors, in slot order
    subscribe: Tuple[str, ...]  #: what each tick carries
    truth: bool  #: ground truth granted
    #: the chassis outline in the robot frame, m
    outline: Tuple[Tuple[float, float], ...] = ()
    #: the control model's limits: max_speed (m/s), max_acceleration (m/s^2),
    #: max_curvature (1/m), max_curvature_rate (1/(m s)), max_steer_rate (rad/s)
    limits: Mapping[str, float] = field(default_factory=dict)
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Welcome":
        w = "welcome"
        sensors = []
        for i, s in enumerate(_list(d, w, "sensors")):
            if not isinstance(s, dict):
                raise ProtocolError(f"welcome: sensors[{i}] is not an object")
            where = f"welcome: sensors[{i}]"
            mount = None
            if "x" in s:
                mount = Mount(
                    x=_num(s, where, "x", 0.0),
                    y=_num(s, where, "y", 0.0),
                    z=_num(s, where, "z", 0.0),
                    yaw=_num(s, where, "yaw", 0.0),
                )
            sensors.append(
                SensorInfo(
                    name=_str(s, where, "name"),
                    kind=_str(s, where, "kind", ""),
                    mount=mount,
                    raw=s,
                )
            )
        outline = []
        for i, p in enumerate(_list(d, w, "outline")):
            if not (
                isinstance(p, list)
                and len(p) == 2
                and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    for v in p
                )
            ):
                raise ProtocolError(f"welcome: outline[{i}] is not [x, y] in m")
            outline.append((float(p[0]), float(p[1])))
        lim = d.get("limits") or {}
        if not isinstance(lim, dict):
            raise ProtocolError("welcome: limits is not an object")
        limits = {str(k): _num(lim, "welcome: limits", str(k), 0.0) for k in lim}
        return cls(
            name=_str(d, w, "name"),
            robot=_str(d, w, "robot", ""),
            robot_index=_int(d, w, "robot_index", 0),
            rate=_num(d, w, "rate", 0.0),
            latency=_num(d, w, "latency", 0.0),
            phase=_num(d, w, "phase", 0.0),
            physics_dt=_num(d, w, "physics_dt", 0.0),
            duration=_num(d, w, "duration", 0.0),
            seed=_int(d, w, "seed", 0),
            vcart_period=_num(d, w, "vcart_period", 0.0),
            pmc_sample_period=_num(d, w, "pmc_sample_period", 0.0),
            sensors=tuple(sensors),
            subscribe=tuple(str(x) for x in _list(d, w, "subscribe")),
            truth=_bool(d, w, "truth"),
            outline=tuple(outline),
            limits=limits,
            raw=d,
        )


@dataclass(frozen=True)
class Tick:
    """One tick: the inputs read at ``tick``; the reply takes effect at ``now``.

    The parts not subscribed are None (``pose``, ``status``, ``truth``) or
    empty (``events``, ``sensors``, ``pmc``).
    """

    seq: int  #: counts the module's ticks from 0
    tick: float  #: s, when the inputs were read
    now: float  #: s, tick + latency: when the reply takes effect
    pose: Optional[Pose]  #: dead-reckoned pose
    status: Optional[Status]  #: the virtual cart's state
    events: Tuple[Event, ...]  #: the cart's events since the previous tick, oldest first
    events_lost: int  #: events beyond those
    sensors: Mapping[str, Reading]  #: the latest reading of each sensor sent, by name
    pmc: Tuple[PmcAxis, ...]  #: each axis's registers
    truth: Optional[Truth]  #: ground truth (test harnesses only)
    refused: Tuple[Refusal, ...]  #: calls of the previous reply that were refused
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Tick":
        w = "tick"
        pose = _obj(d, w, "pose")
        status = _obj(d, w, "status")
        sensors = _obj(d, w, "sensors") or {}
        return cls(
            seq=_int(d, w, "seq"),
            tick=_num(d, w, "tick"),
            now=_num(d, w, "now"),
            pose=Pose.from_json(pose) if pose is not None else None,
            status=Status.from_json(status) if status is not None else None,
            events=tuple(
                Event.from_json(e, f"tick: events[{i}]")
                for i, e in enumerate(_list(d, w, "events"))
            ),
            events_lost=_int(d, w, "events_lost", 0),
            sensors=Readings(sensors),
            pmc=tuple(
                PmcAxis.from_json(a, f"tick: pmc[{i}]") for i, a in enumerate(_list(d, w, "pmc"))
            ),
            truth=Truth.from_json(t) if (t := _obj(d, w, "truth")) is not None else None,
            refused=tuple(
                Refusal.from_json(r, f"tick: refused[{i}]")
                for i, r in enumerate(_list(d, w, "refused"))
            ),
            raw=d,
        )


@dataclass(frozen=True)
class End:
    """The end of the run, as the server tells it."""

    reason: str  #: completed, stopped, failed or fault
    time: float  #: s of simulated time
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "End":
        return cls(reason=_str(d, "end", "reason", ""), time=_num(d, "end", "time", 0.0), raw=d)
