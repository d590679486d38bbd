"""Numerical and plotting helpers of the report's notebooks (``analysis/``).

* :func:`loglog_slope`: the least-squares slope of ``log y`` against ``log x``, e.g. of a
  residual against the control period (the order of a sampled sliding mode);
* :func:`lognorm`: a logarithmic colour scale over the positive values of some arrays,
  optionally limited to a number of decades below the largest;
* :func:`heatmap` and :func:`heatmap_legend`: a map of a metric over a study grid, its
  missing values grey and its diverged points crossed.

Nothing here runs a simulation: the functions take arrays (a sweep's, :mod:`tora.sweep`)
and matplotlib axes. matplotlib is imported on first use.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import QuadMesh
    from matplotlib.colors import Colormap, LogNorm, Normalize

__all__ = [
    "DIVERGED_COLOUR",
    "MIN_FIT_POINTS",
    "NO_VALUE_COLOUR",
    "heatmap",
    "heatmap_legend",
    "loglog_slope",
    "lognorm",
]

#: Fewest points :func:`loglog_slope` fits a line through.
MIN_FIT_POINTS = 2
#: Colour of a cell without a value (NaN: not settled, or the run stopped): light grey.
NO_VALUE_COLOUR = "0.82"
#: Colour of the cross on a diverged point.
DIVERGED_COLOUR = "crimson"
DIVERGED_MARKER = "x"
DIVERGED_SIZE = 4  # points: the cross's size
DIVERGED_EDGE = 1  # points: the cross's line width
TITLE_SIZE = 9  # points: a heatmap's title


def loglog_slope(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    *,
    x_min: float | None = None,
    diverged: Sequence[bool] | np.ndarray | None = None,
    skip_diverged: bool = True,
) -> float | None:
    """Least-squares slope ``p`` of ``log y = p log x + c`` over the points ``x >= x_min``.

    ``y = c x^p`` gives ``p`` (the order of ``y`` in ``x``): e.g. 1 for the boundary
    layer of a sampled first-order sliding mode against the control period, 2 for a
    second-order one.

    Parameters
    ----------
    x : array_like
        The abscissae (> 0 where used), e.g. a step or a control period, s.
    y : array_like
        The values (> 0 where used), same shape; any unit (the slope is dimensionless).
        A diverged point's value is not read (it may be NaN).
    x_min : float, optional
        Only the points with ``x >= x_min`` are fitted (unit of ``x``); default: all.
    diverged : array_like of bool, optional
        The points whose run stopped early (default: none).
    skip_diverged : bool, optional
        True: fit the other points; False: a diverged point with ``x >= x_min`` gives
        ``None`` (no slope).

    Returns
    -------
    float or None
        The slope, 1 (``numpy.polyfit`` of degree 1 on the logarithms); ``None`` when a
        diverged point is in range and ``skip_diverged`` is false, or fewer than
        :data:`MIN_FIT_POINTS` points are left.

    Raises
    ------
    ValueError
        ``x`` and ``y`` (or ``diverged``) of different shapes, or a fitted point with
        ``x <= 0`` or ``y <= 0`` (or not finite): no logarithm.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    div = np.zeros(x.shape, bool) if diverged is None else np.asarray(diverged, dtype=bool)
    if x.shape != y.shape or div.shape != x.shape:
        raise ValueError(
            f"loglog_slope: shapes x {x.shape}, y {y.shape}, diverged {div.shape} differ"
        )
    sel = np.ones(x.shape, bool) if x_min is None else x >= x_min
    if not skip_diverged and div[sel].any():
        return None
    sel &= ~div
    if sel.sum() < MIN_FIT_POINTS:
        return None
    xs, ys = x[sel], y[sel]
    if not (np.all(np.isfinite(xs) & (xs > 0)) and np.all(np.isfinite(ys) & (ys > 0))):
        raise ValueError("loglog_slope: a fitted point has x <= 0 or y <= 0 (or not finite)")
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def lognorm(*arrays: Any, decades: float | None = None) -> LogNorm:
    """A logarithmic colour scale over the positive finite values of ``arrays``.

    Parameters
    ----------
    *arrays : array_like
        The values the scale is for (any shapes; NaN, infinite, zero and negative values
        are left out).
    decades : float, optional
        At most this many decades below the largest value: ``vmin = max(min, max /
        10**decades)`` (default: ``vmin`` is the smallest value).

    Returns
    -------
    matplotlib.colors.LogNorm
        ``vmax`` the largest positive finite value, ``vmin`` as above (unit of the values).

    Raises
    ------
    ValueError
        No positive finite value.
    """
    from matplotlib.colors import LogNorm

    v = np.concatenate([np.ravel(np.asarray(a, dtype=float)) for a in arrays])
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        raise ValueError("lognorm: no positive finite value")
    low = v.min() if decades is None else max(v.min(), v.max() / 10**decades)
    return LogNorm(vmin=low, vmax=v.max())


def heatmap(
    ax: Axes,
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    z: np.ndarray,
    *,
    norm: Normalize | None = None,
    cmap: str | Colormap = "viridis",
    diverged: np.ndarray | None = None,
    title: str = "",
) -> QuadMesh:
    """``z[j, i]`` as cells centred on the grid values ``(x[i], y[j])``.

    ``pcolormesh`` with ``shading="nearest"``: each cell spans half way to its
    neighbours, the outer ones as far again beyond the ends. A NaN (or infinite) cell is
    :data:`NO_VALUE_COLOUR`; a diverged point is crossed in :data:`DIVERGED_COLOUR`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, y : array_like
        The grid values along the horizontal (``len(x) = z.shape[1]``) and vertical
        (``len(y) = z.shape[0]``) axes, increasing, in their own units.
    z : numpy.ndarray
        The values, shape ``(len(y), len(x))``.
    norm : matplotlib.colors.Normalize, optional
        The colour scale (e.g. :func:`lognorm`); default: linear over ``z``.
    cmap : str or matplotlib.colors.Colormap, optional
        The colour map (a copy is given the grey for missing values).
    diverged : numpy.ndarray of bool, optional
        The points whose run stopped early, shape of ``z``.
    title : str, optional
        The axes' title.

    Returns
    -------
    matplotlib.collections.QuadMesh
        The cells (for ``fig.colorbar``).
    """
    import matplotlib

    x, y = np.asarray(x), np.asarray(y)
    cm = matplotlib.colormaps.get_cmap(cmap).with_extremes(bad=NO_VALUE_COLOUR)
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(z), shading="nearest", cmap=cm, norm=norm)
    if diverged is not None and np.any(diverged):
        yy, xx = np.nonzero(diverged)
        ax.plot(x[xx], y[yy], DIVERGED_MARKER, color=DIVERGED_COLOUR, ms=DIVERGED_SIZE,
                mew=DIVERGED_EDGE)  # fmt: skip
    ax.set_title(title, fontsize=TITLE_SIZE)
    return mesh


def heatmap_legend() -> list:
    """Legend handles of :func:`heatmap`'s two marks: the grey cell and the cross.

    Returns
    -------
    list
        A :class:`matplotlib.patches.Patch` (no value) and a
        :class:`matplotlib.lines.Line2D` (diverged), for ``fig.legend(handles=...)``.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    return [
        Patch(color=NO_VALUE_COLOUR, label="no value (not settled, or stopped)"),
        Line2D([], [], ls="", marker=DIVERGED_MARKER, color=DIVERGED_COLOUR,
               label="diverged (stopped early)"),
    ]  # fmt: skip
