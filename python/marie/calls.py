"""The calls a reply carries, as the JSON objects the protocol defines.

Each function checks its arguments (finite numbers, integers in the
ranges the C structs allow) and returns the call's object, keys in a fixed
order so that the same call gives the same bytes. The virtual cart's
calls take the fields of its C structs (vcart_bicycle_segment,
vcart_wheelchair_segment, ...) in SI units; the PMC driver's take the C
parameters' names, in the chip's units (ticks, ticks/s, ticks/s^2).
A value the cart or the board refuses when the call runs comes back in the
next tick's ``refused`` (:class:`marie.Refusal`).
"""

from __future__ import annotations

from typing import Any, Dict, Sequence, Union

from .data import EXCEPTIONS, exceptions_mask
from .protocol import check_int, check_number

__all__ = [
    "bicycle",
    "wheelchair",
    "stop",
    "reset",
    "set_pose",
    "pmc_set_filter",
    "pmc_load_trajectory",
    "pmc_start",
    "pmc_stop",
    "pmc_define_home",
    "pmc_set_index_position",
    "pmc_set_breakpoint",
    "pmc_set_position_error_limit",
    "pmc_reset_status",
    "PMC_AXES",
    "STOP_KINDS",
    "TRAJECTORY_MODES",
]

Call = Dict[str, Any]

PMC_AXES = 4
"""Axes of the PMC board (four LM628 chips)."""

STOP_KINDS = ("smooth", "abrupt", "motor_off")
"""pmc_stop kinds (PMC_STOP_*)."""

TRAJECTORY_MODES = ("position", "velocity")
"""pmc_trajectory modes (PMC_MODE_*)."""

_I32 = 2**31 - 1


def _n(where: str, name: str, value: Any) -> float:
    return check_number(where, name, value)


def bicycle(
    length: float,
    velocity: float,
    acceleration: float,
    curvature: float = 0.0,
    curvature_rate: float = 0.0,
) -> Call:
    """A bicycle segment (vcart_bicycle): ``length`` m of path from the
    present position at the signed cruise ``velocity`` (m/s, < 0
    reverses), ramped at ``acceleration`` (m/s^2, > 0), toward
    ``curvature`` (1/m) at ``curvature_rate`` (1/(m s); 0: the cart's
    limit). It replaces the segment running."""
    w = "bicycle"
    return {
        "call": "bicycle",
        "length": _n(w, "length", length),
        "velocity": _n(w, "velocity", velocity),
        "acceleration": _n(w, "acceleration", acceleration),
        "curvature": _n(w, "curvature", curvature),
        "curvature_rate": _n(w, "curvature_rate", curvature_rate),
    }


def wheelchair(
    acceleration: float,
    length: float = 0.0,
    angle: float = 0.0,
    velocity: float = 0.0,
    turn_rate: float = 0.0,
    turn_acceleration: float = 0.0,
) -> Call:
    """A wheelchair segment (vcart_wheelchair): ``length`` m at the signed
    ``velocity`` (m/s) with yaw rate ``turn_rate`` (rad/s), or with
    velocity 0 a turn on the spot by ``angle`` (rad); ``acceleration``
    (m/s^2) and ``turn_acceleration`` (rad/s^2, 0: the cart's limit) ramp
    them."""
    w = "wheelchair"
    return {
        "call": "wheelchair",
        "length": _n(w, "length", length),
        "angle": _n(w, "angle", angle),
        "velocity": _n(w, "velocity", velocity),
        "acceleration": _n(w, "acceleration", acceleration),
        "turn_rate": _n(w, "turn_rate", turn_rate),
        "turn_acceleration": _n(w, "turn_acceleration", turn_acceleration),
    }


def stop(acceleration: float = 0.0) -> Call:
    """Stop (vcart_stop) at ``acceleration`` (m/s^2; 0: the cart's limit)."""
    return {"call": "stop", "acceleration": _n("stop", "acceleration", acceleration)}


def reset(exceptions: Union[int, str, Sequence[str]] = "all") -> Call:
    """Clear latched exceptions (vcart_reset): names of
    :data:`marie.EXCEPTIONS`, ``"bumpers"`` or ``"all"``, or a VCART_EXC_*
    mask. A bumper still pressed is refused (next tick's ``refused``)."""
    if isinstance(exceptions, str):
        exceptions = [exceptions]
    mask = exceptions_mask(exceptions)
    return {"call": "reset", "exceptions": [n for i, n in enumerate(EXCEPTIONS) if mask & (1 << i)]}


def set_pose(x: float, y: float, theta: float) -> Call:
    """Tell the dead reckoning where the cart is (vcart_set_pose): x, y in
    m, theta in rad."""
    w = "set_pose"
    return {
        "call": "set_pose",
        "x": _n(w, "x", x),
        "y": _n(w, "y", y),
        "theta": _n(w, "theta", theta),
    }


# --- the PMC driver (pmc.h) ----------------------------------------------------


