"""Name look-ups in a plant that fail with the closest names in the model, not a bare KeyError."""

from __future__ import annotations

import difflib


def _unknown(kind: str, name: str, what: str, description, candidates) -> ValueError:
    close = difflib.get_close_matches(name, candidates, n=3, cutoff=0.5)
    hint = f"; closest in the model: {', '.join(close)}" if close else ""
    return ValueError(f"robot {description.name}: {what}: unknown {kind} {name!r}{hint}")


def require_body(plant, instance, name: str, what: str, description):
    if plant.HasBodyNamed(name, instance):
        return plant.GetBodyByName(name, instance)
    names = [plant.get_body(i).name() for i in plant.GetBodyIndices(instance)]
    raise _unknown("body", name, what, description, names)


def require_frame(plant, instance, name: str, what: str, description):
    if plant.HasFrameNamed(name, instance):
        return plant.GetFrameByName(name, instance)
    names = [plant.get_frame(i).name() for i in plant.GetFrameIndices(instance)]
    raise _unknown("frame", name, what, description, names)


def require_joint(plant, instance, name: str, what: str, description):
    if plant.HasJointNamed(name, instance):
        return plant.GetJointByName(name, instance)
    names = [plant.get_joint(i).name() for i in plant.GetJointIndices(instance)]
    raise _unknown("joint", name, what, description, names)
