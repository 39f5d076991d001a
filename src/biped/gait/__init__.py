"""Walking patterns in task space (splines, footsteps, ZMP, LIPM) and their joint trajectories."""
