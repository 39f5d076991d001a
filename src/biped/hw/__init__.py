"""Protocol frames, transports, microcontroller emulators, PC control program (not yet)."""
