"""How few steps a walk may have, and why: one wording for every command that takes ``--steps``.

A walk from standing is at least a half step out of standstill and a closing half step (2
swings): ``biped gait`` plans no fewer, and a free ``biped walk`` walks no fewer. Seed 000's
hung experiment needs a third, steady step: its errors (Tables 6.1-6.2) are measured on the
steps between the start-up and the stop, so with 2 there would be none to measure.
"""

from __future__ import annotations

from biped.errors import ValidationError

__all__ = ["FEWEST_STEPS", "FEWEST_STEPS_MEASURED", "check_steps"]

FEWEST_STEPS = 2
"""Fewest steps of any walk: a half step out of standstill and a closing half step."""

FEWEST_STEPS_MEASURED = 3
"""Fewest steps of a walk measured at steady state (planar6 hung: a start-up step, a steady
step and a stop)."""

_WHY = {
    FEWEST_STEPS: "a walk is at least a half step out of standstill and a closing half step",
    FEWEST_STEPS_MEASURED: (
        "a start-up step, a steady step and a stop: its errors are measured on the steady "
        "steps; a free walk takes 2"
    ),
}


def check_steps(steps: object, fewest: int = FEWEST_STEPS, when: str = "") -> None:
    """Refuse a ``--steps`` that is not a whole number of at least ``fewest``.

    Args:
        steps: The number asked for.
        fewest: :data:`FEWEST_STEPS`, or :data:`FEWEST_STEPS_MEASURED` for a walk measured
            at steady state.
        when: Where this minimum holds, for the message (``"with --hung"``); empty: always.

    Raises:
        ValidationError: Naming ``--steps``, the value, the minimum and why.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < fewest:
        where = f" {when}" if when else ""
        why = _WHY.get(fewest)
        reason = f" ({why})" if why else ""
        raise ValidationError("--steps", steps, f"an integer >= {fewest}{where}{reason}")
