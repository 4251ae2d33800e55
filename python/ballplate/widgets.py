"""The explorer in Jupyter: :class:`Explorer`, an anywidget (the ``widgets`` extra) running the
page's front end, ``explore/static/explorer.js``."""

from __future__ import annotations

from typing import Any

import anywidget
import traitlets

from . import _checks
from .between import CompositePlan
from .explore import STATIC, _plan_of, _settings, methods, scene
from .explore.server import answer
from .planning import Plan

__all__ = ["Explorer"]


class Explorer(anywidget.AnyWidget):
    """The interactive explorer as a Jupyter widget: drag the goal, and the plan, its reachable
    set and the rolling redraw follow.

    Parameters
    ----------
    **settings
        Any of :data:`ballplate.explore.DEFAULTS`' keys (``method``, ``radius``, ``n``,
        ``max_polar_angle``, ``timing``, ``duration``, ``goal``, ``goal_body``, ``start``).

    Attributes
    ----------
    plan : Plan or CompositePlan or None
        The plan of the current settings; the last feasible one while they have none.
    goal : tuple of float
        ``(x, y, psi)``; setting it from Python moves the handle and plans again.
    settings : dict
        The settings, as the front end sets them.
    scene : dict
        What the front end draws, :func:`ballplate.explore.scene` of the settings.

    Raises
    ------
    ValueError, TypeError
        An invalid setting; the message names it.
    """

    _esm = STATIC / "explorer.js"
    settings = traitlets.Dict().tag(sync=True)
    methods = traitlets.Dict().tag(sync=True)
    scene = traitlets.Dict().tag(sync=True)

    def __init__(self, **settings: Any) -> None:
        checked = _settings(settings)  # a bad setting raises here, naming it
        self._plan: Plan | CompositePlan | None = None
        self._serial = 0
        super().__init__(methods=methods(), settings=checked)
        if not self.scene:  # the observer has planned the settings already, where it ran
            self._replan()
        self.on_msg(self._message)

    @traitlets.observe("settings")
    def _settings_changed(self, _change: dict[str, Any]) -> None:
        self._replan()

    def _replan(self) -> None:
        drawn = scene(self.settings)
        if drawn["ok"]:
            self._plan = _plan_of(_settings(self.settings))
        self._serial += 1
        self.scene = {**drawn, "serial": self._serial}

    def _message(self, _widget: object, content: Any, _buffers: object) -> None:
        if isinstance(content, dict) and content.get("kind") in ("frames", "csv"):
            self.send(answer(content))

    @property
    def plan(self) -> Plan | CompositePlan | None:
        """The current plan (the last feasible one while the settings have none)."""
        return self._plan

    @property
    def goal(self) -> tuple[float, float, float]:
        """The goal ``(x, y, psi)``."""
        x, y, psi = self.settings["goal"]
        return float(x), float(y), float(psi)

    @goal.setter
    def goal(self, value: Any) -> None:
        goal = _checks.finite_numbers(value, "goal", ("x", "y", "psi"))  # a bad goal raises, naming it
        self.settings = {**self.settings, "goal": list(goal)}
