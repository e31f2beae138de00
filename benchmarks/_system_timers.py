"""Per-subsystem wall time of a simulation, from timers around each Python callback.

:func:`install` wraps the callbacks that LeafSystems declare from then on (output port
calculations, periodic and initialisation updates and publishes) in a timer that charges each
call's *own* time (less the time of the callbacks it triggers, e.g. an input port's upstream
calculation) to the system that declared it. Call it before building the diagram. A timer costs
about a microsecond a call, a few per tick: far less than cProfile, which charges every Python
call and makes Python-heavy systems look several times dearer than they are.

What the timers do not see (the total less their sum) is the plant, SceneGraph, loggers and
Drake's framework in C++.

The clock is this thread's CPU time (``time.thread_time``), not the wall clock: on a machine
shared with other simulations, wall time also counts the time the process waits for a core,
which varies 2x from minute to minute; CPU time varies far less.
"""

import time

from pydrake.systems.framework import LeafSystem

_DECLARATIONS = (
    "DeclareVectorOutputPort",
    "DeclareAbstractOutputPort",
    "DeclarePeriodicDiscreteUpdateEvent",
    "DeclarePeriodicPublishEvent",
    "DeclarePeriodicUnrestrictedUpdateEvent",
    "DeclareInitializationDiscreteUpdateEvent",
    "DeclareInitializationPublishEvent",
    "DeclareInitializationUnrestrictedUpdateEvent",
    "DeclareForcedPublishEvent",
)

clock = time.thread_time
#: id(system) -> [system, own seconds]
totals = {}
_children = [0.0]  # time of nested callbacks, per level of the call stack


def _timed(system, callback):
    entry = totals.setdefault(id(system), [system, 0.0])

    def timed(*args, **kwargs):
        _children.append(0.0)
        start = clock()
        try:
            return callback(*args, **kwargs)
        finally:
            elapsed = clock() - start
            entry[1] += elapsed - _children.pop()
            _children[-1] += elapsed

    return timed


def _wrapping(original):
    def declare(self, *args, **kwargs):
        args = [_timed(self, a) if callable(a) else a for a in args]
        kwargs = {k: _timed(self, v) if callable(v) else v for k, v in kwargs.items()}
        return original(self, *args, **kwargs)

    return declare


def install() -> None:
    """Wraps the callbacks of every LeafSystem declared from now on (idempotent)."""
    for name in _DECLARATIONS:
        original = getattr(LeafSystem, name, None)
        if original is not None and not getattr(original, "_timed", False):
            wrapped = _wrapping(original)
            wrapped._timed = True
            setattr(LeafSystem, name, wrapped)


def reset() -> None:
    for entry in totals.values():
        entry[1] = 0.0


def by_name() -> dict:
    """{system name: own seconds since the last :func:`reset`} (systems of one name summed)."""
    result = {}
    for system, seconds in totals.values():
        result[system.get_name()] = result.get(system.get_name(), 0.0) + seconds
    return result
