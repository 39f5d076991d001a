"""Closed-loop simulation back ends: joint-level plant and MuJoCo (not implemented yet)."""
