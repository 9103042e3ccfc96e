"""The bench's split of a step into plant, controller and the rest, by hand."""

from __future__ import annotations

from numpy.testing import assert_allclose

from pkm_ros.tools.bench import step_breakdown


def test_a_step_splits_into_plant_controller_and_the_rest() -> None:
    """At 1250 steps/s a step is 800 us; with a 79 us plant and an 89 us controller the rest
    (transport and glue) is 632 us."""
    figures = step_breakdown(1250.0, 79.0, 89.0)
    assert_allclose(figures["step_us"], 800.0, rtol=1e-12)
    assert_allclose(figures["transport_glue_us"], 632.0, rtol=1e-12)
