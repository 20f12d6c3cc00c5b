"""
Import recorded throws from C3D
===============================

Motion-capture labs store joint angles and analog EMG in C3D files. `read_c3d` imports one
throw as a `Trial` given which labels hold what; `save_trials` / `load_trials` keep a set
of trials in one versioned file. With no recordings of people in the project, this example
first writes a C3D file from a simulated throw (with ezc3d), then reads it back as a lab
would read its own.
"""

# %%
import tempfile
from pathlib import Path

import ezc3d
import numpy as np

import goalassist as ga
from goalassist.wearer import SimulatedSubject

folder = Path(tempfile.mkdtemp())
wearer = SimulatedSubject(seed=2)
throw = wearer.throw(3.0)

# Write it as a lab's system would: angles in degrees as points at 1 kHz, EMG in mV as
# analog channels at 2 kHz (two analog samples per point frame).
c3d = ezc3d.c3d()
n = throw.n_samples
c3d["parameters"]["POINT"]["RATE"]["value"] = [throw.rate]
c3d["parameters"]["POINT"]["LABELS"]["value"] = ("RShoulderAngles", "RElbowAngles")
points = np.zeros((4, 2, n))
points[0, 0], points[0, 1], points[3] = np.degrees(throw.q[:, 0]), np.degrees(throw.q[:, 1]), 1.0
c3d["parameters"]["ANALOG"]["RATE"]["value"] = [throw.emg_rate]
c3d["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(throw.channels)
c3d["parameters"]["ANALOG"]["UNITS"]["value"] = tuple(["mV"] * len(throw.channels))
emg = np.vstack([throw.emg, throw.emg[-1:]])[: 2 * n]  # pad to whole frames
c3d["data"]["points"] = points
c3d["data"]["analogs"] = (1e3 * emg.T)[None]
c3d.write(str(folder / "throw.c3d"))

# %%
# Read it back. Without velocity channels, the velocities are the causal backward difference
# of the angles, as an encoder-differencing controller would compute them.
mapping = {"emg": list(throw.channels), "q1": ("RShoulderAngles", 0), "q2": ("RElbowAngles", 0)}
trial = ga.read_c3d(folder / "throw.c3d", mapping, goal=3.0, subject="lab-1", condition="NA", emg_max=wearer.emg_max)
print(trial.n_samples, "samples;", trial.channels)
print("largest angle difference after the round trip (rad):", np.abs(trial.q - throw.q).max())

# %%
# A set of trials in one file, read back exactly.
ga.save_trials(folder / "session.npz", [trial])
again = ga.load_trials(folder / "session.npz")
print(again, again[0].equals(trial))

# %%
# The imported throw, with envelopes computed from the raw EMG by the causal online chain.
fig = ga.plot_trial(again[0])
