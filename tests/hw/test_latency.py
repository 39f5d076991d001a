"""The latency study: tracking error over the emulated link against the in-process loop."""

from __future__ import annotations

import numpy as np
import pytest
from hw_support import planar6_walk

from biped.robots.planar6.latency import in_process_row, link_delay_periods, link_row

# On the virtual-time bench the emulated link and the in-process loop with the same
# whole-period delay differ only in the start (the PC's first tick holds, the in-process
# delay line starts at 50 %): each joint's largest error agreed within 1.67 deg at 9600 and
# 0.53 deg at 115200 bit/s. Over ptys in real time, the machine's load adds held and late
# ticks (with both cores busy, up to 15 deg at 9600): that run is a smoke test only.
TOLERANCE_DEG = {115200: 1.0, 9600: 2.0}


def test_delay_in_periods_from_the_byte_budget() -> None:
    assert link_delay_periods(9600) == 2  # 9.4 + 1 + 1 + 7.3 = 18.7 ms
    assert link_delay_periods(115200) == 1  # 0.8 + 1 + 1 + 0.6 = 3.4 ms
    assert link_delay_periods(1_000_000) == 1


@pytest.mark.parametrize("baud", [9600, 115200])
def test_link_matches_in_process_with_the_same_delay(baud: int) -> None:
    walk = planar6_walk(3)
    delay = link_delay_periods(baud)
    link = link_row(walk, "pid_II", baud)
    ideal = in_process_row(walk, "pid_II", delay)
    assert link.delay_periods == delay and link.on_time_share == 1.0  # the boards measured it
    difference = np.abs(np.array(link.max_error_deg) - np.array(ideal.max_error_deg))
    assert difference.max() < TOLERANCE_DEG[baud], (link, ideal)


@pytest.mark.slow
def test_the_link_over_ptys_in_real_time_completes() -> None:
    # A smoke test of the same run on the wall clock; its figures depend on the load.
    walk = planar6_walk(2)
    link = link_row(walk, "pid_II", 115200, real_time=True)
    assert link.label == "link 115200 (ptys)" and link.delay_periods in (1, 2)
    assert max(link.max_error_deg) < 45.0


def test_the_slow_link_costs_tracking_error() -> None:
    # In process, the 2-period delay of 9600 baud makes the ankles oscillate (§6.3).
    walk = planar6_walk(3)
    none, fast, slow = (in_process_row(walk, "pid_II", d) for d in (0, 1, 2))
    assert slow.max_error_deg[0] > 3.0 * fast.max_error_deg[0]  # r_ankle
    assert slow.max_error_deg[5] > 3.0 * fast.max_error_deg[5]  # l_ankle
    assert max(slow.max_error_deg) > max(fast.max_error_deg) > max(none.max_error_deg)
