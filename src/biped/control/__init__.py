"""Robot-agnostic control design: LQ servos, discrete LQ preview control, observers, PID."""
