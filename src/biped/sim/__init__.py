"""Closed-loop simulation: the :class:`~biped.sim.plant.Plant` interface, a fast joint-level
plant (motor + gearhead + link loads, no contacts) and the loops that track a trajectory."""