def _axis(where: str, axis: Any) -> int:
    return check_int(where, "axis", axis, 0, PMC_AXES - 1)


def pmc_set_filter(
    axis: int, kp: int, ki: int, kd: int, il: int, derivative_interval: float
) -> Call:
    """pmc_set_filter: the PID of one axis (gains and integration limit
    0..32767, the derivative interval in s)."""
    w = "pmc set_filter"
    return {
        "call": "pmc",
        "fn": "set_filter",
        "axis": _axis(w, axis),
        "kp": check_int(w, "kp", kp, 0, 32767),
        "ki": check_int(w, "ki", ki, 0, 32767),
        "kd": check_int(w, "kd", kd, 0, 32767),
        "il": check_int(w, "il", il, 0, 32767),
        "derivative_interval": _n(w, "derivative_interval", derivative_interval),
    }


def pmc_load_trajectory(
    axis: int,
    mode: str,
    acceleration: float,
    velocity: float,
    position: int = 0,
    relative: bool = False,
) -> Call:
    """pmc_load_trajectory: ``mode`` "position" (a trapezoid to
    ``position`` ticks, at cruise ``velocity`` ticks/s > 0) or "velocity"
    (ramp to the signed ``velocity``), at ``acceleration`` ticks/s^2;
    ``relative``: the position counts from the present desired position.
    It takes effect at the next :func:`pmc_start`."""
    w = "pmc load_trajectory"
    if mode not in TRAJECTORY_MODES:
        raise ValueError(f"{w}: 'mode' must be one of {', '.join(TRAJECTORY_MODES)}, got {mode!r}")
    if not isinstance(relative, bool):
        raise ValueError(f"{w}: 'relative' must be true or false, got {relative!r}")
    return {
        "call": "pmc",
        "fn": "load_trajectory",
        "axis": _axis(w, axis),
        "mode": mode,
        "acceleration": _n(w, "acceleration", acceleration),
        "velocity": _n(w, "velocity", velocity),
        "position": check_int(w, "position", position, -_I32 - 1, _I32),
        "relative": relative,
    }


def pmc_start(axis_mask: int) -> Call:
    """pmc_start: begin the loaded trajectories of the axes in the mask
    (bit i = axis i) at the same sample."""
    w = "pmc start"
    return {
        "call": "pmc",
        "fn": "start",
        "axis_mask": check_int(w, "axis_mask", axis_mask, 1, (1 << PMC_AXES) - 1),
    }


def pmc_stop(axis: int, kind: str = "smooth") -> Call:
    """pmc_stop: ``kind`` "smooth" (decelerate), "abrupt" (hold where it
    is) or "motor_off"."""
    w = "pmc stop"
    if kind not in STOP_KINDS:
        raise ValueError(f"{w}: 'kind' must be one of {', '.join(STOP_KINDS)}, got {kind!r}")
    return {"call": "pmc", "fn": "stop", "axis": _axis(w, axis), "kind": kind}


def pmc_define_home(axis: int) -> Call:
    """pmc_define_home: the present position becomes 0."""
    return {"call": "pmc", "fn": "define_home", "axis": _axis("pmc define_home", axis)}


def pmc_set_index_position(axis: int) -> Call:
    """pmc_set_index_position: latch the position at the next index pulse."""
    return {
        "call": "pmc",
        "fn": "set_index_position",
        "axis": _axis("pmc set_index_position", axis),
    }


def pmc_set_breakpoint(axis: int, position: int, relative: bool = False) -> Call:
    """pmc_set_breakpoint: a status bit when the axis passes ``position``
    ticks (``relative``: from the present desired position)."""
    w = "pmc set_breakpoint"
    if not isinstance(relative, bool):
        raise ValueError(f"{w}: 'relative' must be true or false, got {relative!r}")
    return {
        "call": "pmc",
        "fn": "set_breakpoint",
        "axis": _axis(w, axis),
        "position": check_int(w, "position", position, -_I32 - 1, _I32),
        "relative": relative,
    }


def pmc_set_position_error_limit(axis: int, ticks: int, stop: bool = False) -> Call:
    """pmc_set_position_error_limit: the chip's excessive-error limit in
    ticks (0..32767); ``stop``: the motor is turned off when it is passed."""
    w = "pmc set_position_error_limit"
    if not isinstance(stop, bool):
        raise ValueError(f"{w}: 'stop' must be true or false, got {stop!r}")
    return {
        "call": "pmc",
        "fn": "set_position_error_limit",
        "axis": _axis(w, axis),
        "ticks": check_int(w, "ticks", ticks, 0, 32767),
        "stop": stop,
    }


def pmc_reset_status(axis: int, bits: int) -> Call:
    """pmc_reset_status: clear the status bits given (0..255)."""
    w = "pmc reset_status"
    return {
        "call": "pmc",
        "fn": "reset_status",
        "axis": _axis(w, axis),
        "bits": check_int(w, "bits", bits, 0, 255),
    }
