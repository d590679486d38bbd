"""Units and long names of every signal and metric: the one table the CLI, the CSV
headers, the plots, the claims, the report and the sweep files read.

A signal (a state or a logged quantity of a run) is registered once with
:func:`register_signal`: the core ones here, a structure's by
:func:`tora.structures.register_structure` from its ``units``. A metric is registered
once, with its unit, by the module that computes it (:mod:`tora.metrics`,
:mod:`tora.fatigue`, :mod:`tora.host`) with :func:`register_metric`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "METRICS",
    "SIGNALS",
    "Quantity",
    "metric_unit",
    "register_metric",
    "register_signal",
    "signal_unit",
]


@dataclass(frozen=True)
class Quantity:
    """A named quantity.

    Parameters
    ----------
    name : str
        Its key (signal name or metric key).
    unit : str
        SI unit (``"m"``, ``"N m"``, ``"1"`` for a ratio, ``""`` for its own units).
    long_name : str
        A phrase for axis labels and file attributes.
    """

    name: str
    unit: str
    long_name: str = ""


SIGNALS: dict[str, Quantity] = {}
METRICS: dict[str, Quantity] = {}


def register_signal(name: str, unit: str, long_name: str = "") -> Quantity:
    """Record the unit of a signal (a later registration of the same name replaces it).

    Parameters
    ----------
    name : str
        The signal's name.
    unit : str
        Its unit.
    long_name : str, optional
        A phrase for labels.

    Returns
    -------
    Quantity
        The record.
    """
    q = SIGNALS[name] = Quantity(name, unit, long_name)
    return q


def register_metric(name: str, unit: str, long_name: str = "") -> Quantity:
    """Record the unit of a metric key (``tora metrics --json``, sweep variables).

    Parameters
    ----------
    name : str
        The metric key.
    unit : str
        Its unit.
    long_name : str, optional
        A phrase for labels.

    Returns
    -------
    Quantity
        The record.
    """
    q = METRICS[name] = Quantity(name, unit, long_name)
    return q


def signal_unit(name: str, default: str | None = None) -> str | None:
    """The unit of signal ``name``, or ``default`` when it has none registered.

    Parameters
    ----------
    name : str
        A signal name.
    default : str, optional
        What an unregistered name gives.

    Returns
    -------
    str or None
        The unit.
    """
    q = SIGNALS.get(name)
    return default if q is None else q.unit


def metric_unit(name: str) -> str:
    """The unit of metric key ``name`` (``""`` for an unregistered key).

    Parameters
    ----------
    name : str
        A metric key.

    Returns
    -------
    str
        The unit.
    """
    q = METRICS.get(name)
    return "" if q is None else q.unit


for _name, _unit, _long in (
    ("t", "s", "time"),
    ("x1", "m", "cart position"),
    ("x2", "m/s", "cart velocity"),
    ("x3", "rad", "rotor angle"),
    ("x4", "rad/s", "rotor rate"),
    ("theta", "rad", "rotor angle"),
    ("u", "N m", "torque"),
    ("u_x", "N m", "torque of law (11)"),
    ("u_theta", "N m", "torque of law (22)"),
    ("w_x", "m/s", "disturbance on the cart"),
    ("w_theta", "rad/s", "disturbance on the rotor"),
    ("w_hat_x", "m/s", "estimated disturbance on the cart"),
    ("w_hat_theta", "rad/s", "estimated disturbance on the rotor"),
    ("xi_x", "m/s^2", "differentiated estimate, cart"),
    ("xi_theta", "rad/s^2", "differentiated estimate, rotor"),
    ("d_x0", "m/s", "cart differentiator state"),
    ("d_x1", "m/s^2", "differentiated estimate, cart"),
    ("d_theta0", "rad/s", "rotor differentiator state"),
    ("d_theta1", "rad/s^2", "differentiated estimate, rotor"),
    ("z_x1", "m/s", "cart observer state"),
    ("z_x2", "m/s", "cart observer state"),
    ("z_theta1", "rad/s", "rotor observer state"),
    ("z_theta2", "rad/s", "rotor observer state"),
    ("int_x1", "m s", "integral of the cart position"),
    ("int_x3", "rad s", "integral of the rotor angle"),
):
    register_signal(_name, _unit, _long)
