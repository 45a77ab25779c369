"""The paper's experiment (SPEC §4): the carry task in closed loop, its scenarios and metrics."""
