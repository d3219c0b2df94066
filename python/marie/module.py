"""A module: one connection to the server, its ticks and its replies.

:func:`connect` says hello and waits for the welcome; then each tick is
read with :meth:`Module.wait_tick` (or the loop :meth:`Module.ticks`), the
calls of the tick are queued with the virtual cart's and the PMC driver's
methods, and the reply goes out with them when the next tick is asked for
(or at :meth:`Module.reply`). The reads (:meth:`Module.estimate`,
:meth:`Module.get_state`, the PMC registers, ...) answer from the tick's
inputs, as the C client's calls do (docs/protocol.md, *The C client*).

Simulated time waits for the reply: whatever the module takes to answer
changes nothing in the run, except past the server's timeout, which is a
fault.
"""

from __future__ import annotations

import os
import time
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import zmq

from . import calls as _calls
from .data import End, Event, Filter, PmcAxis, Pose, Reading, Refusal, Status, Tick, Truth, Welcome
from .protocol import VERSION, ProtocolError, check_number, decode, encode

__all__ = ["Module", "Pmc", "ServerError", "connect", "LOG_MAX_BYTES", "CALLS_MAX", "SUBSCRIBE"]

LOG_MAX_BYTES = 1000
"""The longest ``log`` text of a reply, bytes."""

CALLS_MAX = 64
"""The most calls one reply carries."""

SUBSCRIBE = ("pose", "status", "events", "sensors", "pmc", "truth")
"""What a tick can carry."""

_POLL_MS = 500  # how often a wait looks whether the server's process is still there


class ServerError(ProtocolError):
    """An ``error`` message of the server: ``code`` (malformed, invalid,
    unexpected, refused, oversized) and its text."""

    def __init__(self, code: str, error: str, seq: Optional[int] = None) -> None:
        super().__init__(f"server: {code}: {error}")
        self.code = code
        self.error = error
        self.seq = seq


class Pmc:
    """The PMC board's driver calls (pmc.h) on the module's robot.

    Commands are queued into the tick's reply (they run at the tick's
    ``now``); reads answer from the registers the tick carries (subscribe
    ``pmc``). Axes count from 0; values are in the chip's units.
    """

    def __init__(self, module: "Module") -> None:
        self._m = module

    # commands
    def set_filter(
        self, axis: int, kp: int, ki: int, kd: int, il: int, derivative_interval: float
    ) -> None:
        """pmc_set_filter()"""
        self._m._queue(_calls.pmc_set_filter(axis, kp, ki, kd, il, derivative_interval))

    def load_trajectory(
        self,
        axis: int,
        mode: str,
        acceleration: float,
        velocity: float,
        position: int = 0,
        relative: bool = False,
    ) -> None:
        """pmc_load_trajectory(): mode "position" or "velocity"."""
        self._m._queue(
            _calls.pmc_load_trajectory(axis, mode, acceleration, velocity, position, relative)
        )

    def start(self, axis_mask: int) -> None:
        """pmc_start(): bit i of the mask is axis i."""
        self._m._queue(_calls.pmc_start(axis_mask))

    def stop(self, axis: int, kind: str = "smooth") -> None:
        """pmc_stop(): kind "smooth", "abrupt" or "motor_off"."""
        self._m._queue(_calls.pmc_stop(axis, kind))

    def define_home(self, axis: int) -> None:
        """pmc_define_home()"""
        self._m._queue(_calls.pmc_define_home(axis))

    def set_index_position(self, axis: int) -> None:
        """pmc_set_index_position()"""
        self._m._queue(_calls.pmc_set_index_position(axis))

    def set_breakpoint(self, axis: int, position: int, relative: bool = False) -> None:
        """pmc_set_breakpoint()"""
        self._m._queue(_calls.pmc_set_breakpoint(axis, position, relative))

    def set_position_error_limit(self, axis: int, ticks: int, stop: bool = False) -> None:
        """pmc_set_position_error_limit()"""
        self._m._queue(_calls.pmc_set_position_error_limit(axis, ticks, stop))

    def reset_status(self, axis: int, bits: int) -> None:
        """pmc_reset_status()"""
        self._m._queue(_calls.pmc_reset_status(axis, bits))

    # reads, from the tick
    def axis(self, axis: int) -> PmcAxis:
        """All the registers of one axis at the tick."""
        for a in self._m._current("pmc").pmc:
            if a.axis == axis:
                return a
        raise ValueError(f"pmc: no axis {axis} in the tick (subscribe 'pmc'; axes 0..3)")

    def read_position(self, axis: int) -> int:
        """pmc_read_position(): ticks."""
        return self.axis(axis).position

    def read_desired_position(self, axis: int) -> int:
        """pmc_read_desired_position(): ticks."""
        return self.axis(axis).desired_position

    def read_velocity(self, axis: int) -> float:
        """pmc_read_velocity(): ticks/s."""
        return self.axis(axis).velocity

    def read_desired_velocity(self, axis: int) -> float:
        """pmc_read_desired_velocity(): ticks/s."""
        return self.axis(axis).desired_velocity

    def read_integration_sum(self, axis: int) -> int:
        """pmc_read_integration_sum()"""
        return self.axis(axis).integration_sum

    def read_output(self, axis: int) -> float:
        """pmc_read_output(): -1..1."""
        return self.axis(axis).output

    def read_status(self, axis: int) -> int:
        """pmc_read_status(): the LM628 status byte."""
        return self.axis(axis).status

    def read_index_position(self, axis: int) -> int:
        """pmc_read_index_position(): ticks."""
        return self.axis(axis).index_position

    def get_filter(self, axis: int) -> Optional[Filter]:
        """pmc_get_filter(): the PID the chip holds."""
        return self.axis(axis).filter

    def sample_period(self) -> float:
        """pmc_sample_period(): s, the servo sample."""
        return self._m.welcome.pmc_sample_period


