"""What ``biped reproduce`` computes of seed 001's Figs. 5.19-5.28: the robot's joints.

§5.3 draws each joint angle θ1…θ10 of CIMEC-1 twice, *simulation* (the master's reference)
and *experiment* (the potentiometer), and says only that the measured angles "are vibrated
around their simulation results", shifted by a small display delay, and that the motion is
stable. The measurements are images the text does not carry, and the thesis does not say
which walk the robot made. Ours runs the same stack emulated: the PC program uploads a walk
to the emulated master, whose slaves close the LQ servo on the joint-level motor model
(:func:`biped.robots.spatial10.program.run_spatial10` over
:class:`biped.hw.virtual.VirtualBench`, ``biped emulate spatial10`` with ``biped run``), with
the walk and line rate of ``reproduce.toml``; one run serves all ten rows and is kept in the
report's cache.
"""

from __future__ import annotations

import numpy as np

from biped.params import load_data_file
from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status
from biped.robots.spatial10.params import shipped_parameters

__all__ = ["ROWS", "emulated_run"]

THESIS = "seed 001"
_THETA = ("θ1", "θ2", "θ3", "θ4", "θ5", "θ6", "θ7", "θ8", "θ9", "θ10")
# The List of Figures names every one "ankle joint"; §4.2's figures name them by place.
_PLACE = ("ankle", "ankle", "knee", "hip", "hip", "hip", "hip", "knee", "ankle", "ankle")


def emulated_run(context: ReproduceContext) -> dict[str, np.ndarray]:
    """The emulated master and slaves walking ``reproduce.toml``'s walk, in virtual time.

    Returns ``t`` [s] (ticks), ``q_ref`` and ``q`` [rad] (ticks, 10) and ``completed`` (1.0
    when the master reported the walk done), read from the report's cache when it has them.

    Args:
        context: The report run (its cache).
    """
    section = load_data_file("reproduce.toml")["s001_figs_5_19_5_28"]
    steps = int(section["steps"].value)
    baud = float(section["baud"].value)

    def run() -> dict[str, np.ndarray]:
        from biped.hw.virtual import VirtualBench
        from biped.robots.spatial10 import Spatial10Params
        from biped.robots.spatial10.emulator import Spatial10Emulator
        from biped.robots.spatial10.gait import plan_walk
        from biped.robots.spatial10.hardware import Spatial10Hardware
        from biped.robots.spatial10.program import run_spatial10

        walk = plan_walk(Spatial10Params.load(), Spatial10Hardware().run_gait(steps))
        bench = VirtualBench(Spatial10Emulator(baud=baud, open_ptys=False))
        result = run_spatial10(bench.ports[0], walk, baud, clock=bench.clock)
        return {
            "t": result.t,
            "q_ref": result.q_ref,
            "q": result.q,
            "completed": np.array(float(result.stop_reason == "completed")),
        }

    inputs = {
        "run": "s001.figs_5_19_5_28",
        "steps": steps,
        "baud": baud,
        "params": shipped_parameters().as_dict(),
    }
    found = context.shared("s001.figs_5_19_5_28", lambda: context.cache.arrays(inputs, run))
    if not isinstance(found, dict):
        raise TypeError("the shared emulated run is not a mapping of arrays")
    return found


def _spec(joint: int) -> RowSpec:
    number = 19 + joint
    row_id = f"s001.fig_5_{number}"

    def compute(context: ReproduceContext) -> Row:
        run = emulated_run(context)
        seen = np.isfinite(run["q"][:, joint])
        reference = np.degrees(run["q_ref"][seen, joint])
        measured = np.degrees(run["q"][seen, joint])
        error = measured - reference
        rms = float(np.sqrt(np.mean(error**2)))
        worst = float(np.abs(error).max())
        completed = bool(run["completed"])
        figures: tuple[Figure, ...] = ()
        if context.figures:
            figures = (_figure(run, joint, number),)
        return Row(
            id=row_id,
            thesis=THESIS,
            ref=f"Fig. 5.{number}, §5.3, p. {146 + joint}",
            title=f"CIMEC-1's {_PLACE[joint]} joint {_THETA[joint]}: simulation (reference) and "
            "experiment (measured angle)",
            thesis_value="figure only: the measured angle 'vibrated around' the simulation, "
            "shifted by a small delay; the motion stable",
            ours=f"emulated boards: RMS {rms:.3f}°, largest {worst:.3f}° from the reference "
            f"over {run['t'][-1]:.1f} s; walk " + ("completed" if completed else "not completed"),
            difference="—",
            status=Status.MISSING,
            tolerance="—",
            explanation=(
                "Not reproducible from what the thesis prints: the measured angles are only "
                "in the figure's image, and the thesis gives neither the walk CIMEC-1 made "
                "(steps, step period), nor the slaves' sampling time and LQ weights (lost "
                "from §5.1.5), nor the delay it shifted the curves by. Ours is the same stack "
                "emulated (PC program, master, slaves, motor and potentiometer models), on "
                "the walk `biped run spatial10` makes (reproduce.toml); it bears out only "
                "the qualitative claim, that the measured angle stays near the reference and "
                "the walk completes. Gear backlash, circuit noise and the PIC's ADC "
                "resolution, the causes the thesis gives for its vibration, are not modelled "
                "beyond the potentiometer's quantisation."
            ),
            evidence="biped emulate spatial10 --plant joint --baud 115200, then biped run "
            "spatial10 --port PTY --baud 115200 --steps 3 --log run.csv",
            values={"rms_error_deg": rms, "completed": float(completed)},
            figures=figures,
        )

    return RowSpec(row_id, f"Fig. 5.{number}", compute, 1.0 if joint else 12.0)


def _figure(run: dict[str, np.ndarray], joint: int, number: int) -> Figure:
    from biped.report.figures import fixed_axes, png_bytes

    fig, ax = fixed_axes(figsize=(5.0, 3.0))
    ax.plot(run["t"], np.degrees(run["q_ref"][:, joint]), label="simulation (reference)")
    ax.plot(run["t"], np.degrees(run["q"][:, joint]), "--", label="experiment (emulated)")
    ax.set_xlabel("time [sec]")
    ax.set_ylabel(f"{_THETA[joint]} [deg]")
    ax.set_title(f"{_PLACE[joint]} joint {_THETA[joint]}", fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True)
    caption = (
        f"Fig. 5.{number}: simulation and experimental results of joint {_THETA[joint]} "
        "(ours: reference and the emulated boards' measured angle)"
    )
    return Figure(f"fig_5_{number}", caption, png_bytes(fig))


ROWS: tuple[RowSpec, ...] = tuple(_spec(j) for j in range(10))
"""One row per figure of Figs. 5.19-5.28."""
