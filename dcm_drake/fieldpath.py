"""Dotted field paths into YAML-loadable dataclasses (e.g. ``controller.k_xi``, ``pushes.0.body``).

A path is checked against the dataclass fields and their type annotations, so a sweep over a
misspelled field or with a value of the wrong type is rejected before anything runs. Integer
segments index into list fields (``pushes.0.force_N``). Values are converted the way Drake's
typed YAML loader would (an int where a float is declared becomes a float; a mapping where a
dataclass is declared becomes that dataclass).
"""

from __future__ import annotations

import dataclasses
import functools
import typing


@functools.lru_cache(maxsize=None)
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _list_item_type(tp):
    """The item type of a ``List[T]`` annotation, or None if ``tp`` is not a list type."""
    if typing.get_origin(tp) is list:
        (item,) = typing.get_args(tp) or (typing.Any,)
        return item
    return None


def field_type(root, path: str):
    """The annotated type at ``path`` in the dataclass ``root``; ValueError naming the bad segment."""
    if not path or any(not segment for segment in path.split(".")):
        raise ValueError(f"field path {path!r}: empty segment")
    tp = root
    for depth, segment in enumerate(path.split(".")):
        where = ".".join(path.split(".")[:depth]) or root.__name__
        item = _list_item_type(tp)
        if item is not None:
            if not segment.isdigit():
                raise ValueError(f"unknown field {path!r}: {where} is a list, index it with a number, not {segment!r}")
            tp = item
        elif dataclasses.is_dataclass(tp):
            hints = _hints(tp)
            if segment not in hints:
                raise ValueError(f"unknown field {path!r}: {where} has no field {segment!r} (it has: {', '.join(hints)})")
            tp = hints[segment]
        else:
            raise ValueError(f"unknown field {path!r}: {where} is a {_name(tp)}, it has no field {segment!r}")
    return tp


def _name(tp) -> str:
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def coerce(tp, value, path: str):
    """``value`` checked against the annotation ``tp`` and converted; ValueError naming ``path``."""
    wrong = ValueError(f"field {path!r}: expected {_name(tp)}, got {value!r} ({type(value).__name__})")
    if typing.get_origin(tp) is typing.Union:
        for option in typing.get_args(tp):
            if option is type(None) and value is None:
                return None
            try:
                return coerce(option, value, path)
            except ValueError:
                continue
        raise wrong
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise wrong
    if tp in (int, float):
        # bool is an int in Python, but `true` for a gain is a mistake, not 1.
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (tp is int and not isinstance(value, int)):
            raise wrong
        return tp(value)
    if tp is str:
        if isinstance(value, str):
            return value
        raise wrong
    item = _list_item_type(tp)
    if item is not None:
        if not isinstance(value, (list, tuple)):
            raise wrong
        return [coerce(item, v, f"{path}.{k}") for k, v in enumerate(value)]
    if typing.get_origin(tp) is dict:
        if not isinstance(value, dict):
            raise wrong
        key_type, item = typing.get_args(tp)
        return {coerce(key_type, k, f"{path} key"): coerce(item, v, f"{path}.{k}") for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, dict):
            raise wrong
        hints = _hints(tp)
        for key in value:
            if key not in hints:
                raise ValueError(f"unknown field {path + '.' + str(key)!r}: {_name(tp)} has no field {key!r}")
        return tp(**{key: coerce(hints[key], v, f"{path}.{key}") for key, v in value.items()})
    if tp is typing.Any:
        return value
    raise ValueError(f"field {path!r}: its type {_name(tp)} cannot be swept")


def _step(obj, segment: str, path: str):
    if isinstance(obj, list):
        index = int(segment)
        if index >= len(obj):
            raise ValueError(f"field {path!r}: index {index} out of range (the list has {len(obj)} items)")
        return index
    return segment


def with_fields(scenario, fields: dict):
    """A deep copy of the dataclass ``scenario`` with ``fields`` (dotted path -> value) set, each
    value checked against its field's type and converted (:func:`coerce`)."""
    import copy

    changed = copy.deepcopy(scenario)
    for path, value in fields.items():
        set_path(changed, path, coerce(field_type(type(scenario), path), value, path))
    return changed


def set_path(obj, path: str, value) -> None:
    """Sets the field at ``path`` in the dataclass instance ``obj`` (value already coerced)."""
    *parents, last = path.split(".")
    for segment in parents:
        key = _step(obj, segment, path)
        obj = obj[key] if isinstance(obj, list) else getattr(obj, key)
    key = _step(obj, last, path)
    if isinstance(obj, list):
        obj[key] = value
    else:
        setattr(obj, key, value)
