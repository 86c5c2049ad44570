"""Upper bounds on what one Khepera command may ask for, so no request runs without end.

They are documented in docs/khepera-teaching.md and shown in the commands' help.
"""

MAX_TRIALS = 10_000
"""Most trials one evaluation may run (each is a whole execution in a fresh world)."""

MAX_STEPS = 100_000
"""Most primitives one execution (a run, or one trial) may run."""

MAX_JOBS = 64
"""Most parallel jobs an evaluation may ask for."""