class Module:
    """One module's connection to the server (use :func:`connect`).

    The reads answer from the last tick; the commands are queued into its
    reply. The reply is sent by :meth:`reply`, or by the next
    :meth:`wait_tick` if it was not sent: every tick gets exactly one.
    """

    def __init__(
        self,
        endpoint: str,
        name: str,
        robot: Optional[str] = None,
        rate: Optional[float] = None,
        latency: Optional[float] = None,
        phase: Optional[float] = None,
        subscribe: Optional[Sequence[str]] = None,
        sensors: Optional[Sequence[str]] = None,
        timeout: Optional[float] = None,
        context: Optional[zmq.Context] = None,  # type: ignore[type-arg]
    ) -> None:
        """Connects and says hello; see :func:`connect` for the arguments."""
        self.endpoint = endpoint
        self.name = name
        self.timeout = timeout
        self.tick: Optional[Tick] = None  #: the last tick received
        self.end: Optional[End] = None  #: the end, once the server sent it
        self.errors: List[ServerError] = []  #: the server's errors so far
        self.pmc = Pmc(self)  #: the board's driver calls
        self._calls: List[Dict[str, Any]] = []
        self._log: List[str] = []
        self._replied = True
        self._polled = 0
        self._closed = False
        self._parent = os.getppid()
        hello: Dict[str, Any] = {"v": VERSION, "type": "hello", "name": name}
        if robot is not None:
            hello["robot"] = robot
        for key, value in (("rate", rate), ("latency", latency), ("phase", phase)):
            if value is not None:
                hello[key] = check_number("hello", key, value)
        if subscribe is not None:
            unknown = [s for s in subscribe if s not in SUBSCRIBE]
            if unknown:
                raise ValueError(
                    f"hello: unknown subscribe {unknown}; expected some of {', '.join(SUBSCRIBE)}"
                )
            hello["subscribe"] = list(subscribe)
        if sensors is not None:
            hello["sensors"] = [str(p) for p in sensors]
        self._ctx = context or zmq.Context.instance()
        self._sock = self._ctx.socket(zmq.DEALER)
        try:
            self._sock.setsockopt(zmq.LINGER, 2000)
            self._sock.connect(endpoint)
            self._send(hello)
            msg = self._receive("the welcome")
            if msg["type"] != "welcome":
                raise ProtocolError(f"expected a welcome, got a {msg['type']}")
            self.welcome: Welcome = Welcome.from_json(msg)  #: what was granted
        except BaseException:
            self._closed = True
            self._sock.close(0)
            raise

    # --- the connection ------------------------------------------------------

    def _send(self, msg: Dict[str, Any]) -> None:
        self._sock.send(encode(msg))

    def _receive(self, what: str) -> Dict[str, Any]:
        """The next message; a server error is raised. Waits at most
        ``timeout`` s, and gives up when the process that started this one
        (the server, for a module it started) is gone."""
        deadline = None if self.timeout is None else time.monotonic() + self.timeout
        while True:
            wait = _POLL_MS
            if deadline is not None:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no {what} from {self.endpoint} within {self.timeout} s")
                wait = min(wait, max(1, int(left * 1000)))
            if self._sock.poll(wait, zmq.POLLIN):
                frames = self._sock.recv_multipart()
                if len(frames) != 1:
                    raise ProtocolError(f"a message of {len(frames)} frames; the protocol has one")
                msg = decode(frames[0])
                if msg["type"] == "error":
                    seq = msg.get("seq")
                    err = ServerError(
                        str(msg.get("code", "")),
                        str(msg.get("error", "")),
                        seq if isinstance(seq, int) and not isinstance(seq, bool) else None,
                    )
                    self.errors.append(err)
                    raise err
                return msg
            if os.getppid() != self._parent:
                raise ConnectionError(f"the process that started this module is gone; no {what}")

    def wait_tick(self) -> Optional[Tick]:
        """The next tick, after sending the reply of the last one if it was
        not sent; None once the run has ended (then :attr:`end` says how,
        and ``bye`` has been sent)."""
        if self.end is not None or self._closed:
            return None
        if not self._replied:
            self.reply()
        msg = self._receive("tick")
        if msg["type"] == "end":
            self.end = End.from_json(msg)
            self.tick = None
            self._bye()
            return None
        if msg["type"] != "tick":
            raise ProtocolError(f"expected a tick or the end, got a {msg['type']}")
        self.tick = Tick.from_json(msg)
        self._polled = 0
        self._replied = False
        return self.tick

    def ticks(self) -> Iterator[Tick]:
        """The run's ticks, until the end: ``for tick in m.ticks(): ...``;
        each tick's queued calls are sent when the loop comes round."""
        while True:
            t = self.wait_tick()
            if t is None:
                return
            yield t

    def reply(self, log: Optional[str] = None) -> None:
        """Sends the tick's reply: the calls queued since the tick, and the
        log text (:meth:`log`, and ``log`` given here). Nothing queued is
        an empty reply: the tick's "nothing to do"."""
        if self.tick is None or self._replied:
            raise RuntimeError("reply: no tick waits for a reply")
        if log is not None:
            self.log(log)
        msg: Dict[str, Any] = {"v": VERSION, "type": "reply", "seq": self.tick.seq}
        if self._calls:
            msg["calls"] = self._calls
        if self._log:
            text = "; ".join(self._log)
            raw = text.encode("utf-8")
            if len(raw) > LOG_MAX_BYTES:
                text = raw[: LOG_MAX_BYTES - 3].decode("utf-8", "ignore") + "..."
            msg["log"] = text
        frame = encode(msg)
        self._calls, self._log = [], []
        self._replied = True
        self._sock.send(frame)

    def _bye(self) -> None:
        if not self._closed:
            self._send({"v": VERSION, "type": "bye"})

    def close(self) -> None:
        """Says bye and closes. Before the end this is the module leaving
        the run: a fault of its robot."""
        if self._closed:
            return
        try:
            if self.end is None:
                self._bye()
        finally:
            self._closed = True
            self._sock.close()

    def __enter__(self) -> "Module":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # --- what the tick carries -----------------------------------------------

    def _current(self, what: str) -> Tick:
        if self.tick is None:
            raise RuntimeError(f"{what}: no tick (call wait_tick() first)")
        return self.tick

    def estimate(self) -> Pose:
        """vcart_estimate(): the dead-reckoned pose at the tick (subscribe ``pose``)."""
        p = self._current("estimate").pose
        if p is None:
            raise RuntimeError(
                "estimate: the tick has no pose (not subscribed, or the cart is detached)"
            )
        return p

    def get_state(self) -> Status:
        """vcart_get_state(): the cart's state at the tick (subscribe ``status``)."""
        s = self._current("get_state").status
        if s is None:
            raise RuntimeError(
                "get_state: the tick has no status (not subscribed, or the cart is detached)"
            )
        return s

    state = get_state

    def exceptions(self) -> Tuple[str, ...]:
        """vcart_exceptions(): the latched exceptions by name."""
        return self.get_state().exceptions

    def events(self) -> Tuple[Event, ...]:
        """The cart's events since the previous tick, oldest first."""
        return self._current("events").events

    def poll_event(self) -> Optional[Event]:
        """vcart_poll_event(): the tick's events one at a time, then None."""
        evs = self._current("poll_event").events
        if self._polled >= len(evs):
            return None
        self._polled += 1
        return evs[self._polled - 1]

    def events_lost(self) -> int:
        """vcart_events_lost(): events beyond those the tick carries."""
        return self._current("events_lost").events_lost

    def period(self) -> float:
        """vcart_period(): s, the cart's control cycle."""
        return self.welcome.vcart_period

    def reading(self, sensor: str) -> Optional[Reading]:
        """The sensor's latest reading at the tick, or None (no reading yet,
        or not subscribed)."""
        return self._current("reading").sensors.get(sensor)

    def truth(self) -> Truth:
        """Ground truth at the tick (subscribe ``truth``: test harnesses only)."""
        t = self._current("truth").truth
        if t is None:
            raise RuntimeError("truth: the tick has none (subscribe 'truth')")
        return t

    def refused(self) -> Tuple[Refusal, ...]:
        """The calls of the previous reply that were refused."""
        return self._current("refused").refused

    # --- the virtual cart's commands -----------------------------------------

    def _queue(self, call: Dict[str, Any]) -> None:
        if self.tick is None or self._replied:
            raise RuntimeError(
                f"{call['call']}: no tick to reply to (calls go into a tick's reply)"
            )
        if len(self._calls) >= CALLS_MAX:
            raise ValueError(f"{call['call']}: at most {CALLS_MAX} calls in one reply")
        self._calls.append(call)

    def bicycle(
        self,
        length: float,
        velocity: float,
        acceleration: float,
        curvature: float = 0.0,
        curvature_rate: float = 0.0,
    ) -> None:
        """vcart_bicycle() (:func:`marie.calls.bicycle`)."""
        self._queue(_calls.bicycle(length, velocity, acceleration, curvature, curvature_rate))

    def wheelchair(
        self,
        acceleration: float,
        length: float = 0.0,
        angle: float = 0.0,
        velocity: float = 0.0,
        turn_rate: float = 0.0,
        turn_acceleration: float = 0.0,
    ) -> None:
        """vcart_wheelchair() (:func:`marie.calls.wheelchair`)."""
        self._queue(
            _calls.wheelchair(acceleration, length, angle, velocity, turn_rate, turn_acceleration)
        )

    def stop(self, acceleration: float = 0.0) -> None:
        """vcart_stop(): m/s^2, 0 the cart's limit."""
        self._queue(_calls.stop(acceleration))

    def reset(self, exceptions: Union[int, str, Sequence[str]] = "all") -> None:
        """vcart_reset(): names, "bumpers", "all" or a mask."""
        self._queue(_calls.reset(exceptions))

    def set_pose(self, x: float, y: float, theta: float) -> None:
        """vcart_set_pose(): m, m, rad."""
        self._queue(_calls.set_pose(x, y, theta))

    def log(self, text: str) -> None:
        """Text for events.csv (a ``module`` event of the robot) with this
        tick's reply; several are joined with "; ", cut at 1000 bytes."""
        if not isinstance(text, str):
            raise ValueError(f"log: a string, got {text!r}")
        self._log.append(text)


