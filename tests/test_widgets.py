"""The Jupyter widget: ballplate.widgets.Explorer runs the page's front end on the same scene."""

from __future__ import annotations

import math

import pytest

import ballplate

pytest.importorskip("anywidget", reason="the widgets extra (anywidget) is not installed")

from ballplate.explore import STATIC
from ballplate.widgets import Explorer


def front_end_update(widget: Explorer, **state: object) -> None:
    """A state update message as the front end sends it through the widget's comm."""
    widget._handle_msg({"content": {"data": {"method": "update", "state": state, "buffer_paths": []}}, "buffers": []})


def test_goal_from_python_plans_and_moves_the_handle() -> None:
    explorer = Explorer(method="circles", n=4)
    assert explorer._esm == (STATIC / "explorer.js").read_text()  # the page's own front end
    assert explorer.methods == {m: list(t) for m, t in ballplate.TIMINGS.items()}
    explorer.goal = (0.3, -0.1, 1.2)
    expected = ballplate.plan((0.3, -0.1), 1.2, 4, method="circles", radius=0.2)
    assert explorer.plan == expected
    assert explorer.goal == (0.3, -0.1, 1.2)
    assert explorer.settings["goal"] == [0.3, -0.1, 1.2]  # the synced state the handle is drawn from
    assert explorer.scene["plan"] == expected.to_dict()


def test_a_change_from_the_front_end_updates_the_plan() -> None:
    explorer = Explorer()
    serial = explorer.scene["serial"]
    settings = {**explorer.settings, "goal": [-0.2, 0.25, -0.5], "n": 3}
    front_end_update(explorer, settings=settings)
    assert explorer.plan == ballplate.plan((-0.2, 0.25), -0.5, 3, radius=0.2)
    assert explorer.scene["serial"] == serial + 1
    assert explorer.goal == (-0.2, 0.25, -0.5)


def test_infeasible_and_bad_settings_keep_the_last_plan() -> None:
    explorer = Explorer(n=1)
    last = explorer.plan
    front_end_update(explorer, settings={**explorer.settings, "goal": [2.0, 2.0, 0.0]})
    assert explorer.plan is last
    assert explorer.scene["kind"] == "infeasible"
    with pytest.raises(ballplate.InfeasibleTarget) as reason:
        ballplate.plan((2.0, 2.0), 0.0, 1, radius=0.2)
    assert explorer.scene["error"] == str(reason.value)
    front_end_update(explorer, settings={**explorer.settings, "radius": "big"})
    assert explorer.scene["error"] == "radius: must be a real number, not str"
    assert explorer.plan is last
    with pytest.raises(ValueError, match="radius"):
        Explorer(radius=-1)
    with pytest.raises(ValueError, match="goal"):
        explorer.goal = (1.0, math.nan, 0.0)


def test_frames_and_csv_answer_custom_messages() -> None:
    explorer = Explorer(duration=1.0)
    sent: list[dict[str, object]] = []
    explorer.send = sent.append  # type: ignore[method-assign]
    explorer._handle_msg(
        {
            "content": {"data": {"method": "custom", "content": {"kind": "frames", "settings": explorer.settings}}},
            "buffers": [],
        }
    )
    assert sent[-1]["kind"] == "frames" and sent[-1]["frames"]["t"][-1] == 1.0  # type: ignore[index]
    explorer._handle_msg(
        {
            "content": {"data": {"method": "custom", "content": {"kind": "csv", "settings": explorer.settings}}},
            "buffers": [],
        }
    )
    assert sent[-1]["ok"] and str(sent[-1]["csv"]).startswith("t,phase,")
