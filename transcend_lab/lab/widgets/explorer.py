"""What every explorer shares: show the figure, print what it means, explain dead knobs.

``ipywidgets.interactive`` displays only what its function draws through pyplot or
passes to ``display``; a returned bare :class:`matplotlib.figure.Figure` is never
shown (it is only kept in ``w.result``).  :func:`explorer` therefore wraps each
plotting function so that every redraw

1. prints the figure's *summary* (the ``key: value`` lines the plotting side put
   into the figure with :func:`add_summary`: the detection time, the symbols, the
   candidates, or why a knob has no effect in the current range), and
2. displays the figure explicitly (a pyplot-managed figure is closed first, so it
   is not shown twice).

A ``ValueError`` of the wrapped function (a setting the pipeline rejects) is shown
as one line instead of a traceback.

The printed lines wrap at spaces when they are wider than the output area: JupyterLab
and Voila style every output ``pre`` with ``word-break: break-all``, which cut a
long ``assumptions: ...`` line inside a word.  Each explorer carries the class
:data:`EXPLORER_CLASS` and a hidden ``HTML`` widget holding :data:`SUMMARY_CSS`
(``word-break: normal``: lines break between words; a single word wider than the
whole area still breaks rather than overflow).  The text itself is unchanged, so each
``key: value`` line stays one line of the output's text.  :func:`controls_beside`
puts an explorer's controls in a column left of its output (the dashboard).

The summary lines are what the browser suite
(``tests/browser``) compares, through ``tests/browser/explorers.json``, to check that
moving a knob changes something that matters, not only pixels.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from matplotlib.figure import Figure
>>> fig = Figure()
>>> add_summary(fig, {"alarm": "10.02 s", "candidates": "Irad_out+, Rleak-"})
>>> summary_lines(fig)
['alarm: 10.02 s', 'candidates: Irad_out+, Rleak-']
"""

from __future__ import annotations

import functools
import io
from collections.abc import Callable, Mapping
from typing import Any

from matplotlib.figure import Figure

__all__ = ["SUMMARY_GID", "EXPLORER_CLASS", "SUMMARY_CSS", "add_summary", "summary_lines",
           "explorer", "show_figure", "controls_beside"]

#: ``gid`` of the figure text that holds the summary lines.
SUMMARY_GID = "transcend-summary"
#: CSS class of every explorer's box (``ipywidgets.interactive``).
EXPLORER_CLASS = "transcend-explorer"
#: The style an explorer adds to the page: its printed lines wrap between words.
#: (More specific than JupyterLab's ``.jp-OutputArea-output pre``, which sets
#: ``word-break: break-all``; Voila uses the same output area.)
SUMMARY_CSS = (f".{EXPLORER_CLASS} .jp-OutputArea-output pre "
               "{ white-space: pre-wrap; word-break: normal; overflow-wrap: break-word; }")


def add_summary(fig: Figure, lines: Mapping[str, str], fontsize: float = 8.0) -> None:
    """Write ``key: value`` lines under the figure (monospace, left-aligned).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    lines : mapping str -> str
        One line per key, in order; keys must not contain a colon.

    Raises
    ------
    ValueError
        If a key contains ':' or a newline.
    """
    for key in lines:
        if ":" in key or "\n" in key:
            raise ValueError(f"lines: keys may not contain ':' or newlines, got {key!r}")
    text = "\n".join(f"{k}: {v}" for k, v in lines.items())
    fig.text(0.01, 0.0, text, ha="left", va="top", fontsize=fontsize, family="monospace",
             gid=SUMMARY_GID, transform=fig.transFigure)


def summary_lines(fig: Any) -> list[str]:
    """The summary lines of ``fig`` written by :func:`add_summary` (``[]`` if none)."""
    texts = getattr(fig, "texts", [])
    return [line for t in texts if t.get_gid() == SUMMARY_GID
            for line in t.get_text().splitlines()]


def show_figure(fig: Any) -> None:
    """Print the summary lines of ``fig`` and display it (inside an explorer's output).

    The summary is printed as text above the image and hidden in the figure itself,
    so it is not shown twice, and a long line does not widen the image (a wide PNG is
    scaled down to the notebook's column, labels and all).  The image is rendered
    *before* anything is printed: ``interactive`` clears its output at the first new
    output, and printing first left the output without its figure, the page jumping,
    for as long as a tall figure took to render.
    """
    import matplotlib.pyplot as plt
    from IPython.display import Image, display

    lines = summary_lines(fig)
    for t in getattr(fig, "texts", []):
        if t.get_gid() == SUMMARY_GID:
            t.set_visible(False)
    if getattr(fig, "number", None) is not None and plt.fignum_exists(fig.number):
        plt.close(fig)  # else interactive's pyplot flush would show it a second time
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    png = buf.getvalue()
    for line in lines:
        print(line)
    display(Image(data=png, format="png"))


def _summary_style() -> Any:
    """A hidden ``HTML`` widget holding :data:`SUMMARY_CSS` (an ``HTML`` widget's value
    is put into the page as it is, so its ``<style>`` applies to the whole page)."""
    import ipywidgets as W

    return W.HTML(f"<style>{SUMMARY_CSS}</style>", layout=W.Layout(display="none"))


def explorer(func: Callable[..., Figure], **controls: Any) -> Any:
    """``ipywidgets.interactive(func, **controls)`` that displays what ``func`` returns.

    ``w.result`` is the current figure (``None`` after a rejected setting).  The box
    has the class :data:`EXPLORER_CLASS` and, after the output, a hidden style widget
    (:data:`SUMMARY_CSS`: the printed summary wraps between words).
    """
    import ipywidgets as W

    @functools.wraps(func)
    def show(**kwargs: Any) -> Figure | None:
        try:
            fig = func(**kwargs)
        except ValueError as exc:
            print(f"note: this setting cannot be run: {exc}")
            return None
        show_figure(fig)
        return fig

    w = W.interactive(show, **controls)
    w.add_class(EXPLORER_CLASS)
    w.children = (*w.children, _summary_style())
    return w


def controls_beside(w: Any, width: str = "320px") -> Any:
    """Put the controls of explorer ``w`` in a column of ``width`` left of its output.

    Parameters
    ----------
    w : ipywidgets.interactive
        From :func:`explorer`; rearranged in place (its controls, output and
        ``w.result`` are the same objects).
    width : str
        CSS width of the controls' column; the output takes the rest of the row.

    Returns
    -------
    ipywidgets.interactive
        ``w``.
    """
    import ipywidgets as W

    controls = [c for c in w.children if c is not w.out and not isinstance(c, W.HTML)]
    others = [c for c in w.children if isinstance(c, W.HTML)]
    column = W.VBox(controls, layout=W.Layout(width=width, flex="0 0 auto", margin="0 16px 0 0"))
    w.out.layout = W.Layout(flex="1 1 auto", min_width="0")
    w.layout = W.Layout(flex_flow="row", align_items="flex-start")
    w.children = (column, w.out, *others)
    return w
