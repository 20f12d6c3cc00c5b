"""
Estimate the goal from EMG
==========================

A simulated wearer throws ten times to 1 m and ten times to 3 m without assist. From each throw, the
features are the eight EMG envelopes and the joint angles and velocities, averaged over
30 ms ending 80 ms before the motion onset. A PLS regression learns the goal from them and
is tested on throws to 2 m, a goal it never saw.
"""

# %%
import numpy as np
from matplotlib.figure import Figure

import goalassist as ga
from goalassist.wearer import SimulatedSubject

wearer = SimulatedSubject(seed=0)
print(wearer)
train = wearer.throw_trials(distances=(1.0, 3.0), n=10)
test = wearer.throw_trials(distances=(2.0,), n=6, session=1)
X, y = ga.onset_features(train, latency_ms=80, window_ms=30)
X2, y2 = ga.onset_features(test, latency_ms=80, window_ms=30)
est = ga.GoalEstimator(n_components=1).fit(X, y)
print("calibrated range of the estimates:", np.round(est.goal_range_, 2), "m")
y2_hat = est.predict(X2)
print(f"2 m throws: estimated {y2_hat.mean():.2f} +- {y2_hat.std():.2f} m")

# %%
# One throw over time: joint states, pressures (zero, no assist here) and the EMG
# envelopes; the shaded band is the window the estimator reads, the dotted line the onset.
fig = ga.plot_trial(test[0])

# %%
# The PLS score of every throw against its goal (the paper's figure of the feature space):
# the untrained 2 m throws fall between the trained ones.
fig2 = Figure(figsize=(5.5, 3.5), layout="constrained")
ax = fig2.subplots()
for data, goals, label in ((X, y, "trained (1 m, 3 m)"), (X2, y2, "tested (2 m)")):
    ax.plot(goals + np.linspace(-0.08, 0.08, len(goals)), est.project(data)[:, 0], "o", label=label)
ax.set_xlabel("goal (m)")
ax.set_ylabel("PLS score")
ax.legend()
ax.grid(alpha=0.3)

# %%
# The fitted map is affine in the features; the online controller evaluates exactly this.
coef, intercept = est.to_linear()
print("largest difference between coef @ psi + intercept and predict:", np.abs(X2 @ coef + intercept - y2_hat).max())
