"""Test-suite settings shared by every test module.

Hypothesis runs derandomized (the same examples on every run, so CI cannot
pass or fail by the draw) and without per-example deadlines (CI machines are
loaded; speed is measured in bench/, never in tests).
"""

from hypothesis import settings

settings.register_profile("transcend", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("transcend")
