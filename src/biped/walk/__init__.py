"""Walk methods: algorithms over any robot that meets their requirements.

A method takes what a robot provides (its legs' lengths, its feet, its joints' signs and
zeros, its model) and produces the runner's :class:`biped.sim.walk_runner.PlannedWalk` and
the feed-forward of its plan. It sits above ``sim`` (it builds the runner's record and runs
the model's inverse dynamics) and below ``robots`` (a robot's package calls it with its own
parts). :mod:`biped.walk.planar` is seed 000's planar spline method.
"""
