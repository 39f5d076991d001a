"""Jobs: a whole run end to end — plan, simulate, then write the report — for the CLI.

They sit below :mod:`biped.report` (which they call) and above :mod:`biped.cli`.
"""
