"""The exception hierarchy: one base, subclasses that carry the offending values.

Every message says what is wrong and what would be valid, so that the command-line tool can
print it as one line.
"""

from __future__ import annotations

__all__ = [
    "BipedError",
    "InfeasiblePlanError",
    "JointLimitError",
    "RunStoppedError",
    "UnreachableError",
    "ValidationError",
]


class BipedError(Exception):
    """Base class of every error raised on purpose by biped.

    Attributes:
        exit_status: The command line's exit status for it (2: bad input, the default).
    """

    exit_status: int = 2


class RunStoppedError(BipedError):
    """A run on the robot stopped safely before it completed (exit status 3).

    Attributes:
        reason: The stop reason (e.g. ``"board_watchdog"``, ``"link_timeout"``).
    """

    exit_status = 3

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(f"stopped safely ({reason}): {message}")


class ValidationError(BipedError, ValueError):
    """A parameter is outside its valid range.

    Attributes:
        field: Name of the parameter, as the user spells it (file key or option).
        value: The offending value.
        valid: Human-readable description of the valid range.
    """

    def __init__(self, field: str, value: object, valid: str) -> None:
        self.field = field
        self.value = value
        self.valid = valid
        super().__init__(f"{field} = {value!r} is invalid: must be {valid}")


class UnreachableError(BipedError):
    """A pose asks a leg for more than it can reach.

    Attributes:
        time_s: Time of the first offending sample in [s].
        leg: Which leg ("right" or "left").
        required_m: Hip-ankle distance the pose needs in [m].
        available_m: Longest hip-ankle distance the leg has in [m] (thigh + shank).
    """

    def __init__(self, time_s: float, leg: str, required_m: float, available_m: float) -> None:
        self.time_s = time_s
        self.leg = leg
        self.required_m = required_m
        self.available_m = available_m
        super().__init__(
            f"{leg} leg cannot reach at t = {time_s:.4f} s: hip-ankle distance "
            f"{required_m:.4f} m needed, {available_m:.4f} m available; "
            "shorten the step, lower the hip or raise the swing apex less"
        )


class JointLimitError(BipedError):
    """A joint trajectory leaves its allowed range.

    Attributes:
        joint: Joint name.
        time_s: Time of the first offending sample in [s].
        value_rad: The offending angle in [rad].
        lower_rad: Lower limit in [rad].
        upper_rad: Upper limit in [rad].
    """

    def __init__(
        self, joint: str, time_s: float, value_rad: float, lower_rad: float, upper_rad: float
    ) -> None:
        self.joint = joint
        self.time_s = time_s
        self.value_rad = value_rad
        self.lower_rad = lower_rad
        self.upper_rad = upper_rad
        super().__init__(
            f"joint {joint} leaves its range at t = {time_s:.4f} s: "
            f"{_deg(value_rad):.2f} deg not in [{_deg(lower_rad):.2f}, {_deg(upper_rad):.2f}] deg"
        )


class InfeasiblePlanError(BipedError):
    """A walking plan whose own ZMP leaves its own support: no controller walks it stably.

    Attributes:
        robot: Robot name.
        margin_m: The plan's smallest ZMP margin in its support in [m] (negative: outside).
        time_s: When the plan reaches it in [s].
    """

    def __init__(self, robot: str, margin_m: float, time_s: float) -> None:
        self.robot = robot
        self.margin_m = margin_m
        self.time_s = time_s
        super().__init__(
            f"{robot}'s plan puts its ZMP {-1000.0 * margin_m:.1f} mm outside its own support "
            f"polygon at t = {time_s:.2f} s, a walk no controller can keep stable; plan a "
            "slower or shorter step (or, for planar6, --hip zmp), or pass --force to simulate "
            "it anyway"
        )


def _deg(angle_rad: float) -> float:
    return angle_rad * 57.29577951308232
