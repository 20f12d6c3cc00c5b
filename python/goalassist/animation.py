"""Seeing a throw: the seated wearer's arm in the exoskeleton, the PAM pressures, the ball's
flight and the hoop, as a still picture (`draw_throw`) or an animated GIF (`animate_throw`).

A throw is any of

- a `Policy` (an optimal plan from `plan_throw`): its states and commands;
- an ArmPam state trajectory, shape ``(N+1, 8)``, e.g. ``BlendedPolicy.rollout(...)``: the
  commands are the states' last two entries (the previous command), and `subject` and `task`
  say whose arm and which hoop (defaults: ``Subject()`` and ``ThrowTask()``);
- a recorded or simulated `Trial`: joint angles and, when present, pressures and commands;
  `subject` gives the body (default ``Subject()``; for a `SimulatedSubject` pass its
  ``.body``), the task defaults to a hoop at the trial's goal.

The ball leaves the hand at the last sample (the release) and flies as a drag-free
projectile, as `ball_flight` judges it. Figures are ``matplotlib.figure.Figure`` objects made
without pyplot, so no global backend or state is touched.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
from matplotlib.figure import Figure

from . import _validation as v
from ._core import PRESSURE_MAX
from .subject import Subject
from .throw import BallFlight, ThrowTask, ball_flight, hand_position

_CMAP = "viridis"
_SKIN, _EXO, _BALL, _HOOP = "#e8b996", "#3a3f4b", "#e8772e", "#c0392b"
_JOINTS = ("shoulder", "elbow")
_JOINT_COLORS = ("tab:blue", "tab:red")
# Winter (2009), Fig. 4.1: heights / H of the hip and the shoulder; thigh length / H.
_HIP, _SHOULDER, _THIGH = 0.530, 0.818, 0.245


@dataclass(frozen=True)
class ThrowRecord:
    """A throw reduced to what the pictures draw.

    Attributes
    ----------
    time : ndarray, shape (T,)
        s, the release at ``time[-1]``.
    q, qd : ndarray, shape (T, 2)
        Joint angles (rad) and velocities (rad/s).
    pressure, pressure_ref : ndarray, shape (T, 2) or None
        PAM pressures and commands (MPa), if known.
    subject : Subject
    task : ThrowTask
    flight : BallFlight
        The ball's flight from the release.
    label : str
        What the throw is ("optimal plan", "rollout", or the trial's labels).
    """

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    pressure: np.ndarray | None
    pressure_ref: np.ndarray | None
    subject: Subject
    task: ThrowTask
    flight: BallFlight
    label: str

    @property
    def release_time(self) -> float:
        return float(self.time[-1])

    def state_at(self, t: float) -> tuple[np.ndarray, np.ndarray | None]:
        """Joint angles and pressures at time `t` (s), linearly interpolated; the release
        state after the release."""
        t = min(max(t, float(self.time[0])), self.release_time)
        q = np.array([np.interp(t, self.time, self.q[:, j]) for j in range(2)])
        p = None if self.pressure is None else np.array([np.interp(t, self.time, self.pressure[:, j]) for j in range(2)])
        return q, p

    def ball_at(self, t: float) -> np.ndarray:
        """Ball centre in the world frame (x from the shoulder, y above the floor) at `t`."""
        if t <= self.release_time:
            q, _ = self.state_at(t)
            return hand_position(self.subject, q) + (0.0, self.subject.shoulder_height)
        s = t - self.release_time
        p0, v0 = self.flight.release_position, self.flight.release_velocity
        y = p0[1] + v0[1] * s - 0.5 * self.subject.gravity * s * s
        if self.flight.scored and s > self.flight.flight_time:
            s = self.flight.flight_time  # through the ring, the net takes the ball straight down
        return np.array([p0[0] + v0[0] * s, y])

    def flight_end(self) -> float:
        """Time (s) the picture follows the ball to: a little past the hoop plane (or the apex
        of a ball that never gets there), or the floor, whichever is first."""
        p0, v0 = self.flight.release_position, self.flight.release_velocity
        g = self.subject.gravity
        t_floor = (v0[1] + math.sqrt(v0[1] ** 2 + 2.0 * g * max(p0[1], 0.0))) / g
        t_end = self.flight.flight_time + (0.2 if self.flight.reached_hoop_height else 0.5)
        return self.release_time + min(t_end, t_floor)


def throw_record(throw, subject: Subject | None = None, task: ThrowTask | None = None) -> ThrowRecord:
    """A `Policy`, an ArmPam state trajectory or a `Trial` as a `ThrowRecord` (see the module
    docstring for what each contributes)."""
    from .planning import Policy
    from .trials import Trial

    if subject is not None and not isinstance(subject, Subject):
        raise ValueError(f"subject must be a goalassist.Subject (a SimulatedSubject's .body), got {type(subject).__name__}")
    if task is not None and not isinstance(task, ThrowTask):
        raise ValueError(f"task must be a goalassist.ThrowTask, got {type(task).__name__}")
    if isinstance(throw, Policy):
        subject, task = subject or throw.subject, task or throw.task
        x = throw.solution.x
        time = np.arange(x.shape[0]) * throw.solution.dt
        q, qd, p = x[:, 0:2], x[:, 2:4], x[:, 4:6]
        p_ref = np.vstack([throw.solution.u, throw.solution.u[-1:]])
        label = f"optimal plan to {throw.task.distance:g} m (iLQR {throw.solution.status})"
    elif isinstance(throw, Trial):
        subject = subject or Subject()
        if task is None:
            if math.isnan(throw.goal):
                raise ValueError("task must be given for a trial without a goal")
            task = ThrowTask(distance=throw.goal)
        time, q, qd, p, p_ref = throw.time - throw.time[0], throw.q, throw.qd, throw.pressure, throw.pressure_ref
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            raise ValueError("trial has NaN joint samples; the picture needs every sample")
        parts = [f"trial to {task.distance:g} m"] + [s for s in (throw.condition, throw.subject) if s]
        label = ", ".join(parts)
    else:
        x = v.finite_array(throw, "throw")
        if x.ndim != 2 or x.shape[1] not in (4, 8) or x.shape[0] < 2:
            raise ValueError(f"throw must be a Policy, a Trial or a state trajectory of shape (N+1, 4) or (N+1, 8), got shape {x.shape}")
        subject, task = subject or Subject(), task or ThrowTask()
        time = np.arange(x.shape[0]) * task.dt
        q, qd = x[:, 0:2], x[:, 2:4]
        p = x[:, 4:6] if x.shape[1] == 8 else None
        p_ref = np.vstack([x[1:, 6:8], x[-1:, 6:8]]) if x.shape[1] == 8 else None
        label = f"rollout to {task.distance:g} m"
    flight = ball_flight(subject, np.concatenate([q[-1], qd[-1]]), task)
    return ThrowRecord(np.asarray(time, float), q, qd, p, p_ref, subject, task, flight, label)


class _Scene:
    """The artists of one picture and how they move with time."""

    def __init__(self, fig: Figure, rec: ThrowRecord, title: str | None, ghosts: bool):
        import matplotlib
        from matplotlib import cm, colors, patches

        self.rec = rec
        s, task = rec.subject, rec.task
        self.norm = colors.Normalize(0.0, PRESSURE_MAX)
        self.cmap = matplotlib.colormaps[_CMAP]
        grid = fig.add_gridspec(3, 2, width_ratios=(2.3, 1.0), hspace=0.55, wspace=0.22, left=0.05, right=0.97, top=0.88, bottom=0.1)
        ax = self.ax = fig.add_subplot(grid[:, 0])
        self.sh = np.array([0.0, s.shoulder_height])
        H = s.height
        seat = s.shoulder_height - (_SHOULDER - _HIP) * H
        # The ball's whole path fixes the view, so nothing leaves the frame.
        path = np.array([rec.ball_at(t) for t in np.linspace(0.0, rec.flight_end(), 200)])
        x_hi = max(task.distance + task.hoop_radius + 0.45, path[:, 0].max() + 0.2)
        y_hi = max(task.hoop_height + 0.75, path[:, 1].max() + 0.25, s.shoulder_height + 0.45)
        ax.set_xlim(-0.75, x_hi)
        ax.set_ylim(-0.05, y_hi)
        ax.set_aspect("equal")
        ax.set_xlabel("m in front of the shoulder")
        ax.set_ylabel("m above the floor")
        ax.axhline(0.0, color="0.3", lw=1.5)
        ax.fill_between([-0.75, x_hi], -0.05, 0.0, color="0.85", zorder=0)
        # Seated body (Winter's proportions): chair, thigh, shank, trunk, head.
        hip = np.array([-0.06, seat])
        knee = hip + (_THIGH * H, 0.0)
        ax.add_patch(patches.Rectangle((hip[0] - 0.22, seat - 0.05), 0.2 + _THIGH * H * 0.75, 0.05, color="0.55", zorder=1))
        ax.plot([hip[0] - 0.22, hip[0] - 0.22], [0.0, seat + 0.45], color="0.55", lw=4, zorder=1)
        ax.plot([knee[0] - 0.1, knee[0] - 0.1], [0.0, seat - 0.05], color="0.55", lw=3, zorder=1)
        body = dict(color=_SKIN, alpha=0.55, solid_capstyle="round", zorder=2)
        ax.plot([hip[0], knee[0], knee[0] + 0.02], [hip[1], knee[1], 0.03], lw=9, **body)
        ax.plot([hip[0], self.sh[0]], [hip[1], self.sh[1]], lw=16, **body)
        ax.add_patch(patches.Circle(self.sh + (-0.02, 0.19), 0.1, color=_SKIN, alpha=0.55, zorder=2))
        # Hoop: ring seen edge-on, net, backboard and pole.
        d, hh, R = task.distance, task.hoop_height, task.hoop_radius
        ax.add_patch(patches.Ellipse((d, hh), 2 * R, 0.06, fill=False, ec=_HOOP, lw=2.5, zorder=3))
        for f in np.linspace(-1, 1, 5):
            ax.plot([d + f * R, d + 0.55 * f * R], [hh, hh - 0.3], color="0.6", lw=0.8, zorder=2)
        board = d + R + 0.06
        ax.plot([board, board], [hh - 0.15, hh + 0.6], color="0.25", lw=4, zorder=2)
        ax.plot([board + 0.08, board + 0.08], [0.0, hh + 0.3], color="0.45", lw=5, zorder=1)
        ax.plot([d + R, board], [hh, hh], color=_HOOP, lw=2, zorder=3)
        # Ghost poses every 50 ms and the ball's whole path (still pictures only).
        if ghosts:
            for t in np.arange(rec.time[0], rec.release_time, 0.05):
                e, h = self._points(rec.state_at(t)[0])
                ax.plot([self.sh[0], e[0], h[0]], [self.sh[1], e[1], h[1]], color=_EXO, lw=1.2, alpha=0.25, zorder=3)
            ax.plot(path[:, 0], path[:, 1], ls=":", color=_BALL, lw=1.5, zorder=3)
        # Moving parts: human arm, exoskeleton links and joints, PAMs, ball, trail.
        self.skin = ax.plot([], [], color=_SKIN, lw=13, solid_capstyle="round", zorder=4)[0]
        self.exo = ax.plot([], [], color=_EXO, lw=3.5, solid_capstyle="round", zorder=6, marker="o", ms=7, mfc="white", mec=_EXO, mew=2)[0]
        self.pams = [ax.plot([], [], lw=7, solid_capstyle="round", zorder=5)[0] for _ in range(2)]
        self.ball = patches.Circle((0, 0), task.ball_radius, fc=_BALL, ec="#8a3b0c", lw=1.2, zorder=7)
        ax.add_patch(self.ball)
        self.trail = ax.plot([], [], color=_BALL, lw=1.5, alpha=0.7, zorder=3)[0]
        self.clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", ha="left", fontsize=10, family="monospace")
        self.verdict = ax.text(0.98, 0.97, "", transform=ax.transAxes, va="top", ha="right", fontsize=11, weight="bold")
        sm = cm.ScalarMappable(norm=self.norm, cmap=self.cmap)
        cb = fig.colorbar(sm, ax=ax, orientation="horizontal", fraction=0.035, pad=0.1, aspect=40)
        cb.set_label("PAM pressure (MPa): shoulder PAM on the upper arm, elbow PAM on the forearm", fontsize=8)
        fig.suptitle(title or f"{rec.label}: {s.body_mass:.0f} kg, {s.height:.2f} m wearer in the exoskeleton", fontsize=11)
        # Time series: angles, velocities (with the release targets), pressures.
        target = task.release_target(s)
        self.cursors = []
        rows = (
            ("joint angle (deg)", np.degrees(rec.q), np.degrees(target[:2]), None),
            ("joint velocity (rad/s), * release target", rec.qd, target[2:], None),
            ("PAM pressure (MPa), -- command", rec.pressure, None, rec.pressure_ref),
        )
        for r, (name, data, tgt, ref) in enumerate(rows):
            a = fig.add_subplot(grid[r, 1])
            a.set_title(name, fontsize=9, loc="left")
            a.tick_params(labelsize=8)
            if data is None:
                a.text(0.5, 0.5, "not recorded", ha="center", va="center", transform=a.transAxes, color="0.5")
            else:
                for j in range(2):
                    a.plot(rec.time, data[:, j], color=_JOINT_COLORS[j], lw=1.4, label=_JOINTS[j])
                    if tgt is not None:
                        a.plot(rec.release_time, tgt[j], marker="*", ms=9, color=_JOINT_COLORS[j], mec="k", mew=0.5, ls="none")
                    if ref is not None:
                        a.plot(rec.time, ref[:, j], color=_JOINT_COLORS[j], lw=0.9, ls="--", alpha=0.7)
            if r == 0:
                a.legend(fontsize=7, loc="upper left", frameon=False, ncol=2)
            if r == 2:
                a.set_ylim(-0.03, PRESSURE_MAX + 0.05)
                a.set_xlabel("time (s)", fontsize=8)
            a.set_xlim(rec.time[0], rec.release_time * 1.02)
            self.cursors.append(a.axvline(rec.time[0], color="0.2", lw=1))

    def _points(self, q) -> tuple[np.ndarray, np.ndarray]:
        s = self.rec.subject
        elbow = self.sh + s.upper_arm_length * np.array([math.sin(q[0]), -math.cos(q[0])])
        hand = elbow + s.link2_length * np.array([math.sin(q[0] + q[1]), -math.cos(q[0] + q[1])])
        return elbow, hand

    def update(self, t: float) -> list:
        rec = self.rec
        q, p = rec.state_at(t)
        elbow, hand = self._points(q)
        self.skin.set_data([self.sh[0], elbow[0], hand[0]], [self.sh[1], elbow[1], hand[1]])
        wrist = elbow + self.rec.subject.forearm_length / self.rec.subject.link2_length * (hand - elbow)  # the robot cuff
        self.exo.set_data([self.sh[0], elbow[0], wrist[0]], [self.sh[1], elbow[1], wrist[1]])
        # Each PAM lies along the front of its link, offset from the bone.
        for j, (a, b) in enumerate(((self.sh, elbow), (elbow, hand))):
            u = (b - a) / np.linalg.norm(b - a)
            n = np.array([u[1], -u[0]]) * 0.045  # the flexor side
            lo, hi = a + 0.2 * (b - a) + n, a + 0.75 * (b - a) + n
            self.pams[j].set_data([lo[0], hi[0]], [lo[1], hi[1]])
            self.pams[j].set_color(self.cmap(self.norm(0.0 if p is None else p[j])) if p is not None else "0.7")
        ball = rec.ball_at(t)
        self.ball.center = tuple(ball)
        if t > rec.release_time:
            ts = np.linspace(rec.release_time, t, max(2, int((t - rec.release_time) / 0.01)))
            pts = np.array([rec.ball_at(s) for s in ts])
            self.trail.set_data(pts[:, 0], pts[:, 1])
            phase = "flight"
        else:
            self.trail.set_data([], [])
            phase = "throw" if t > rec.time[0] + 1e-9 else "start"
        cursor = min(t, rec.release_time)
        for c in self.cursors:
            c.set_xdata([cursor, cursor])
        self.clock.set_text(f"t = {t - rec.time[0]:5.3f} s  {phase}")
        f = rec.flight
        if t >= rec.release_time + f.flight_time or t >= rec.flight_end() - 1e-9:
            self.verdict.set_text("SCORES" if f.scored else f"misses, {abs(f.miss):.2f} m {'long' if f.miss > 0 else 'short'}")
            self.verdict.set_color("tab:green" if f.scored else _HOOP)
        else:
            self.verdict.set_text("")
        return self.artists

    @property
    def artists(self) -> list:
        """Everything `update` moves."""
        return [self.trail, self.skin, *self.pams, self.exo, self.ball, self.clock, self.verdict, *self.cursors]


def _figure(size) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def draw_throw(throw, time: float | None = None, *, subject: Subject | None = None, task: ThrowTask | None = None, title: str | None = None, ghosts: bool = True) -> Figure:
    """One moment of a throw as a picture, with faint poses every 50 ms and the ball's path.

    Parameters
    ----------
    throw : Policy, ndarray of shape (N+1, 8) or Trial
        See the module docstring.
    time : float or None
        s from the first sample; past the release the ball is in flight. ``None`` draws the
        end of the flight, where the outcome is known.
    subject, task : Subject, ThrowTask or None
        Whose arm and which hoop, where `throw` does not carry them.
    title : str or None
    ghosts : bool
        Draw the earlier poses and the whole ball path.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rec = throw_record(throw, subject, task)
    fig = _figure((11.0, 5.6))
    scene = _Scene(fig, rec, title, ghosts)
    scene.update(rec.flight_end() if time is None else rec.time[0] + v.real(time, "time"))
    return fig


def animate_throw(
    throw,
    path=None,
    *,
    subject: Subject | None = None,
    task: ThrowTask | None = None,
    fps: float = 20.0,
    slowdown: float = 4.0,
    dpi: int = 72,
    title: str | None = None,
):
    """Animate a throw: the arm in the exoskeleton with its PAMs coloured by pressure, the
    ball leaving the hand and flying to the hoop, the joint states and pressures alongside.

    Parameters
    ----------
    throw : Policy, ndarray of shape (N+1, 8) or Trial
        See the module docstring.
    path : str, os.PathLike or None
        Write the animation there as a GIF (pillow). The folder must exist; it is checked
        before any frame is drawn.
    subject, task : Subject, ThrowTask or None
        Whose arm and which hoop, where `throw` does not carry them.
    fps : float
        Frames per second of the GIF.
    slowdown : float
        Slow motion: one second of the throw lasts `slowdown` seconds (a 0.4 s throw and its
        ~0.6 s flight take 4 s at the default 4).
    dpi : int
        Resolution of the GIF (the figure is 11 x 5.6 in).
    title : str or None

    Returns
    -------
    ThrowAnimation
        The figure, the throw time of every frame, and the GIF's path; ``frame(i)`` draws
        one frame (to save it as a PNG), ``to_animation()`` gives a matplotlib
        ``FuncAnimation`` (e.g. ``to_jshtml()`` in a notebook).
    """
    fps = v.positive(fps, "fps")
    slowdown = v.positive(slowdown, "slowdown")
    dpi = v.positive_int(dpi, "dpi")
    if path is not None:
        path = v.output_file(path, "path")
        if path.suffix.lower() != ".gif":
            raise ValueError(f"path must end in .gif, got {str(path)!r}")
    rec = throw_record(throw, subject, task)
    fig = _figure((11.0, 5.6))
    scene = _Scene(fig, rec, title, ghosts=False)
    step = 1.0 / (fps * slowdown)
    times = np.arange(rec.time[0], rec.flight_end() + 0.5 * step, step)
    # Hold the last frame for a second so the outcome can be read.
    times = np.concatenate([times, np.full(int(fps), times[-1])])
    if path is not None:
        _save_gif(fig, scene, times, path, fps, dpi)
    return ThrowAnimation(figure=fig, frame_times=times, fps=fps, path=path, record=rec, _scene=scene)


@dataclass(frozen=True)
class ThrowAnimation:
    """An animated throw (see `animate_throw`).

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    frame_times : ndarray, shape (F,)
        Throw time (s) of each frame; the last second repeats the final frame.
    fps : float
    path : pathlib.Path or None
        Where the GIF was written.
    record : ThrowRecord
    """

    figure: Figure
    frame_times: np.ndarray
    fps: float
    path: object
    record: ThrowRecord
    _scene: _Scene = field(repr=False)

    @property
    def n_frames(self) -> int:
        return len(self.frame_times)

    def frame(self, i: int) -> Figure:
        """Draw frame `i` into `figure` and return it (``.savefig("frame.png")``)."""
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not -self.n_frames <= i < self.n_frames:
            raise ValueError(f"i must be a frame index in [0, {self.n_frames}), got {i!r}")
        self._scene.update(float(self.frame_times[i]))
        return self.figure

    def to_animation(self):
        """A matplotlib ``FuncAnimation`` of the frames (created on request, so nothing warns
        about an animation that was never shown)."""
        from matplotlib.animation import FuncAnimation

        return FuncAnimation(self.figure, lambda i: self._scene.update(float(self.frame_times[i])), frames=self.n_frames, interval=1000.0 / self.fps)


def _save_gif(fig: Figure, scene: _Scene, times, path, fps: float, dpi: int) -> None:
    """Draw the still parts once and only the moving artists per frame (blitting), then
    write the frames with pillow: several times faster than redrawing the whole figure."""
    from PIL import Image

    fig.set_dpi(dpi)
    canvas = fig.canvas
    moving = scene.artists
    for a in moving:
        a.set_animated(True)
    try:
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        frames = []
        for t in times:
            canvas.restore_region(background)
            for a in scene.update(t):
                a.axes.draw_artist(a)
            frames.append(Image.fromarray(np.asarray(canvas.buffer_rgba())).convert("RGB").quantize(method=Image.Quantize.FASTOCTREE))
    finally:
        for a in moving:
            a.set_animated(False)
    frames[0].save(os.fspath(path), save_all=True, append_images=frames[1:], duration=round(1000.0 / fps), loop=0, optimize=False)


__all__ = ["ThrowAnimation", "ThrowRecord", "animate_throw", "draw_throw", "throw_record"]
