"""DC motors, gearheads, H-bridges, encoders and joint controllers (not implemented yet)."""
