"""Scenario results computed once per evaluation and shared by the tables that use them."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from .metrics import diverged_metrics
from .metrics import metrics as scenario_metrics
from .params import Config
from .result import Result, SimulationError
from .scenarios import Scenario, run_scenario, scenario
from .structures import get_structure

__all__ = ["Runs", "structure_metrics"]


def structure_metrics(
    sc: Scenario, res: Result, reference: Callable[[], dict[str, Any] | None]
) -> dict[str, Any]:
    """The structure's own metrics of a run of ``sc`` (:attr:`tora.structures.Structure.metrics`),
    against the scenario's reference run.

    Parameters
    ----------
    sc : Scenario
        The scenario run.
    res : Result
        Its run.
    reference : callable
        ``reference()`` -> the metrics of ``sc.reference``'s run at the same config; not
        called when the scenario has no reference, or is its own reference under its own
        law (then the run's own metrics serve: a reduction of exactly 0).

    Returns
    -------
    dict
        Nothing for a structure without metrics.
    """
    st = get_structure(sc.structure)
    if st.metrics is None:
        return {}
    cfg = Config.from_dict(res.meta["config"])
    ref = None
    if sc.reference == sc.name and res.meta.get("law") == sc.law:
        ref = st.metrics(res, cfg)
    elif sc.reference is not None:
        ref = reference()
    return st.metrics(res, cfg, ref)


class Runs:
    """Scenario results computed once per evaluation and shared by all claims and tables.

    Parameters
    ----------
    config : Config, optional
        The base configuration of every run (default: the paper's).
    """

    def __init__(self, config: Config | None = None):
        self.config = config
        self._cache: dict[str, Result | SimulationError] = {}
        self._metrics: dict[str, dict[str, Any]] = {}

    @staticmethod
    def _key(name: str, overrides: dict[str, Any]) -> str:
        return name if not overrides else f"{name} {json.dumps(overrides, sort_keys=True)}"

    def get(self, name: str, **overrides: Any) -> Result | SimulationError:
        """The run of scenario ``name``, or the :class:`SimulationError` that stopped it.

        Parameters
        ----------
        name : str
            A registered scenario; it runs on :attr:`config` the first time only.
        **overrides
            :func:`tora.run_scenario` overrides (``waves={"seed": 3}``), part of the key.

        Returns
        -------
        Result or SimulationError
            The cached outcome.
        """
        key = self._key(name, overrides)
        if key not in self._cache:
            try:
                self._cache[key] = run_scenario(name, self.config, **overrides)
            except SimulationError as exc:
                self._cache[key] = exc
        return self._cache[key]

    def result(self, name: str, **overrides: Any) -> Result:
        """The run of scenario ``name``; raises its :class:`SimulationError` if it stopped.

        Parameters
        ----------
        name : str
            A registered scenario.
        **overrides
            As :meth:`get`.

        Returns
        -------
        Result
            The cached run.
        """
        res = self.get(name, **overrides)
        if isinstance(res, SimulationError):
            raise res
        return res

    def metrics(self, name: str, **overrides: Any) -> dict[str, Any]:
        """The run's metrics (computed once; do not modify the dict).

        On a structure with metrics of its own (:attr:`tora.structures.Structure.metrics`)
        they include those, against the scenario's ``reference`` at the same overrides
        (a reduction against a locked reference).

        Parameters
        ----------
        name : str
            A registered scenario.
        **overrides
            As :meth:`get`.

        Returns
        -------
        dict
            :func:`tora.metrics.metrics` of the run, or the diverged run's metrics.
        """
        key = self._key(name, overrides)
        if key not in self._metrics:
            res = self.get(name, **overrides)
            if isinstance(res, SimulationError):
                self._metrics[key] = diverged_metrics(res)
            else:
                m = scenario_metrics(res)
                sc = scenario(name)
                m.update(
                    structure_metrics(sc, res, lambda: self.metrics(sc.reference, **overrides))
                )
                self._metrics[key] = m
        return self._metrics[key]
