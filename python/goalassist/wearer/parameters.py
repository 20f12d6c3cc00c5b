"""The simulated wearer's parameters: one table, each with a valid range, a draw, a unit and a
source.

A simulated person is a draw from these ranges (`WearerParams.draw`), so subjects differ the
way people do. Any parameter can be overridden (`SimulatedSubject(seed, **overrides)`); a value
outside the valid range is refused. Where the literature gives no number for a quantity the
table says "assumption" and states the range used; nothing here was tuned to reproduce the
paper's results.

The table is `PARAMETERS`; ``python -m goalassist.wearer.parameters`` prints it as Markdown.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from .. import _validation as v


#: How re-plans end: ``"converged"`` (to the wearer's plan tolerance, or an honest non-converged status) or
#: ``"capped"`` (at a fixed iteration count, the old rule).
REPLAN_RULES = ("converged", "capped")
#: Release rules (`SimulatedSubject(release=...)`): ``"sensed"``, the wearer lets go when its
#: estimate reaches the planned release point (`goalassist.wearer.subject`); ``"clock"``, the ball leaves
#: exactly ``horizon`` ticks after the movement start, whatever the arm did.
RELEASE_RULES = ("sensed", "clock")


class ParameterSpec(NamedTuple):
    """One wearer parameter: valid range ``[low, high]``, the draw of a new subject, unit, source."""

    name: str
    low: float
    high: float
    draw: tuple  # ("uniform", a, b) | ("normal", mean, sd) | ("lognormal", mu, sigma) | ("fixed", value)
    unit: str
    source: str
    description: str

    def sample(self, rng: np.random.Generator) -> float:
        kind, *args = self.draw
        if kind == "uniform":
            x = rng.uniform(*args)
        elif kind == "normal":
            x = rng.normal(*args)
        elif kind == "lognormal":
            x = rng.lognormal(*args)
        else:
            x = args[0]
        return float(np.clip(x, self.low, self.high))


#: Every parameter of a simulated wearer, in the order they are drawn.
PARAMETERS: tuple[ParameterSpec, ...] = (
    # --- body ---
    ParameterSpec("body_mass", 45.0, 110.0, ("normal", 72.0, 9.0), "kg",
                  "adult range; segment masses follow from it (Winter 2009, Table 4.1)", "body mass"),
    ParameterSpec("height", 1.50, 2.00, ("normal", 1.72, 0.07), "m",
                  "adult range; segment lengths follow from it (Winter 2009, Table 4.1)", "standing height"),
    ParameterSpec("strength", 0.5, 2.0, ("uniform", 0.8, 1.25), "x",
                  "factor on the body-size-scaled maximal muscle forces; inter-individual strength differs by a factor of "
                  "about 2 (Holzbaur et al. 2007, upper-limb muscle volumes)", "muscle strength factor"),
    ParameterSpec("activation_ms", 5.0, 30.0, ("uniform", 10.0, 20.0), "ms",
                  "activation time constant 10-20 ms (Winters & Stark 1985; Thelen 2003 uses 15 ms)", "muscle activation time constant"),
    ParameterSpec("deactivation_ms", 20.0, 100.0, ("uniform", 40.0, 60.0), "ms",
                  "deactivation time constant 40-60 ms (Winters & Stark 1985; Thelen 2003 uses 50 ms)", "muscle deactivation time constant"),
    # --- motor noise (in muscle space) ---
    ParameterSpec("noise_scale", 0.0, 0.5, ("uniform", 0.03, 0.08), "-",
                  "signal-dependent noise, SD proportional to the command (Harris & Wolpert 1998); white per 1 ms "
                  "excitation sample. Its size is set from steady isometric force variability of a few percent (Jones, "
                  "Hamilton & Wolpert 2002): after the activation filter (scale * sqrt(dt / (2 tau))) and the steep "
                  "activation-frequency relation this range gives a 1-4 % force CV and a resting arm that moves "
                  "< 0.1 rad/s; 0.2-0.5 would shake it at ~1 rad/s", "signal-dependent excitation noise, SD per unit excitation"),
    ParameterSpec("noise_constant", 0.0, 0.1, ("uniform", 0.005, 0.02), "excitation",
                  "small constant part (Todorov 2005 uses additive plus multiplicative noise); assumption on its size",
                  "constant excitation noise SD"),
    # --- delays and sensing ---
    ParameterSpec("emd_ms", 0.0, 70.0, ("uniform", 10.0, 30.0), "ms",
                  "transport part of the electro-mechanical delay, EMG to force, beyond the activation dynamics "
                  "(Lloyd & Besier 2003 calibrate 10-100 ms in total; EMG-driven models bound it to 0-70 ms)", "electro-mechanical delay"),
    ParameterSpec("proprioceptive_delay_ms", 20.0, 80.0, ("uniform", 30.0, 60.0), "ms",
                  "short-latency (~25-30 ms) to long-latency (~50-60 ms) proprioceptive feedback (Scott 2004; "
                  "Pruszynski & Scott 2012)", "proprioceptive delay"),
    ParameterSpec("visual_delay_ms", 80.0, 250.0, ("uniform", 100.0, 150.0), "ms",
                  "visuomotor feedback latency 100-150 ms (Saunders & Knill 2003; Franklin & Wolpert 2011)", "visual delay"),
    ParameterSpec("angle_noise", 0.0, 0.1, ("uniform", 0.01, 0.03), "rad",
                  "joint position sense errors of about 1-3 deg (Goble 2010, review of position matching)", "joint-angle sensing noise SD"),
    ParameterSpec("velocity_noise", 0.0, 1.0, ("uniform", 0.05, 0.2), "rad/s",
                  "assumption: velocity sense a few percent of the throw's 5-15 rad/s (muscle-spindle rate coding)", "joint-velocity sensing noise SD"),
    ParameterSpec("vision_noise", 0.0, 0.5, ("uniform", 0.02, 0.08), "m",
                  "assumption: where the ball passed the hoop, judged by eye, to a few cm", "seen miss noise SD"),
    # --- planning and aim ---
    ParameterSpec("effort", 1e-3, 10.0, ("fixed", 1.0), "-",
                  "weight of the excitation effort (R = 2 effort per excitation^2 s) against the release error "
                  "(terminal weights 2e4 per rad^2, 2e3 per (rad/s)^2), as in energy-optimal reaching (Li & Todorov "
                  "2004); fixed, not drawn. Chosen for the solver's conditioning: 0.01-1 all put the planned release "
                  "within 1e-3 of its target", "effort weight"),
    ParameterSpec("planning_noise", 0.0, 0.1, ("uniform", 0.01, 0.03), "-",
                  "assumption: trial-to-trial SD of the aimed distance, relative; order of the scatter of skilled "
                  "underhand throws", "aim variability"),
    ParameterSpec("aim_rate", 0.0, 1.0, ("uniform", 0.2, 0.4), "-",
                  "fraction of a seen miss corrected on the next throw (van Beers 2009: 0.2-0.4 in reaching)", "aim learning rate"),
    # --- internal model of the robot, and its learning ---
    ParameterSpec("exo_mass_prior", 0.3, 3.0, ("uniform", 0.6, 1.4), "x",
                  "assumption: first guess of the robot's link mass before wearing it, as a factor of the truth", "prior robot mass belief"),
    ParameterSpec("fast_retention", 0.5, 1.0, ("uniform", 0.85, 0.95), "-",
                  "two-state adaptation, fast process (Smith, Ghazizadeh & Shadmehr 2006: A_f = 0.92)", "fast retention A_f"),
    ParameterSpec("fast_rate", 0.0, 0.5, ("uniform", 0.03, 0.2), "-",
                  "fast process learning rate (Smith et al. 2006: B_f = 0.03 in force fields; faster in visuomotor "
                  "tasks; upper end an assumption)", "fast learning rate B_f"),
    ParameterSpec("slow_retention", 0.9, 1.0, ("uniform", 0.99, 0.999), "-",
                  "slow process (Smith et al. 2006: A_s = 0.996)", "slow retention A_s"),
    ParameterSpec("slow_rate", 0.0, 0.2, ("uniform", 0.004, 0.04), "-",
                  "slow process learning rate (Smith et al. 2006: B_s = 0.004; upper end an assumption)", "slow learning rate B_s"),
    # --- EMG ---
    ParameterSpec("emg_shape", -3.0, -0.01, ("uniform", -2.5, -0.5), "-",
                  "EMG-to-activation shape factor A, a = (exp(A e) - 1) / (exp(A) - 1), -3 < A < 0 (Lloyd & Besier "
                  "2003; Buchanan et al. 2004)", "EMG-force shape factor"),
    ParameterSpec("crosstalk", 0.0, 0.3, ("uniform", 0.05, 0.15), "-",
                  "share of a neighbouring muscle's signal on an electrode; up to 10-15 % (De Luca & Merletti 1988)", "EMG cross-talk"),
    ParameterSpec("sensor_noise", 0.0, 5e-5, ("uniform", 3e-6, 8e-6), "V",
                  "surface-EMG amplifier and electrode noise of a few uV rms (De Luca 2010; SENIAM)", "EMG sensor noise"),
    ParameterSpec("tone", 0.0, 0.1, ("uniform", 0.01, 0.03), "excitation",
                  "resting muscle activity of 1-3 % MVC", "resting excitation"),
    ParameterSpec("cocontraction", 0.0, 0.3, ("uniform", 0.0, 0.1), "excitation",
                  "hypothesis: extra excitation on all six muscles while preparing and throwing, more for accurate "
                  "tasks (Gribble et al. 2003); 0 switches it off", "co-contraction"),
    ParameterSpec("preparation_ms", 50.0, 400.0, ("uniform", 180.0, 220.0), "ms",
                  "assumption: the co-contraction ramps up over this time before the movement starts", "preparation time"),
    # --- release ---
    ParameterSpec("release_jitter_ms", 0.0, 30.0, ("uniform", 3.0, 10.0), "ms",
                  "SD of the ball-release time about the time the wearer's release rule asks for. Recreational throwers "
                  "time release to about 10 ms, and that timing decides most of the high-low error (Hore et al. 1996, "
                  "J Neurophysiol 75:1013); expert dart players reduce their timing error to a few ms, novices do not "
                  "(Nasu et al. 2014); accuracy would need about 1 ms (Calvin 1983; Chowdhary & Challis 1999). The "
                  "3-10 ms draw spans skilled to recreational; for a seated underhand throw it is an assumption",
                  "release-timing jitter SD"),
    ParameterSpec("tactile_delay_ms", 0.0, 30.0, ("uniform", 2.0, 10.0), "ms",
                  "assumption: the fingertip tactile sensor's release marker reaches the robot this long after the ball "
                  "leaves (the ball uncouples from the fingers over a few ms, Watts, Pessotto & Hore 2004; threshold and "
                  "sampling of the sensor)", "tactile release-marker delay"),
)

_BY_NAME = {p.name: p for p in PARAMETERS}
#: Per-channel EMG gain (V per unit amplitude): electrode placement and skin, 1 mV x lognormal(0, 0.35).
EMG_GAIN_SIGMA = 0.35


@dataclasses.dataclass(frozen=True)
class WearerParams:
    """A simulated person: one value for every entry of `PARAMETERS` plus the per-channel EMG
    gains. Build with `draw`; fields are in the units of the table."""

    body_mass: float
    height: float
    strength: float
    activation_ms: float
    deactivation_ms: float
    noise_scale: float
    noise_constant: float
    emd_ms: float
    proprioceptive_delay_ms: float
    visual_delay_ms: float
    angle_noise: float
    velocity_noise: float
    vision_noise: float
    effort: float
    planning_noise: float
    aim_rate: float
    exo_mass_prior: float
    fast_retention: float
    fast_rate: float
    slow_retention: float
    slow_rate: float
    emg_shape: float
    crosstalk: float
    sensor_noise: float
    tone: float
    cocontraction: float
    preparation_ms: float
    release_jitter_ms: float
    tactile_delay_ms: float
    emg_gain: tuple = ()

    @classmethod
    def draw(cls, rng: np.random.Generator, **overrides) -> WearerParams:
        """Draw every parameter (always all of them, in a fixed order, so an override leaves the
        other draws unchanged), then apply `overrides` after checking their ranges."""
        values = {p.name: p.sample(rng) for p in PARAMETERS}
        values["emg_gain"] = tuple(1e-3 * rng.lognormal(0.0, EMG_GAIN_SIGMA, size=8))
        for name, value in overrides.items():
            values[name] = check(name, value)
        return cls(**values)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["emg_gain"] = list(self.emg_gain)
        return d


def check(name: str, value):
    """`value` for parameter `name`, or a ValueError naming it and its valid range."""
    if name == "emg_gain":
        g = v.finite_array(value, "emg_gain", (8,))
        if not np.all(g > 0):
            raise ValueError("emg_gain must be > 0 V on every channel")
        return tuple(float(x) for x in g)
    if name not in _BY_NAME:
        raise ValueError(f"unknown wearer parameter {name!r}; known: {', '.join(sorted([*_BY_NAME, 'emg_gain']))}")
    p = _BY_NAME[name]
    v.real(value, name)  # a real number, not a string or a bool
    return v.table_value(name, value, p.low, p.high, p.unit)


def spec(name: str) -> ParameterSpec:
    """The table entry of `name` (ValueError if unknown)."""
    if name not in _BY_NAME:
        raise ValueError(f"unknown wearer parameter {name!r}; known: {', '.join(sorted(_BY_NAME))}")
    return _BY_NAME[name]


def markdown_table() -> str:
    """`PARAMETERS` as a Markdown table (name, valid range, draw, unit, source)."""
    rows = ["| parameter | valid range | drawn as | unit | source |", "|---|---|---|---|---|"]
    for p in PARAMETERS:
        kind, *args = p.draw
        drawn = {"uniform": "U({:g}, {:g})", "normal": "N({:g}, {:g})", "lognormal": "logN({:g}, {:g})", "fixed": "{:g}"}[kind].format(*args)
        rows.append(f"| `{p.name}`: {p.description} | [{p.low:g}, {p.high:g}] | {drawn} | {p.unit} | {p.source} |")
    return "\n".join(rows)


def rst_table() -> str:
    """`PARAMETERS` as a reStructuredText list-table (the docs' wearer page includes it)."""
    rows = [".. list-table::", "   :header-rows: 1", "   :widths: 22 12 12 8 46", "", "   * - parameter", "     - valid range", "     - drawn as", "     - unit", "     - source"]
    for p in PARAMETERS:
        kind, *args = p.draw
        drawn = {"uniform": "U({:g}, {:g})", "normal": "N({:g}, {:g})", "lognormal": "logN({:g}, {:g})", "fixed": "{:g}"}[kind].format(*args)
        rows += [f"   * - ``{p.name}``: {p.description}", f"     - [{p.low:g}, {p.high:g}]", f"     - {drawn}", f"     - {p.unit}", f"     - {p.source}"]
    return "\n".join(rows) + "\n"


def force_cv(noise_scale: float, tau_s: float, dt: float = 1e-3) -> float:
    """Coefficient of variation of a muscle's force under white excitation noise of SD
    ``noise_scale * u`` per `dt` sample, passed through a first-order activation filter of
    time constant `tau_s`: the discrete filter's noise gain ``sqrt(c^2 / (1 - (1 - c)^2))``,
    ``c = dt / tau``."""
    c = dt / tau_s
    return noise_scale * math.sqrt(c * c / (1.0 - (1.0 - c) ** 2))


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(rst_table() if "--rst" in sys.argv else markdown_table())
