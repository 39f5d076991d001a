"""The latency study: tracking error over the emulated link against the in-process loop."""

from __future__ import annotations

import numpy as np
import pytest
from hw_support import planar6_walk

from biped.hw.latency import in_process_row, link_delay_periods, link_row

# The emulated link and the in-process loop with the same whole-period delay differ in the
# timing noise of a real-time run (a late frame is a held tick) and in where within a period
# a command lands. On an idle machine each joint's largest error agrees within 0.6 deg at
# both rates. With both cores busy the 115200-baud run moved by up to 2.1 deg, and the
# 9600-baud run, whose ankles oscillate with its 2-period delay (§6.3), by up to 5.1 deg with
# 98 % of its ticks on time and 7.6 deg with fewer: hence these bounds, and a loose one when
# the load made more than 1 % of the ticks late (a different experiment).
TOLERANCE_DEG = {115200: 3.0, 9600: 6.0}
LOADED_TOLERANCE_DEG = 10.0
ON_TIME_SHARE = 0.99


def test_delay_in_periods_from_the_byte_budget() -> None:
    assert link_delay_periods(9600) == 2  # 9.4 + 1 + 1 + 6.3 = 17.6 ms
    assert link_delay_periods(115200) == 1  # 0.8 + 1 + 1 + 0.5 = 3.3 ms
    assert link_delay_periods(1_000_000) == 1


@pytest.mark.slow
@pytest.mark.parametrize("baud", [9600, 115200])
def test_link_matches_in_process_with_the_same_delay(baud: int) -> None:
    walk = planar6_walk(3)
    delay = link_delay_periods(baud)
    link = link_row(walk, "pid_II", baud)
    ideal = in_process_row(walk, "pid_II", delay)
    assert link.delay_periods == delay  # the boards measured it
    difference = np.abs(np.array(link.max_error_deg) - np.array(ideal.max_error_deg))
    on_time = link.on_time_share >= ON_TIME_SHARE
    tolerance = TOLERANCE_DEG[baud] if on_time else LOADED_TOLERANCE_DEG
    assert difference.max() < tolerance, (link, ideal)


def test_the_slow_link_costs_tracking_error() -> None:
    # In process, the 2-period delay of 9600 baud makes the ankles oscillate (§6.3).
    walk = planar6_walk(3)
    none, fast, slow = (in_process_row(walk, "pid_II", d) for d in (0, 1, 2))
    assert slow.max_error_deg[0] > 3.0 * fast.max_error_deg[0]  # r_ankle
    assert slow.max_error_deg[5] > 3.0 * fast.max_error_deg[5]  # l_ankle
    assert max(slow.max_error_deg) > max(fast.max_error_deg) > max(none.max_error_deg)
