"""The module protocol's frames: one JSON object per ZeroMQ frame.

Every message is one UTF-8 JSON object of at most :data:`MAX_BYTES` bytes
with ``"v": 1`` and a ``"type"`` (docs/protocol.md). JSON has no NaN or
infinity, and neither has the protocol: :func:`encode` refuses them rather
than writing the ``NaN`` that Python's json module would, and
:func:`decode` refuses them when a peer sends them.

The encoding is deterministic (keys in the order given, no spaces, floats
as Python's shortest repr): the same calls give the same bytes.
"""

from __future__ import annotations

import json
import math
import numbers
from typing import Any, Dict, Mapping, NoReturn

__all__ = [
    "VERSION",
    "MAX_BYTES",
    "MAX_SERVER_BYTES",
    "ProtocolError",
    "encode",
    "decode",
    "check_number",
    "check_int",
]

VERSION = 1
"""The protocol version this package speaks (the ``v`` of every message)."""

MAX_BYTES = 65536
"""The largest frame a module sends, bytes (MARIE_PROTO_MAX_BYTES)."""

MAX_SERVER_BYTES = 16 * 1024 * 1024
"""The largest frame the server sends, bytes (MARIE_PROTO_MAX_SERVER_BYTES):
a tick with large sensor readings."""


class ProtocolError(ValueError):
    """A message that breaks the protocol: malformed, too large, of the
    wrong version, or a field that is missing, of the wrong type or not a
    finite number. The message names the field."""


def _refuse_constant(name: str) -> NoReturn:
    raise ProtocolError(
        f"'{name}' is not a number the protocol allows (NaN and infinity are refused)"
    )


def encode(msg: Mapping[str, Any]) -> bytes:
    """The frame of one message: compact UTF-8 JSON.

    Raises :class:`ProtocolError` for a NaN or an infinity anywhere in the
    message, for a value JSON cannot hold, and for a frame larger than
    :data:`MAX_BYTES`.
    """
    try:
        text = json.dumps(msg, allow_nan=False, separators=(",", ":"), ensure_ascii=False)
    except ValueError as e:
        raise ProtocolError(f"{msg.get('type', 'message')}: {e}") from None
    except TypeError as e:
        raise ProtocolError(f"{msg.get('type', 'message')}: {e}") from None
    frame = text.encode("utf-8")
    if len(frame) > MAX_BYTES:
        raise ProtocolError(
            f"{msg.get('type', 'message')}: {len(frame)} bytes, over the limit of {MAX_BYTES}"
        )
    return frame


def decode(frame: bytes, limit: int = MAX_SERVER_BYTES) -> Dict[str, Any]:
    """One received frame as a dict, checked: at most ``limit`` bytes,
    UTF-8, one JSON object, ``v`` equal to :data:`VERSION`, ``type`` a
    string. Raises :class:`ProtocolError` otherwise."""
    if len(frame) > limit:
        raise ProtocolError(f"message of {len(frame)} bytes, over the limit of {limit}")
    try:
        text = frame.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ProtocolError(f"message is not UTF-8: {e}") from None
    try:
        msg = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as e:
        raise ProtocolError(
            f"message is not JSON: {e.msg} at line {e.lineno}, column {e.colno}"
        ) from None
    if not isinstance(msg, dict):
        raise ProtocolError("message is not a JSON object")
    v = msg.get("v")
    if v != VERSION or isinstance(v, bool):
        raise ProtocolError(f"message of protocol version {v!r}; this client speaks {VERSION}")
    if not isinstance(msg.get("type"), str):
        raise ProtocolError("message has no 'type' string")
    return msg


def check_number(where: str, name: str, value: Any) -> float:
    """value as a float when it is a finite real number (not a bool; NumPy
    scalars are real numbers too); raises :class:`ValueError` naming
    ``where`` and ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{where}: '{name}' must be a number, got {value!r}")
    f = float(value)
    if not math.isfinite(f):
        raise ValueError(f"{where}: '{name}' must be finite, got {f!r}")
    return f


def check_int(where: str, name: str, value: Any, lo: int, hi: int) -> int:
    """value as an int when it is a whole number in [lo, hi] (not a bool);
    raises :class:`ValueError` naming ``where``, ``name`` and the range
    otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{where}: '{name}' must be an integer, got {value!r}")
    i = int(value)
    if i < lo or i > hi:
        raise ValueError(f"{where}: '{name}' must be in [{lo}, {hi}], got {i}")
    return i
