"""Simulated wearers for the study (SPEC 9): they plan, throw and produce raw EMG.

No recordings of people come with the project; every result built on this module is a
simulation and says so.

The model, in one trial
-----------------------
*Plan.* For the intended distance the human solves its own throw with the project's iLQR
on ``body.arm()`` (human + exoskeleton links + ball, torque inputs, SPEC 3.2) from the
task's rest posture to the task's release target at the final knot, with the SPEC 4 cost
``Qf = 2 diag(Ca, Ca, Cv, Cv)`` (the throw defaults), the joint range penalty, and a
torque-effort term ``R = 2 effort`` (N^-2 m^-2 s^-1; minimum effort, Todorov & Jordan
2002). ``effort = 0.3`` keeps the noise-free throws within a few cm of the hoop centre
while the feedback gains stay moderate. Torques are bounded by the subject's `strength`.
Nominal plans are cached per distance; each trial re-plans (warm started) for an intended
distance drawn around the goal (`planning_noise`), so no two trials are the same.

*Timeline.* The trial starts at rest in the task's start posture; the human holds it
(gravity torque plus an LQR posture regulator, `SimulatedSubject.hold_gains`) for a
`hold` drawn per trial (0.30-0.40 s), then runs the plan; the recording ends at the
release, the plan's final knot. The ball's flight (`ball_flight`) from that state is the
trial's outcome. Intrinsic muscle visco-elasticity (`INTRINSIC_STIFFNESS`,
`INTRINSIC_DAMPING`) acts without delay around the reference, so the held arm stays well
below the onset threshold.

*Motor preparation.* Over the last ~0.2 s of the hold (`PREPARATION_TIME`) the muscles
co-contract, by `preparation` times the planned effort (mean |torque| / strength of the
human's own plan): vigorous movements are prepared with more co-contraction (Gribble et
al. 2003). Co-contraction adds no net torque (its stiffening is lumped into the fixed
intrinsic impedance), but it is in the EMG.

*Neuromuscular delay.* A motor command issued at time t becomes joint torque at
``t + emd`` (the electro-mechanical delay, 60-100 ms): the EMG, which reflects the
command, leads the torque by ``emd``, so EMG rises before the movement starts and the
features in the window before the onset carry the intended distance. Commands are
``u_plan + K (x_hat - x_plan)`` at the time they act, with ``x_hat`` predicted ``emd``
ahead by an internal forward model (the rigid arm driven by the commands already sent, a
Smith predictor; Miall & Wolpert 1996).

*Noise.* Signal-dependent motor noise (Harris & Wolpert 1998): the torque is
``clip(c + motor_noise |c| xi, -strength, strength)`` per joint, ``xi`` unit-variance
noise low-passed over ``NOISE_CORRELATION`` s. The noise arises in the motor units, so it
is in the EMG but not in the efference copy the forward model uses.

*EMG.* Torques map to 8 muscles through `MOMENT_ARMS` (mono- and bi-articular flexors and
extensors): muscle m's share is ``(pinv(A) tau)_m``, its activation the non-negative part,
normalised so that a maximal isometric effort gives 1, plus a small resting tone. Raw EMG
at 2 kHz is amplitude-modulated noise: ``gain_m * activation * carrier + sensor noise``,
the carrier band-limited Gaussian noise (SENIAM band). `goalassist.emg` turns it back into
envelopes; %MVC uses the subject's own `mvc_trial`.

*Assist.* The plant is ``ArmPam(body)`` stepped at 1 kHz with the human torque as
``tau_ext``. An ``assist`` object (None = condition NA, 0 MPa) is called every tick as
``assist.tick(t, emg, q, qd, pressure) -> (2,) MPa`` with the latest envelope samples
(fraction of MVC, shape (8,)); a ``reset()`` method, if it has one, is called before each
trial. With ``expected_assist`` (an (N, 2) array of joint torques in N m, or a callable
``distance -> (N, 2)``, aligned with the plan's steps) the human keeps its planned
movement and lowers its own feedforward by the torque it expects the robot to add; its
forward model includes that torque.

Randomness: `SeedSequence` children only, never the global ``np.random``. The draws of
trial ``k`` at distance ``d`` in session ``s`` depend on ``(seed, s, d, k)`` alone, so a
trial is the same whatever else is simulated, and NA and A runs of one session share their
noise (paired comparison); use another ``session`` for fresh noise.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from scipy import linalg, signal

from . import _validation as v
from ._core import ArmPam
from .emg import EMG_RATE, CausalEnvelope, mvc_amplitude, percent_mvc
from .planning import Cost, ThrowWeights, solve
from .subject import Subject
from .throw import ThrowTask, ball_flight
from .trials import Trial, TrialSet

#: The 8 recorded muscles, in channel order.
MUSCLES = (
    "anterior deltoid",
    "posterior deltoid",
    "pectoralis major (clavicular)",
    "biceps brachii (long head)",
    "triceps brachii (long head)",
    "brachialis",
    "brachioradialis",
    "triceps brachii (lateral head)",
)
#: Channel labels of `MUSCLES`.
CHANNELS = ("AD", "PD", "PMC", "BBL", "TBL", "BRA", "BRD", "TBLat")

#: Moment arms (m) of `MUSCLES` about the shoulder (row 0) and elbow (row 1); + = flexion.
#: Illustrative round values of the order of upper-limb models (e.g. Holzbaur, Murray &
#: Delp 2005), not subject-specific; the biceps and triceps long heads span both joints.
MOMENT_ARMS = np.array(
    [
        [0.020, -0.020, 0.025, 0.015, -0.020, 0.000, 0.000, 0.000],
        [0.000, 0.000, 0.000, 0.030, -0.025, 0.020, 0.035, -0.020],
    ]
)

#: Weights of the posture regulator (see `SimulatedSubject.hold_gains`).
HOLD_STIFFNESS_WEIGHT = 1e4
HOLD_DAMPING_WEIGHT = 30.0
#: Intrinsic joint stiffness (N m/rad) and damping (N m s/rad) of the active muscles, acting
#: without delay around the reference (Hogan 1984; the order measured in posture by
#: Mussa-Ivaldi, Hogan & Bizzi 1985 and Tsuji et al. 1995). Without it the delayed neural
#: feedback alone lets the held arm drift to the onset threshold.
INTRINSIC_STIFFNESS = (25.0, 12.0)
INTRINSIC_DAMPING = (4.0, 2.0)
#: Range (s) of the preparatory co-contraction rise before the movement starts, per trial.
PREPARATION_TIME = (0.18, 0.22)
#: Correlation time of the motor noise (s): the twitch-scale smoothing of motor-unit force.
NOISE_CORRELATION = 0.02
#: Band of the EMG carrier (Hz): where surface-EMG power lies.
CARRIER_BAND = (30.0, 300.0)

_PARAMS, _TRIALS, _MVC = 0, 1, 2  # spawn keys of the random streams


def _muscle_shares() -> np.ndarray:
    """(8, 2): muscle shares of a joint torque, the minimum-norm force split ``pinv(A)``."""
    return np.linalg.pinv(MOMENT_ARMS)


class SimulatedSubject:
    """A simulated wearer of the exoskeleton (SPEC 9).

    Every parameter left ``None`` is drawn from `seed`, so subjects differ in body size,
    strength, noise and EMG; a given one overrides the draw without changing the others.

    Parameters
    ----------
    seed : int
        Root of all random draws (``np.random.SeedSequence(seed)``).
    body_mass : float
        kg; drawn from N(72, 9) within [50, 100].
    height : float
        m; drawn from N(1.72, 0.07) within [1.55, 1.95].
    strength : (float, float)
        Largest voluntary torque (N m) at the shoulder and the elbow, in both directions;
        drawn as (60, 45) N m times body_mass / 70 times U(0.8, 1.25) each.
    motor_noise : float
        Coefficient of variation of the torque (signal-dependent noise); U(0.04, 0.10).
    emg_gain : array_like, shape (8,)
        Raw EMG amplitude (V) per unit activation, per channel (electrode placement, skin):
        1 mV times lognormal(0, 0.35).
    emd_ms : float
        Electro-mechanical delay (ms); U(60, 100).
    sensor_noise : float
        Amplifier noise (V rms); U(3, 8) uV.
    tone : float
        Resting activation of every muscle (fraction of MVC); U(0.01, 0.03).
    planning_noise : float
        Relative SD of the intended distance around the goal, per trial; U(0.01, 0.03).
    preparation : float
        Preparatory co-contraction (fraction of MVC) per unit of planned effort (see
        "Motor preparation" above); U(0.3, 0.6).
    hold : (float, float)
        Range (s) of the rest period before the movement starts, drawn per trial.
    effort : float
        Torque-effort weight of the human's plan (see the module docstring).
    subject_id : str
        Name in the trials; ``"sim<seed>"`` by default.
    task : ThrowTask
        Start posture, horizon, step and hoop of the throws (the distance is replaced).
    weights : ThrowWeights
        Terminal weights and joint range of the human's plan.
    """

    def __init__(
        self,
        seed: int = 0,
        *,
        body_mass=None,
        height=None,
        strength=None,
        motor_noise=None,
        emg_gain=None,
        emd_ms=None,
        sensor_noise=None,
        tone=None,
        planning_noise=None,
        preparation=None,
        hold=(0.30, 0.40),
        effort: float = 0.3,
        subject_id: str | None = None,
        task: ThrowTask | None = None,
        weights: ThrowWeights | None = None,
    ):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self.seed = int(seed)
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(_PARAMS,)))
        # Every draw is taken, in a fixed order, so overriding one leaves the others alone.
        draw = {
            "body_mass": float(np.clip(rng.normal(72.0, 9.0), 50.0, 100.0)),
            "height": float(np.clip(rng.normal(1.72, 0.07), 1.55, 1.95)),
            "strength_factor": rng.uniform(0.8, 1.25, size=2),
            "motor_noise": float(rng.uniform(0.04, 0.10)),
            "emg_gain": 1e-3 * rng.lognormal(0.0, 0.35, size=len(MUSCLES)),
            "emd": float(rng.uniform(0.060, 0.100)),
            "sensor_noise": float(rng.uniform(3e-6, 8e-6)),
            "tone": float(rng.uniform(0.01, 0.03)),
            "planning_noise": float(rng.uniform(0.01, 0.03)),
            "preparation": float(rng.uniform(0.3, 0.6)),
        }
        self.body_mass = draw["body_mass"] if body_mass is None else v.positive(body_mass, "body_mass")
        self.height = draw["height"] if height is None else v.positive(height, "height")
        if strength is None:
            self.strength = np.array([60.0, 45.0]) * (self.body_mass / 70.0) * draw["strength_factor"]
        else:
            self.strength = np.array(v.pair(strength, "strength"))
            if not np.all(self.strength > 0):
                raise ValueError(f"strength must be > 0 N m at both joints, got {tuple(self.strength)}")
        self.motor_noise = draw["motor_noise"] if motor_noise is None else self._nonnegative(motor_noise, "motor_noise")
        if emg_gain is None:
            self.emg_gain = draw["emg_gain"]
        else:
            self.emg_gain = v.finite_array(emg_gain, "emg_gain", (len(MUSCLES),))
            if not np.all(self.emg_gain > 0):
                raise ValueError("emg_gain must be > 0 on every channel")
        self.emd = draw["emd"] if emd_ms is None else v.positive(emd_ms, "emd_ms") * 1e-3
        self.sensor_noise = draw["sensor_noise"] if sensor_noise is None else self._nonnegative(sensor_noise, "sensor_noise")
        self.tone = draw["tone"] if tone is None else self._nonnegative(tone, "tone")
        self.planning_noise = draw["planning_noise"] if planning_noise is None else self._nonnegative(planning_noise, "planning_noise")
        self.preparation = draw["preparation"] if preparation is None else self._nonnegative(preparation, "preparation")
        hold_lo, hold_hi = v.pair(hold, "hold")
        if not 0 < hold_lo <= hold_hi:
            raise ValueError(f"hold must be a range 0 < low <= high (s), got {(hold_lo, hold_hi)}")
        self.hold = (hold_lo, hold_hi)
        self.effort = v.positive(effort, "effort")
        self.subject_id = f"sim{self.seed}" if subject_id is None else str(subject_id)
        if task is not None and not isinstance(task, ThrowTask):
            raise ValueError(f"task must be a ThrowTask, got {type(task).__name__}")
        self.task = task or ThrowTask()
        if abs(self.task.dt * EMG_RATE - 2.0) > 1e-9:
            raise ValueError(f"task.dt must be 1 ms (two 2 kHz EMG samples per control tick), got {self.task.dt}")
        if weights is not None and not isinstance(weights, ThrowWeights):
            raise ValueError(f"weights must be ThrowWeights, got {type(weights).__name__}")
        self.weights = weights or ThrowWeights()

        self.body = Subject(body_mass=self.body_mass, height=self.height)
        self.arm = self.body.arm()
        self.plant = ArmPam(self.body)
        self.dt = self.task.dt
        self.n_emd = max(1, round(self.emd / self.dt))
        self._shares = _muscle_shares()
        self._share_max = self._max_shares()
        self._plans: dict = {}
        self._hold_gains = self.hold_gains()
        self._emg_max = None

    @staticmethod
    def _nonnegative(value, name):
        x = v.real(value, name)
        if x < 0:
            raise ValueError(f"{name} must be >= 0, got {x}")
        return x

    def __repr__(self) -> str:
        return (
            f"SimulatedSubject(seed={self.seed}, body_mass={self.body_mass:.1f}, height={self.height:.3f}, "
            f"strength=({self.strength[0]:.1f}, {self.strength[1]:.1f}), motor_noise={self.motor_noise:.3f}, "
            f"emd_ms={self.emd * 1e3:.0f})"
        )

    # --- muscles and EMG ------------------------------------------------------------------

    def _max_shares(self) -> np.ndarray:
        """Each muscle's largest share over maximal efforts: the corners of the strength box
        (a linear share peaks at a corner)."""
        s1, s2 = self.strength
        corners = np.array([[s1, s2], [s1, -s2], [-s1, s2], [-s1, -s2]])
        return np.maximum(corners @ self._shares.T, 0.0).max(axis=0)

    def activation(self, tau) -> np.ndarray:
        """Muscle activations (fraction of MVC) producing joint torques `tau`.

        Parameters
        ----------
        tau : array_like, shape (T, 2) or (2,)
            N m.

        Returns
        -------
        ndarray, shape (T, 8) or (8,)
        """
        tau = np.asarray(tau, dtype=np.float64)
        # Written out instead of `tau @ shares.T` so one tick and a whole trial round alike.
        share = tau[..., 0:1] * self._shares[:, 0] + tau[..., 1:2] * self._shares[:, 1]
        return self.tone + np.maximum(share, 0.0) / self._share_max

    def _carrier(self, rng, n: int) -> np.ndarray:
        """Unit-variance band-limited Gaussian noise, shape (n, 8)."""
        sos = signal.butter(2, CARRIER_BAND, btype="bandpass", fs=EMG_RATE, output="sos")
        c = signal.sosfilt(sos, rng.standard_normal((n, len(MUSCLES))), axis=0)
        return c / c.std(axis=0)

    def _raw_emg(self, rng, activation_ticks: np.ndarray) -> np.ndarray:
        """Raw EMG (V) at 2 kHz for activations given at the 1 kHz ticks, shape (2T-1, 8).

        Sample ``j`` (time ``j / 2 kHz``) holds the activation of tick ``j // 2``.
        """
        n = 2 * activation_ticks.shape[0] - 1
        carrier = self._carrier(rng, n)
        sensor = self.sensor_noise * rng.standard_normal((n, len(MUSCLES)))
        return self.emg_gain * activation_ticks[np.arange(n) // 2] * carrier + sensor

    def mvc_trial(self) -> Trial:
        """The maximal-voluntary-contraction calibration: isometric efforts against the locked
        robot at each corner of the strength box and along each joint axis (rest 0.3 s,
        ramp 0.2 s, hold 0.6 s, ramp 0.2 s each).

        Returns
        -------
        Trial
            Condition ``"MVC"``, no goal; raw `emg` and `tau_human`.
        """
        s1, s2 = self.strength
        efforts = np.array([[s1, 0], [-s1, 0], [0, s2], [0, -s2], [s1, s2], [s1, -s2], [-s1, s2], [-s1, -s2]])
        dt = self.dt
        rest, ramp, hold = round(0.3 / dt), round(0.2 / dt), round(0.6 / dt)
        profile = np.concatenate([np.zeros(rest), np.linspace(0.0, 1.0, ramp), np.ones(hold), np.linspace(1.0, 0.0, ramp)])
        tau = np.concatenate([profile[:, None] * e for e in efforts] + [np.zeros((rest, 2))])
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(_MVC,)))
        emg = self._raw_emg(rng, self.activation(tau))
        n = tau.shape[0]
        q = np.tile(self.task.start, (n, 1))
        return Trial(
            time=np.arange(n) * dt,
            q=q,
            qd=np.zeros((n, 2)),
            rate=1.0 / dt,
            emg=emg,
            emg_rate=EMG_RATE,
            subject=self.subject_id,
            condition="MVC",
            channels=CHANNELS,
            tau_human=tau,
        )

    @property
    def emg_max(self) -> np.ndarray:
        """``e_max`` (V) per channel from `mvc_trial`, shape (8,)."""
        if self._emg_max is None:
            self._emg_max = mvc_amplitude(self.mvc_trial().emg, EMG_RATE)
        return self._emg_max

    # --- planning -------------------------------------------------------------------------

    def _task(self, distance: float) -> ThrowTask:
        return dataclasses.replace(self.task, distance=distance)

    def _start_state(self) -> np.ndarray:
        return np.array([*self.task.start, 0.0, 0.0])

    def _gravity_torque(self, q) -> np.ndarray:
        """Joint torque that holds the arm still at `q` (N m)."""
        q = np.asarray(q, dtype=np.float64)
        return -self.arm.mass_matrix(q[1]) @ self.arm.forward_dynamics(q, np.zeros(2), np.zeros(2))

    def hold_gains(self) -> np.ndarray:
        """Feedback gains (N m per rad, rad/s) holding the start posture, shape (2, 4).

        The discrete LQR of the arm linearised at rest in the start posture, with
        ``Q = diag(HOLD_STIFFNESS_WEIGHT x2, HOLD_DAMPING_WEIGHT x2)`` and ``R = I``: about
        80 N m/rad, the stiffness of a co-contracted posture.
        """
        x0 = self._start_state()
        a, b = self.arm.jacobians(x0, self._gravity_torque(x0[:2]), self.dt)
        q = np.diag([HOLD_STIFFNESS_WEIGHT] * 2 + [HOLD_DAMPING_WEIGHT] * 2)
        r = np.eye(2)
        p = linalg.solve_discrete_are(a, b, q, r)
        return -np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)

    def plan(self, distance: float, u_init=None):
        """The human's own optimal throw (torques on the rigid arm) to `distance` m.

        Returns
        -------
        Solution
            ``x (N+1, 4)``, ``u (N, 2)`` (N m), ``K (N, 2, 4)``.
        """
        distance = v.positive(distance, "distance")
        task = self._task(distance)
        target = task.release_target(self.body)
        w = self.weights
        cost = Cost(
            R=2.0 * self.effort,
            Qf=2.0 * np.array([w.Ca, w.Ca, w.Cv, w.Cv]),
            x_target=target,
            x_min=np.array([*w.joint_min, -np.inf, -np.inf]),
            x_max=np.array([*w.joint_max, np.inf, np.inf]),
        )
        if u_init is None:
            u_init = np.tile(self._gravity_torque(task.start), (task.horizon, 1))
        return solve(self.arm, self._start_state(), cost, task.horizon, task.dt, u_init=u_init, u_min=-self.strength, u_max=self.strength, max_iter=200)

    def nominal_plan(self, distance: float):
        """`plan` for `distance`, cached."""
        key = round(float(distance), 9)
        if key not in self._plans:
            self._plans[key] = self.plan(distance)
        return self._plans[key]

    # --- trials ---------------------------------------------------------------------------

    def _trial_rng(self, session: int, distance: float, k: int):
        key = (_TRIALS, int(session), int(round(distance * 1e6)), int(k))
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=key))

    def throw(self, distance: float, k: int = 0, *, session: int = 0, assist=None, expected_assist=None, condition: str | None = None) -> Trial:
        """Simulate trial `k` of a throw to `distance` m.

        Parameters
        ----------
        distance : float
            Goal (m): the trial's label.
        k : int
            Trial number (selects the random draws).
        session : int
            Selects a fresh set of draws (see the module docstring).
        assist : object or None
            ``tick(t, emg, q, qd, pressure) -> (2,)`` MPa, called every 1 ms; None = 0 MPa.
        expected_assist : array_like of shape (N, 2), callable or None
            Joint torque (N m) the human expects from the robot at each plan step, or
            ``distance -> (N, 2)``.
        condition : str or None
            Label; ``"NA"`` without assist and ``"A"`` with one by default.

        Returns
        -------
        Trial
            Kinematics, pressures and commands at 1 kHz (``T = hold + N + 1`` samples, the
            last at the release), raw EMG and its %MVC envelope at 2 kHz, human torques,
            and the ball's outcome.
        """
        distance = v.positive(distance, "distance")
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise ValueError(f"k must be a non-negative integer, got {k!r}")
        if assist is not None and not callable(getattr(assist, "tick", None)):
            raise ValueError("assist must have a tick(t, emg, q, qd, pressure) method, or be None")
        condition = ("NA" if assist is None else "A") if condition is None else str(condition)
        horizon = self.task.horizon
        expected = self._expected(expected_assist, distance, horizon)
        rng = self._trial_rng(session, distance, k)

        # Planning variability: the human aims at a slightly different distance each time.
        intended = distance * (1.0 + self.planning_noise * rng.standard_normal())
        nominal = self.nominal_plan(distance)
        sol = self.plan(intended, u_init=nominal.u) if self.planning_noise > 0 else nominal
        n_hold = round(rng.uniform(*self.hold) / self.dt)
        n_ticks = n_hold + horizon  # steps from the start to the release
        n_prep = min(n_hold, round(rng.uniform(*PREPARATION_TIME) / self.dt))
        cocontraction = self._cocontraction(sol.u - expected, n_hold, n_prep, n_ticks + 1)
        n_emd = self.n_emd
        hold_torque = self._gravity_torque(self.task.start)

        # Reference, feedforward and gains at the time each torque acts (hold, plan, after).
        n_ref = n_ticks + n_emd + 1
        u_ref = np.tile(sol.u[-1], (n_ref, 1))
        x_ref = np.tile(sol.x[-1], (n_ref, 1))
        gains = np.zeros((n_ref, 2, 4))
        u_ref[:n_hold] = hold_torque
        x_ref[:n_hold] = self._start_state()
        gains[:n_hold] = self._hold_gains
        u_ref[n_hold:n_ticks] = sol.u
        x_ref[n_hold:n_ticks] = sol.x[:-1]
        gains[n_hold:n_ticks] = sol.K
        assist_expected = np.zeros((n_ref, 2))
        assist_expected[n_hold:n_ticks] = expected

        xi = self._motor_noise_sequence(rng, n_ref)
        n_emg = 2 * n_ticks + 1  # 2 kHz samples from the start to the release
        carrier = self._carrier(rng, n_emg)
        sensor = self.sensor_noise * rng.standard_normal((n_emg, len(MUSCLES)))
        # tau[s] is the human torque acting during step s; before the recording the human
        # was holding, so the first n_emd are the hold torque.
        tau = np.zeros((n_ref, 2))
        intended_tau = np.zeros((n_ref, 2))
        tau[:n_emd] = hold_torque
        intended_tau[:n_emd] = hold_torque
        # activation[i]: of the command issued at tick i, i.e. of tau[i + n_emd].
        activation = np.empty((n_ticks + 1, len(MUSCLES)))

        x = np.array([*self.task.start, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        xs = np.empty((n_ticks + 1, 8))
        pressure_ref = np.zeros((n_ticks + 1, 2))
        if assist is not None:
            raw = np.empty((n_emg, len(MUSCLES)))
            online = CausalEnvelope(EMG_RATE, len(MUSCLES))
            emg_max = self.emg_max
            if callable(getattr(assist, "reset", None)):
                assist.reset()
        applied = np.zeros((n_ticks + 1, 2))
        impedance = np.hstack([np.diag(INTRINSIC_STIFFNESS), np.diag(INTRINSIC_DAMPING)])
        dt, strength, motor_noise, predict = self.dt, self.strength, self.motor_noise, self.arm.rollout
        for i in range(n_ticks + 1):
            xs[i] = x
            # The command issued now acts at step j, from the state predicted for then.
            j = i + n_emd
            x_hat = predict(x[:4], intended_tau[i:j] + assist_expected[i:j], dt)[-1]
            c = np.minimum(np.maximum(u_ref[j] - assist_expected[j] + gains[j] @ (x_hat - x_ref[j]), -strength), strength)
            intended_tau[j] = c
            tau[j] = np.minimum(np.maximum(c + motor_noise * np.abs(c) * xi[j], -strength), strength)
            # Intrinsic muscle visco-elasticity acts without delay (not neural: not in the EMG).
            applied[i] = tau[i] + impedance @ (x_ref[i] - x[:4])
            if i == n_ticks:
                break
            u = np.zeros(2)
            if assist is not None:
                activation[i] = self.activation(tau[j]) + cocontraction[i]
                # New samples at this tick: 2i-1 (previous tick's activation) and 2i.
                lo = max(0, 2 * i - 1)
                rows = np.arange(lo, 2 * i + 1)
                raw[rows] = self.emg_gain * activation[rows // 2] * carrier[rows] + sensor[rows]
                env = online.process(raw[rows])[-1] / emg_max
                u = np.asarray(assist.tick(i * dt, env, x[0:2].copy(), x[2:4].copy(), x[4:6].copy()), dtype=np.float64)
                if u.shape != (2,):
                    raise ValueError(f"assist.tick must return shape (2,), got {u.shape}")
                pressure_ref[i] = u
            x = self.plant.step(x, u, dt, applied[i])

        # The EMG of the command issued at tick i, i.e. of tau[i + n_emd]; the same
        # arithmetic as the per-tick path, so both give identical samples.
        tau_issued = tau[n_emd : n_emd + n_ticks + 1]
        if assist is None:
            activation = self.activation(tau_issued) + cocontraction
            raw = self.emg_gain * activation[np.arange(n_emg) // 2] * carrier + sensor
        else:
            # The release tick has no assist call; its two samples complete the record.
            activation[-1] = self.activation(tau_issued[-1]) + cocontraction[-1]
            rows = np.arange(max(0, n_emg - 2), n_emg)
            raw[rows] = self.emg_gain * activation[rows // 2] * carrier[rows] + sensor[rows]
        env = percent_mvc(CausalEnvelope(EMG_RATE, len(MUSCLES)).process(raw), self.emg_max)
        flight = ball_flight(self.body, xs[-1, :4], self._task(distance))
        return Trial(
            time=np.arange(n_ticks + 1) * dt,
            q=xs[:, 0:2],
            qd=xs[:, 2:4],
            rate=1.0 / dt,
            emg=raw,
            envelope=env,
            emg_max=self.emg_max,
            emg_rate=EMG_RATE,
            goal=distance,
            subject=self.subject_id,
            condition=condition,
            channels=CHANNELS,
            tau_human=applied,
            pressure=xs[:, 4:6],
            pressure_ref=pressure_ref,
            miss=flight.miss,
            scored=flight.scored,
        )

    def _cocontraction(self, own_torque: np.ndarray, n_hold: int, n_prep: int, n: int) -> np.ndarray:
        """Preparatory co-activation (fraction of MVC) at each tick, shape (n, 8).

        Each joint's level is `preparation` times the mean planned |torque| / strength of
        the human's own plan (vigorous throws are prepared with more co-contraction); a
        muscle gets the levels of the joints it spans, weighted by its moment arms. It rises
        as a raised cosine over the `n_prep` ticks before the movement starts and then stays.
        """
        effort = np.mean(np.abs(own_torque), axis=0) / self.strength
        span = np.abs(MOMENT_ARMS) / np.abs(MOMENT_ARMS).sum(axis=0)
        level = self.preparation * (effort @ span)
        ramp = np.zeros(n)
        start = n_hold - n_prep
        if n_prep > 0:
            ramp[start:n_hold] = 0.5 * (1.0 - np.cos(np.pi * np.arange(n_prep) / n_prep))
        ramp[n_hold:] = 1.0
        return ramp[:, None] * level

    def _motor_noise_sequence(self, rng, n: int) -> np.ndarray:
        """Unit-variance AR(1) noise with correlation time `NOISE_CORRELATION`, shape (n, 2)."""
        a = math.exp(-self.dt / NOISE_CORRELATION)
        e = rng.standard_normal((n, 2))
        xi = np.empty((n, 2))
        xi[0] = e[0]  # the stationary distribution
        xi[1:] = signal.lfilter([math.sqrt(1.0 - a * a)], [1.0, -a], e[1:], axis=0, zi=a * e[:1])[0]
        return xi

    @staticmethod
    def _expected(expected_assist, distance: float, horizon: int) -> np.ndarray:
        if expected_assist is None:
            return np.zeros((horizon, 2))
        profile = expected_assist(distance) if callable(expected_assist) else expected_assist
        return v.finite_array(profile, "expected_assist", (horizon, 2))

    def throw_trials(self, distances: Sequence[float] = (1.0, 2.0, 3.0), n: int = 10, *, session: int = 0, assist=None, expected_assist=None, condition: str | None = None) -> TrialSet:
        """`n` throws to each distance, in the order ``d1 x n, d2 x n, ...``.

        Parameters
        ----------
        distances : sequence of float
            Goals (m).
        n : int
            Trials per distance.
        session, assist, expected_assist, condition
            As in `throw`.

        Returns
        -------
        TrialSet
        """
        if isinstance(distances, (int, float)):
            distances = (distances,)
        distances = [v.positive(d, "distances") for d in distances]
        if not distances:
            raise ValueError("distances must not be empty")
        n = v.positive_int(n, "n")
        return TrialSet(
            self.throw(d, k, session=session, assist=assist, expected_assist=expected_assist, condition=condition)
            for d in distances
            for k in range(n)
        )
