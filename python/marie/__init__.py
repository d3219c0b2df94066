"""marie: a controller for the marie simulator as a process of its own.

The Python client of the module protocol (docs/protocol.md): a module
connects to ``marie serve`` (or to ``marie run`` of a scenario that names
it in ``modules:``), is sent its robot's inputs at each of its ticks and
answers with virtual-cart and PMC driver calls::

    import marie

    with marie.connect() as m:     # MARIE_ENDPOINT, MARIE_MODULE, MARIE_ROBOT
        for tick in m.ticks():
            if tick.seq == 0:
                m.bicycle(length=2.0, velocity=0.5, acceleration=0.5)

The calls mirror the C client's (vcart.h and pmc.h on proxy handles):
:meth:`Module.bicycle`, :meth:`Module.wheelchair`, :meth:`Module.stop`,
:meth:`Module.reset`, :meth:`Module.set_pose`, ``Module.pmc.*``; the
reads :meth:`Module.estimate`, :meth:`Module.get_state`,
:meth:`Module.poll_event` answer from the tick. docs/python.md has the
whole API and a worked example.
"""

from . import calls
from .data import (
    EXCEPTIONS,
    HAVE_NUMPY,
    End,
    Event,
    Filter,
    Mount,
    PmcAxis,
    Pose,
    Reading,
    Readings,
    Refusal,
    SensorInfo,
    Status,
    Tick,
    Truth,
    Welcome,
)
from .module import CALLS_MAX, LOG_MAX_BYTES, SUBSCRIBE, Module, Pmc, ServerError, connect
from .protocol import MAX_BYTES, MAX_SERVER_BYTES, VERSION, ProtocolError, decode, encode

__version__ = "0.1.0"

__all__ = [
    "calls",
    "connect",
    "Module",
    "Pmc",
    "ServerError",
    "ProtocolError",
    "encode",
    "decode",
    "VERSION",
    "MAX_BYTES",
    "MAX_SERVER_BYTES",
    "CALLS_MAX",
    "LOG_MAX_BYTES",
    "SUBSCRIBE",
    "EXCEPTIONS",
    "HAVE_NUMPY",
    "End",
    "Event",
    "Filter",
    "Mount",
    "PmcAxis",
    "Pose",
    "Reading",
    "Readings",
    "Refusal",
    "SensorInfo",
    "Status",
    "Tick",
    "Truth",
    "Welcome",
]
