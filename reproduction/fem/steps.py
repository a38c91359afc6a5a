"""A scene's finite-element steps as the continuation's settings: the one place where the `Stepping` of
[fem] or [postbuckling] (`reproduction.scene.settings.Stepping`) becomes a `continuation.Settings`."""

from __future__ import annotations

import dataclasses

from reproduction import continuation
from reproduction.errors import InputError
from reproduction.scene.settings import Stepping

__all__ = ["arclength_settings", "direction_of"]


def direction_of(side: str) -> int:
    """The initial sign of the stepped load on a side of the loading path: -1 compression, +1 extension."""
    if side not in ("compression", "extension"):
        raise InputError(f"side {side!r}: expected compression or extension")
    return -1 if side == "compression" else 1


def arclength_settings(steps: Stepping, direction: int, base: continuation.Settings | None = None,
                       **changes) -> continuation.Settings:
    """The continuation settings of a path stepped by `steps`.

    Args:
        steps: ds, ds_min, ds_max, max_steps (a `FemSettings`, a `PostbucklingSettings` or a `Stepping`).
        direction: the initial sign of the stepped load (`direction_of`).
        base: the settings the path changes otherwise (default: `continuation.Settings()`).
        changes: further fields of `continuation.Settings`, over the steps' own.

    Returns:
        `base` with the steps, the direction and the changes.
    """
    values = {"ds": steps.ds, "ds_min": steps.ds_min, "ds_max": steps.ds_max, "max_steps": steps.max_steps,
              "direction": direction, **changes}
    return dataclasses.replace(continuation.Settings() if base is None else base, **values)
