"""``biped view``: open a robot's MuJoCo model in MuJoCo's viewer, standing still.

The model is the one ``biped model`` writes (free-standing by default, ``--hung`` or
``--stand`` for the others) at its reference pose (the model's ``qpos0``: the joint angles
at zero, the trunk where the model puts it), shown with physics paused: nothing moves
until the window is closed (or ``--duration`` has passed). ``biped walk --view`` shows a
walk instead, as it is simulated.
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

from biped.errors import BipedError, ValidationError
from biped.robots import registry

__all__ = ["view_command"]


def view_command(
    robot: str = typer.Argument(
        ...,
        help=f"The robot: {' or '.join(registry.names())} (biped robots describes them), or "
        "the one of --robot-file.",
    ),
    hung: bool = typer.Option(False, "--hung", help="The model hung from its track."),
    stand: bool = typer.Option(False, "--stand", help="The model held on a stand."),
    params: Path | None = typer.Option(
        None, "--params", help="TOML file overriding entries of the robot's parameter file."
    ),
    robot_file: Path | None = typer.Option(
        None, "--robot-file", help="A robot file (TOML naming a URDF or MJCF and its parts)."
    ),
    duration: float | None = typer.Option(
        None, "--duration", help="Close the window after this many seconds (default: when closed)."
    ),
) -> None:
    """Open ROBOT's MuJoCo model in MuJoCo's viewer, standing, physics paused (needs a display).

    Drag with the left button to turn the camera, the right one to move it, scroll to zoom.
    """
    from biped.sim.live_view import check_display

    if duration is not None and not (math.isfinite(duration) and duration > 0.0):
        raise ValidationError("--duration", duration, "a time > 0 s")
    if robot_file is not None:
        registry.load_file(robot_file)
    chosen = registry.get(robot)
    if hung and stand:
        raise ValidationError("--hung/--stand", "both", "at most one of them")
    variant = "hung" if hung else "stand" if stand else None
    if variant is not None and variant not in chosen.model_variants:
        models = ", ".join(chosen.model_variants)
        raise BipedError(f"--{variant}: {robot} has no {variant} model (its models: {models})")
    # The arguments first, so a typo is named as such; then the display, before any model
    # is built.
    check_display("biped view")
    import mujoco

    from biped.sim.live_view import LiveViewer, Pacer

    values = chosen.parameters(params) if params is not None else None
    model = chosen.model(variant, values).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with LiveViewer(Pacer(), "biped view") as viewer:
        viewer.open(model, data)
        shown = variant or chosen.model_variants[0]
        until = "close the window to end" if duration is None else f"for {duration:g} s"
        print(f"showing {chosen.name} ({shown} model, standing, physics paused); {until}")
        viewer.hold(duration)
