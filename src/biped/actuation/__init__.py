"""DC motors and gearheads, the H-bridge/PWM drive, encoders and potentiometers, and the
joint controllers built on :mod:`biped.control`: duty-cycle PD/PID (seed 000, chapters 5-6),
discrete PID (5.14), full-order observer (5.8-5.10) and LQ servo (5.12-5.13) of seed 001."""