def connect(
    endpoint: Optional[str] = None,
    name: Optional[str] = None,
    robot: Optional[str] = None,
    rate: Optional[float] = None,
    latency: Optional[float] = None,
    phase: Optional[float] = None,
    subscribe: Optional[Sequence[str]] = None,
    sensors: Optional[Sequence[str]] = None,
    timeout: Optional[float] = None,
) -> Module:
    """Connects a module to the server and returns it welcomed.

    endpoint: the server's (default ``$MARIE_ENDPOINT``); name: the
    module's name in the scenario's ``modules:`` (default
    ``$MARIE_MODULE``); robot (default ``$MARIE_ROBOT``), rate (Hz),
    latency (s) and phase (s): optional, the scenario's entry decides and a
    value that contradicts it is refused; subscribe: what each tick carries
    (default pose, status, events); sensors: names or shell wildcards of the
    sensors sent (default all, when ``sensors`` is subscribed); timeout:
    wall-clock seconds to wait for any message (default: no limit; a module
    started by marie gives up when marie is gone).

    Raises :class:`ServerError` when the server refuses the hello,
    ``TimeoutError`` past the timeout, ``ValueError`` for a bad argument.
    """
    endpoint = endpoint or os.environ.get("MARIE_ENDPOINT")
    name = name or os.environ.get("MARIE_MODULE")
    if robot is None:
        robot = os.environ.get("MARIE_ROBOT") or None
    if not endpoint:
        raise ValueError("connect: no endpoint given and MARIE_ENDPOINT is not set")
    if not name:
        raise ValueError("connect: no module name given and MARIE_MODULE is not set")
    return Module(endpoint, name, robot, rate, latency, phase, subscribe, sensors, timeout)
