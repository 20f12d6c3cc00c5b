"""The simulated wearer's tick in numpy: the Python implementation the Rust core
(`goalassist._core.WearerThrow`) replaced, kept as the reference it is compared with.

`PythonThrow(**setup)` takes the set-up `ThrowRun` gives the core (the same models, plan
tables and noise draws) and has the core's interface (`tick`, `run_vented`, `sample`, `done`,
`i`, `release_tick`, `trigger_tick`, `release_by`, `state`, `records`), so a `ThrowRun` can
run on either. The estimator parts (`DelayLine`, `DelayedEstimator`, `expected_excitation`)
are checked on their own against scipy in ``tests/test_wearer_parts.py``.

The estimate is an extended Kalman filter at the lagged time ``i - d_p`` on the internal
model, fused with the delayed joint sample (``H = [I 0]``) and the older seen hand (``H =
[J(q) 0]``, its variance inflated by ``(|J qd| (d_v - d_p) dt)^2``), rolled forward with the
efference copy to the tick the command acts at.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from goalassist import _core
from goalassist.wearer import electrodes

#: SD of unexpected joint accelerations the estimator allows for (rad/s^2).
MODEL_ACCELERATION_SD = 5.0


class DelayLine:
    """Samples pushed at each tick come out `delay` ticks later; `initial` before that."""

    def __init__(self, delay: int, initial: np.ndarray):
        if delay < 0:
            raise ValueError(f"delay must be >= 0 ticks, got {delay}")
        self.delay = int(delay)
        self._buf = np.tile(np.asarray(initial, dtype=np.float64), (self.delay + 1, 1))
        self._head = 0  # slot of the newest sample

    def push(self, sample) -> None:
        self._head = (self._head + 1) % self._buf.shape[0]
        self._buf[self._head] = sample

    def delayed(self) -> np.ndarray:
        return self._buf[(self._head + 1) % self._buf.shape[0]].copy()


def expected_excitation(u, sd) -> np.ndarray:
    """``E[clip(u + sd xi, 0, 1)]``, ``xi ~ N(0, 1)``."""
    u = np.asarray(u, dtype=np.float64)
    sd = np.broadcast_to(np.asarray(sd, dtype=np.float64), u.shape)
    out = np.clip(u, 0.0, 1.0)
    k = sd > 0
    if np.any(k):
        m, s = u[k], sd[k]
        a, b = -m / s, (1.0 - m) / s
        pdf = lambda z: np.exp(-0.5 * z * z) / np.sqrt(2.0 * np.pi)  # noqa: E731
        out[k] = m * (ndtr(b) - ndtr(a)) + s * (pdf(a) - pdf(b)) + ndtr(-b)
    return out


class EfferenceCopy:
    """The commands by the tick they act at; negative ticks read the first (the hold)."""

    def __init__(self, commands: np.ndarray):
        self._c = commands

    def __getitem__(self, s):
        if isinstance(s, slice):
            start, stop = s.start, s.stop
            if start < 0:
                head = np.repeat(self._c[:1], min(-start, stop - start), axis=0)
                return np.vstack([head, self._c[0:stop]]) if stop > 0 else head
            return self._c[start:stop]
        return self._c[max(s, 0)]


class DelayedEstimator:
    """Extended Kalman filter at the lagged time, plus forward prediction (module docstring);
    ``later = (tick, model)`` switches the internal model from `tick` on."""

    def __init__(self, model, x0, dt: float, commands, *, angle_noise: float, velocity_noise: float, motor_sd, hand=None, vision_noise: float = 0.05, vision_lag: int = 0, p0: float = 1e-6, start_tick: int = -1, later=None):
        self.model, self.dt, self.commands = model, float(dt), commands
        self._later = later
        self.x = np.array(x0, dtype=np.float64)
        nx = self.x.shape[0]
        self.P = np.eye(nx) * p0
        self._H = np.zeros((4, nx))
        self._H[:, :4] = np.eye(4)
        self._R = np.diag([angle_noise**2] * 2 + [velocity_noise**2] * 2) + 1e-12 * np.eye(4)
        self._Q = np.zeros((nx, nx))
        self._Q[2:4, 2:4] = np.eye(2) * (MODEL_ACCELERATION_SD * dt) ** 2
        self._motor_sd, self._hand = motor_sd, hand
        self._vision_var, self._vision_lag = vision_noise**2, int(vision_lag)
        self.lag_tick = int(start_tick)

    def update(self, proprio: np.ndarray, vision: np.ndarray | None = None) -> None:
        u = self.commands[self.lag_tick]
        model = self._model_at(self.lag_tick)
        a, b = model.jacobians(self.x, u, self.dt)
        self.x = model.step(self.x, u, self.dt)
        sd = self._motor_sd(u)
        self.P = a @ self.P @ a.T + (b * sd**2) @ b.T + self._Q
        self.lag_tick += 1
        self._fuse(self._H, self._R, np.asarray(proprio, dtype=np.float64) - self._H @ self.x)
        if vision is not None and self._hand is not None:
            pos, jac = self._hand(self.x[:2])
            gap = np.abs(jac @ self.x[2:4]) * self._vision_lag * self.dt
            h = np.zeros((2, self.x.shape[0]))
            h[:, :2] = jac
            self._fuse(h, np.diag(self._vision_var + gap**2), np.asarray(vision, dtype=np.float64) - pos)

    def _fuse(self, h, r, innovation) -> None:
        ph = self.P @ h.T
        k = np.linalg.solve(h @ ph + r, ph.T).T
        self.x = self.x + k @ innovation
        self.P = self.P - k @ ph.T
        self.P = 0.5 * (self.P + self.P.T)

    def predict(self, tick: int) -> np.ndarray:
        n = tick - self.lag_tick
        if n < 0:
            raise ValueError(f"cannot predict tick {tick}: the estimate is already at tick {self.lag_tick}")
        if n == 0:
            return self.x.copy()
        if self._later is None or tick <= self._later[0] or self.lag_tick >= self._later[0]:
            return self._model_at(self.lag_tick).rollout(self.x, self.commands[self.lag_tick : tick], self.dt)[-1]
        switch = self._later[0]
        x = self.model.rollout(self.x, self.commands[self.lag_tick : switch], self.dt)[-1]
        return self._later[1].rollout(x, self.commands[switch:tick], self.dt)[-1]

    def _model_at(self, tick: int):
        return self._later[1] if self._later is not None and tick >= self._later[0] else self.model


class PythonThrow:
    """One throw's ticks in numpy, from `ThrowRun`'s set-up (module docstring)."""

    def __init__(self, *, plant, rest_model, moving_model, onset, x0, u_hold, dt, emd, proprio_delay, vision_delay, angle_noise, velocity_noise, vision_noise, noise_scale, noise_constant, lengths, release_point, release_direction, jitter, latest, u_ref, x_ref, gains, extra, slack_tone, mixing, emg_gain, emg_shape, xi, proprio_noise, vision_draws, carrier, sensor, pressure_noise):
        self._plant, self._dt, self._emd, self._onset, self._latest = plant, dt, emd, onset, latest
        self._scale, self._constant, self._lengths = noise_scale, noise_constant, tuple(lengths)
        self._point, self._direction, self._jitter = release_point, release_direction, jitter
        self._u_ref, self._x_ref, self._gains, self._extra, self._slack_tone = u_ref, x_ref, gains, extra, slack_tone
        self._mixing, self._emg_gain, self._emg_shape = mixing, emg_gain, emg_shape
        self._xi, self._proprio_noise, self._vision_noise, self._carrier, self._sensor, self._pressure_noise = xi, proprio_noise, vision_draws, carrier, sensor, pressure_noise
        self._robot = isinstance(plant, _core.MuscleArmPam)
        self.release_tick, self.trigger_tick = latest, None
        self.release_by = "latest" if release_point is not None else "clock"
        n_ref, n_emg = u_ref.shape[0], 2 * latest + 1
        self._intended, self._expected, self._actual = (np.zeros((n_ref, 6)) for _ in range(3))
        self._intended[:emd] = u_hold
        self._expected[:emd] = expected_excitation(u_hold, self._motor_sd(u_hold))
        self._actual[:emd] = self._noisy(u_hold, xi[:emd])
        self._issued = np.zeros((latest + 1, 6))
        self._x = np.array(x0, dtype=np.float64)
        self._proprio = DelayLine(proprio_delay, self._x[:4])
        self._vision = DelayLine(vision_delay, self._hand(self._x[:2])[0])
        self._estimator = DelayedEstimator(
            rest_model, np.concatenate([self._x[:4], self._expected[0]]), dt, EfferenceCopy(self._expected), start_tick=-proprio_delay - 1,
            later=(onset, moving_model), angle_noise=angle_noise, velocity_noise=velocity_noise, motor_sd=self._motor_sd,
            hand=self._hand, vision_noise=vision_noise, vision_lag=vision_delay - proprio_delay,
        )
        self._xs = np.empty((latest + 1, self._x.shape[0]))
        self._sensed = np.empty((latest + 1, 4))
        self._estimates = np.empty((latest + 1, 10))
        self._raw = np.empty((n_emg, 8))
        self._pressure_ref = np.zeros((latest + 1, 2))
        self.i = 0
        self._emg = self._arrive()

    def _hand(self, q):
        return _core.hand_position(self._lengths, q), _core.hand_jacobian(self._lengths, q)

    def _motor_sd(self, u) -> np.ndarray:
        return self._scale * np.abs(u) + self._constant

    def _noisy(self, u, xi) -> np.ndarray:
        return np.clip(u + self._motor_sd(u) * xi, 0.0, 1.0)

    @property
    def done(self) -> bool:
        return self.i == self.release_tick

    def _release_rule(self, i: int, j: int, x_hat: np.ndarray) -> None:
        if self._point is None or self.trigger_tick is not None or j <= self._onset:
            return
        if (self._hand(x_hat[:2])[0] - self._point) @ self._direction >= 0:
            self.trigger_tick = j
            self.release_tick = min(max(j + self._jitter, i + 1), self._latest)
            self.release_by = "trigger"

    def _arrive(self) -> np.ndarray:
        i, x = self.i, self._x
        self._xs[i] = x
        y = x[:4] + self._proprio_noise[i]
        self._sensed[i] = y
        self._proprio.push(y)
        self._vision.push(self._hand(x[:2])[0] + self._vision_noise[i])
        self._estimator.update(self._proprio.delayed(), self._vision.delayed())
        self._estimates[i] = self._estimator.x
        j = i + self._emd
        x_hat = self._estimator.predict(j)
        if i < self.release_tick:
            self._release_rule(i, j, x_hat)
        if self._slack_tone is not None and j >= self._onset:
            u = np.full(6, self._slack_tone)
        else:
            u = np.clip(self._u_ref[j] + self._gains[j] @ (x_hat - self._x_ref[j]) + self._extra[j], 0.0, 1.0)
        self._intended[j] = u
        self._expected[j] = expected_excitation(u, self._motor_sd(u))
        self._actual[j] = self._noisy(u, self._xi[j])
        self._issued[i] = self._actual[j]
        rows = np.arange(max(0, 2 * i - 1), 2 * i + 1)
        amp = electrodes.emg_amplitude(self._issued[rows // 2], self._emg_shape) @ self._mixing.T
        emg = self._emg_gain * amp * self._carrier[rows] + self._sensor[rows]
        self._raw[rows] = emg
        return emg

    def sample(self):
        x = self._x
        pressure = x[10:12] + self._pressure_noise[self.i] if self._robot else np.zeros(2)
        return self._emg, x[0:2].copy(), x[2:4].copy(), pressure

    def tick(self, command):
        if self.done:
            raise ValueError("the throw is over (done): call finish()")
        u = np.asarray(command, dtype=np.float64)
        i = self.i
        if self._robot:
            u = np.clip(np.where(np.isfinite(u), u, 0.0), 0.0, 0.8)
            self._pressure_ref[i] = u
            self._x = self._plant.step(self._x, np.concatenate([self._actual[i], u]), self._dt)
        else:
            self._x = self._plant.step(self._x, self._actual[i], self._dt)
        self.i += 1
        self._emg = self._arrive()
        return self.sample()

    def run_vented(self) -> None:
        while not self.done:
            self.tick(np.zeros(2))

    @property
    def state(self) -> np.ndarray:
        return self._x.copy()

    @state.setter
    def state(self, x) -> None:
        self._x = np.array(x, dtype=np.float64)

    def records(self):
        return (self._xs.copy(), self._sensed.copy(), self._estimates.copy(), self._raw.copy(), self._pressure_ref.copy(), self._intended.copy(), self._expected.copy(), self._actual.copy())
