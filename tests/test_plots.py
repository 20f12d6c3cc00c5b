"""The figures: one function per figure, returning a Figure, touching no global state."""

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from goalassist import plots
from goalassist.study import StudyConfig, run_study

FUNCTIONS = [plots.plot_policy_states, plots.plot_blend_vs_optimal, plots.plot_goal_features, plots.plot_mvc, plots.plot_shoot_rate]
PANELS = {plots.plot_policy_states: 6, plots.plot_blend_vs_optimal: 6, plots.plot_goal_features: 1, plots.plot_mvc: 3, plots.plot_shoot_rate: 1}


@pytest.fixture(scope="module")
def result():
    # tiny: the figures draw what is there, whatever its size
    return run_study(StudyConfig(n_subjects=1, throws=2, adaptation_rounds=2, blend_goals=(2.0,), jobs=1), progress=False)


@pytest.mark.parametrize("func", FUNCTIONS, ids=lambda f: f.__name__)
def test_each_figure_is_a_labelled_figure(result, func):
    rc = dict(matplotlib.rcParams)
    fig = func(result)
    assert isinstance(fig, Figure)
    assert dict(matplotlib.rcParams) == rc  # no global settings
    axes = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(axes) >= PANELS[func]
    main = axes[: PANELS[func]]
    assert all(a.get_xlabel() for a in main if a.get_subplotspec().is_last_row())
    assert all(a.get_ylabel() for a in main if a.get_subplotspec().is_first_col())
    assert any("(" in a.get_ylabel() for a in main)  # units or "(%...)"
    assert fig.legends or any(a.get_legend() for a in fig.axes)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_draw_into_given_axes(result):
    host = Figure()
    axes = host.subplots(3, 2)
    assert plots.plot_policy_states(result, ax=axes) is host
    assert plots.plot_blend_vs_optimal(result, subject="S1", ax=Figure().subplots(3, 2)) is not host
    single = Figure().subplots()
    assert plots.plot_shoot_rate(result, ax=[single]) is single.figure
    with pytest.raises(ValueError, match="ax must hold 6"):
        plots.plot_policy_states(result, ax=[single])


def test_the_policy_figure_shows_the_study_trajectories(result):
    fig = plots.plot_policy_states(result)
    s = result.subjects[0]
    lines = fig.axes[0].get_lines()
    np.testing.assert_array_equal(lines[0].get_ydata(), s.trajectories["optimal 1 m"][:, 0])
    np.testing.assert_array_equal(lines[1].get_ydata(), s.trajectories["optimal 3 m"][:, 0])


def test_bad_arguments_are_named(result):
    with pytest.raises(ValueError, match="result"):
        plots.plot_mvc({"not": "a result"})
    with pytest.raises(ValueError, match="subject"):
        plots.plot_policy_states(result, subject=5)
    with pytest.raises(ValueError, match="bank"):
        plots.plot_goal_features(result, bank="B")
    with pytest.raises(ValueError, match="condition"):
        plots.plot_mvc(result, condition="NA")
    with pytest.raises(ValueError, match="conditions"):
        plots.plot_shoot_rate(result, conditions=("NA", "Z"))
    with pytest.raises(TypeError):
        plots.plot_mvc(result, colour="red")


def test_no_pyplot_figures_are_created(result):
    import sys

    for func in FUNCTIONS:
        func(result)
    if "matplotlib.pyplot" in sys.modules:
        assert sys.modules["matplotlib.pyplot"].get_fignums() == []
