"""The page's commands to the run (``POST /api/control``), checked before the run sees them: a
JSON object with an ``action`` and that action's fields, every field of the right type and
range, or a UserError naming what is wrong (the server's 400 answer)."""

from __future__ import annotations

from alpha69.errors import UserError, clip

__all__ = ["check_command", "ACTIONS", "MAX_SPEED", "MAX_STEPS"]

MAX_SPEED = 1000.0       # x real time; faster is "max"
MAX_STEPS = 10_000       # steps one command may ask for
# action -> its fields: name -> (type, required)
ACTIONS = {
    "run": {}, "pause": {},
    "step": {"by": (str, True), "n": (int, False)},
    "speed": {"speed": ((str, int, float), True)},
    "upset": {"word": (str, False), "bit": (int, False)},
    "fly": {"machine": (str, False), "engine": (str, False), "fc": (int, False),
            "maneuver": (str, False), "turbulence": (str, False),
            "seconds": ((int, float), False)},
}


def _typed(value, types) -> bool:
    if isinstance(value, bool):                  # JSON true is not a number here
        return False
    return isinstance(value, types)


def check_command(command, feed=None) -> dict:
    """``command`` checked (see the module docstring); ``speed`` as a float, or None for "as
    fast as it goes"."""
    if not isinstance(command, dict):
        raise UserError("a command is a JSON object with an \"action\"")
    action = command.get("action")
    if not isinstance(action, str) or action not in ACTIONS:
        raise UserError(f"action {clip(repr(action))}: one of {', '.join(ACTIONS)}")
    fields = ACTIONS[action]
    extra = sorted(set(command) - set(fields) - {"action"})
    if extra:
        raise UserError(f"{action}: unknown field(s) {clip(', '.join(extra))}")
    out = {"action": action}
    for name, (types, required) in fields.items():
        if name not in command or command[name] is None:
            if required:
                raise UserError(f"{action}: give {name!r}")
            continue
        if not _typed(command[name], types):
            raise UserError(f"{action}: {name} {clip(repr(command[name]))} has the wrong type")
        out[name] = command[name]
    if action == "step":
        steps = ["sample", *(dict(feed.steps) if feed is not None else {})]
        if out["by"] not in steps:
            raise UserError(f"step by {clip(repr(out['by']))}: one of {', '.join(steps)}")
        if not 1 <= out.get("n", 1) <= MAX_STEPS:
            raise UserError(f"step: n {out['n']} out of 1..{MAX_STEPS}")
    if action == "speed":
        out["speed"] = _speed(out["speed"])
    return out


def _speed(value) -> float | None:
    if value == "max":
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise UserError(f"speed {clip(repr(value))}: a number (x real time) or \"max\"") \
            from None
    if not 0.01 <= x <= MAX_SPEED:
        raise UserError(f"speed {x:g}: give 0.01 to {MAX_SPEED:g} (x real time) or \"max\"")
    return x
