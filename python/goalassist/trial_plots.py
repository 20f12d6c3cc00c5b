"""One throw over time: joint states, PAM pressures and EMG envelopes (`plot_trial`).

Like the study's figures, the plot takes data, computes nothing beyond the envelope of raw
EMG and the onset marker, makes a ``matplotlib.figure.Figure`` without pyplot and returns it.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._core import DEFAULT_LATENCY_MS, DEFAULT_WINDOW_MS
from .emg import CausalEnvelope, percent_mvc
from .features import feature_window
from .trials import Trial

_JOINTS = ("shoulder", "elbow")
_JOINT_COLORS = ("tab:blue", "tab:red")


def trial_envelope(trial: Trial) -> np.ndarray | None:
    """The trial's %MVC envelope (fraction of MVC), shape (T_emg, C): as stored, or computed
    causally from the raw EMG and ``emg_max``; ``None`` when neither is available."""
    if trial.envelope is not None:
        return trial.envelope
    if trial.emg is None or trial.emg_max is None:
        return None
    return percent_mvc(CausalEnvelope(trial.emg_rate, trial.emg.shape[1]).process(trial.emg), trial.emg_max)


def plot_trial(trial: Trial, *, latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, title: str | None = None) -> Figure:
    """Joint angles, velocities, pressures and EMG envelopes of one throw.

    The motion onset (shoulder velocity above 0.2 rad/s) and the window the goal estimator
    reads (`window_ms` ending `latency_ms` before the onset) are marked on every panel when
    the trial has an onset; the release is the last sample.

    Parameters
    ----------
    trial : Trial
    latency_ms, window_ms : float
        The feature window to mark (ms), as in `onset_features`.
    title : str or None

    Returns
    -------
    matplotlib.figure.Figure
        Four panels sharing the time axis (s from the first sample).
    """
    if not isinstance(trial, Trial):
        raise ValueError(f"trial must be a goalassist.Trial, got {type(trial).__name__}")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(4, 1, sharex=True, height_ratios=(1, 1, 1, 1.5))
    t = trial.time - trial.time[0]
    for j in range(2):
        axes[0].plot(t, np.degrees(trial.q[:, j]), color=_JOINT_COLORS[j], label=_JOINTS[j])
        axes[1].plot(t, trial.qd[:, j], color=_JOINT_COLORS[j])
    axes[0].set_ylabel("angle (deg)")
    axes[1].set_ylabel("velocity (rad/s)")
    axes[0].legend(loc="upper left", fontsize=8, frameon=False, ncol=2)
    if trial.pressure is not None:
        for j in range(2):
            axes[2].plot(t, trial.pressure[:, j], color=_JOINT_COLORS[j], label=f"{_JOINTS[j]} PAM")
            if trial.pressure_ref is not None:
                axes[2].plot(t, trial.pressure_ref[:, j], color=_JOINT_COLORS[j], ls="--", lw=0.9, alpha=0.8)
        axes[2].set_ylim(-0.03, 0.85)
        axes[2].legend(loc="upper left", fontsize=8, frameon=False, ncol=2, title="-- command", title_fontsize=7)
    else:
        axes[2].text(0.5, 0.5, "no pressures recorded", transform=axes[2].transAxes, ha="center", va="center", color="0.5")
    axes[2].set_ylabel("pressure (MPa)")
    env = trial_envelope(trial)
    if env is not None:
        te = trial.emg_time - trial.time[0]
        colors = [f"C{i}" for i in range(env.shape[1])]
        for c in range(env.shape[1]):
            axes[3].plot(te, 100.0 * env[:, c], color=colors[c], lw=1.0, label=trial.channels[c])
        axes[3].legend(loc="upper left", fontsize=7, frameon=False, ncol=min(4, env.shape[1]))
    else:
        axes[3].text(0.5, 0.5, "no EMG recorded", transform=axes[3].transAxes, ha="center", va="center", color="0.5")
    axes[3].set_ylabel("EMG envelope (%MVC)")
    axes[3].set_xlabel("time (s)")
    try:
        w = feature_window(trial, latency_ms=latency_ms, window_ms=window_ms)
    except ValueError:
        w = None  # no onset in this recording (e.g. an MVC trial): nothing to mark
    for ax in axes:
        if w is not None:
            ax.axvline(w.onset_time - trial.time[0], color="0.2", lw=1.0, ls=":")
            ax.axvspan(t[w.start], t[w.stop - 1] + 1.0 / trial.rate, color="gold", alpha=0.35, lw=0)
        ax.axvline(t[-1], color="0.2", lw=1.0)
        ax.grid(alpha=0.3)
    marks = "dotted: motion onset; shaded: the goal estimator's window; solid: release" if w is not None else "solid: last sample"
    outcome = "" if trial.scored is None else (" - scored" if trial.scored else f" - missed by {trial.miss:+.2f} m")
    parts = [p for p in (f"{trial.goal:g} m throw" if np.isfinite(trial.goal) else "recording", trial.condition, trial.subject) if p]
    fig.suptitle((title or ", ".join(parts) + outcome) + f"\n{marks}", fontsize=10)
    return fig
