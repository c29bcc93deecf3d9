"""Settings for every item pytest collects: the tests and the package's doctests.

The doctests of the plotting modules draw with pyplot and would otherwise keep
every figure open for the rest of the session (matplotlib warns after 20).
"""

import sys

import pytest


@pytest.fixture(autouse=True)
def _close_figures():
    """Close the pyplot figures an item opened (the figure objects stay usable)."""
    yield
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")
