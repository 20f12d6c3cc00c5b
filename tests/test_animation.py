"""Seeing a throw: the animation's geometry and file, the still picture, `plot_trial`."""

import math

import numpy as np
import pytest
from PIL import Image

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist.animation import throw_record
from goalassist.cli import main
from goalassist.throw import hand_position


@pytest.fixture(scope="module")
def plan():
    return ga.plan_throw(ga.Subject(), ga.ThrowTask(distance=2.0))


@pytest.fixture(scope="module")
def trial():
    return SimulatedSubject(seed=1).throw(1.0, k=2)


def test_record_of_a_plan_follows_the_hand_then_the_projectile(plan):
    rec = throw_record(plan)
    s = plan.subject
    np.testing.assert_allclose(rec.ball_at(0.0), hand_position(s, plan.solution.x[0, :2]) + (0, s.shoulder_height), atol=1e-12)
    np.testing.assert_allclose(rec.ball_at(rec.release_time), rec.flight.release_position, atol=1e-12)
    # At the hoop-plane crossing the ball is at the hoop height, where ball_flight says it lands.
    at_hoop = rec.ball_at(rec.release_time + rec.flight.flight_time)
    np.testing.assert_allclose(at_hoop, (rec.flight.distance, plan.task.hoop_height), atol=1e-9)
    assert rec.flight.scored and rec.pressure is not None
    np.testing.assert_array_equal(rec.pressure_ref[:-1], plan.solution.u)


def test_record_of_a_rollout_reads_its_commands_from_the_state(plan):
    bank = ga.BlendedPolicy([plan, ga.plan_throw(ga.Subject(), ga.ThrowTask(distance=3.0))])
    xs = bank.rollout(ga.ThrowTask().start_state(), [1.0, 0.0])
    rec = throw_record(xs, task=ga.ThrowTask(distance=2.0))
    np.testing.assert_allclose(rec.pressure_ref[:-1], plan.solution.u, atol=1e-9)  # the policy itself, replayed
    assert rec.flight.scored


def test_record_refusals(plan, trial):
    with pytest.raises(ValueError, match="throw must be"):
        throw_record(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="subject must be"):
        throw_record(plan, subject="me")
    with pytest.raises(ValueError, match="task must be given"):
        throw_record(trial.replace(goal=math.nan))
    with pytest.raises(ValueError, match="path must end in .gif"):
        ga.animate_throw(plan, "throw.mp4")


def test_gif_of_a_plan_has_its_frames_and_shows_the_ball_moving(plan, tmp_path):
    path = tmp_path / "plan.gif"
    anim = ga.animate_throw(plan, path, fps=5, slowdown=1, dpi=40)
    assert anim.path == path and anim.frame_times[0] == 0.0
    assert anim.frame_times[-1] == pytest.approx(anim.record.flight_end(), abs=0.1)
    with Image.open(path) as gif:
        assert gif.size == (440, 224)  # 11 x 5.6 in at 40 dpi
        first = np.asarray(gif.convert("RGB"), dtype=float)
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"), dtype=float)
        frames = gif.n_frames
    assert frames >= 6  # identical trailing frames merge into one
    assert np.abs(first - last).mean() > 1.0  # the arm and the ball moved


def test_still_frame_and_gif_of_a_trial(trial, tmp_path):
    wearer = SimulatedSubject(seed=1)
    anim = ga.animate_throw(trial, tmp_path / "trial.gif", subject=wearer.body, fps=4, slowdown=1, dpi=30)
    assert anim.record.release_time == pytest.approx(trial.duration)
    fig = anim.frame(0)
    fig.savefig(tmp_path / "frame0.png", dpi=30)
    assert (tmp_path / "frame0.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="frame index"):
        anim.frame(anim.n_frames)
    still = ga.draw_throw(trial, time=0.1, subject=wearer.body)
    assert "trial to 1 m" in still._suptitle.get_text()


def test_plot_trial_draws_states_pressures_and_emg(trial):
    fig = ga.plot_trial(trial)
    axes = fig.get_axes()
    assert len(axes) == 4
    labels = [ax.get_ylabel() for ax in axes]
    assert labels == ["angle (deg)", "velocity (rad/s)", "pressure (MPa)", "EMG envelope (%MVC)"]
    assert len(axes[3].get_lines()) >= len(trial.channels)
    np.testing.assert_allclose(axes[3].get_lines()[0].get_ydata(), 100 * trial.envelope[:, 0])
    # Without stored envelopes the raw EMG is filtered as the online chain would.
    fig2 = ga.plot_trial(trial.replace(envelope=None))
    np.testing.assert_allclose(fig2.get_axes()[3].get_lines()[0].get_ydata(), 100 * trial.envelope[:, 0], atol=1e-9)
    with pytest.raises(ValueError, match="trial must be"):
        ga.plot_trial("trial")


def test_animate_command(tmp_path, capsys):
    out = tmp_path / "t.gif"
    assert main(["animate", "--out", str(out), "--distance", "1.5", "--fps", "4", "--slowdown", "1", "--still", str(tmp_path / "t.png")]) == 0
    printed = capsys.readouterr().out
    assert "SCORES" in printed and str(out) in printed
    assert out.stat().st_size > 0 and (tmp_path / "t.png").stat().st_size > 0
    with pytest.raises(SystemExit, match="--out must end in .gif"):
        main(["animate", "--out", str(tmp_path / "t.png")])
    with pytest.raises(SystemExit, match="--out .* does not exist"):
        main(["animate", "--out", str(tmp_path / "no" / "t.gif")])
