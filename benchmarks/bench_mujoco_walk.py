"""Real-time factor of the MuJoCo walks with the joint controllers in the loop.

spatial10: free on flat ground, controllers at 1 kHz (target: at least 20x real time).
planar6: hung from its track, controllers at 100 Hz, physics at 1 kHz.
The factor counts the closed loop only (not the planning or the feed-forward).
"""

from __future__ import annotations

import json

from biped.robots.planar6.hung import run_hung
from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk, table_4_1_gait


def main() -> dict[str, float]:
    """Run the walks once and return their real-time factors."""
    slow = run_free_walk(table_4_1_gait(10))
    brisk = run_free_walk(brisk_gait(20))
    hung = run_hung("computed_torque", steps=10)
    figures = {
        "spatial10_table_4_1_real_time_factor": slow.real_time_factor,
        "spatial10_table_4_1_sim_s": slow.sim_time_s,
        "spatial10_brisk_real_time_factor": brisk.real_time_factor,
        "spatial10_brisk_sim_s": brisk.sim_time_s,
        "planar6_hung_real_time_factor": hung.real_time_factor,
        "planar6_hung_sim_s": float(hung.t[-1]),
    }
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
