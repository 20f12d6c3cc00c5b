"""
Assist a simulated wearer
=========================

The whole loop: a bank of optimal 1 m and 3 m throws, a calibrated weight map, a goal
estimator trained on the wearer's throws, and the Rust `AssistController`, which at every
1 ms tick watches for the motion onset, estimates the goal from the EMG and joint window
before it, and blends the policies. The wearer throws to 2 m with and without assist.
"""

# %%
import numpy as np

import goalassist as ga
from goalassist.wearer import SimulatedSubject

wearer = SimulatedSubject(seed=0)
body = wearer.body  # the wearer's own arm, exoskeleton and ball
bank = ga.BlendedPolicy([ga.plan_throw(body, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
wmap = ga.calibrate_weights(bank, body)

# %%
# As in the paper, the estimator learns from assisted throws to 1 m and 3 m whose goal is
# known: during training the controller is told the goal instead of estimating it.
def known_goal_controller(goal):
    """A controller whose goal "estimate" is the constant `goal` (zero coefficients)."""
    return ga.AssistController(bank, goal_model=(np.zeros(12), goal), weights=wmap, latency_ms=80, window_ms=30)


train = [wearer.throw(d, k, assist=known_goal_controller(d)) for d in (1.0, 3.0) for k in range(6)]
X, y = ga.onset_features(train, latency_ms=80, window_ms=30)
est = ga.GoalEstimator().fit(X, y)

ctrl = ga.AssistController(bank, goal_model=est.to_linear(), weights=wmap, latency_ms=80, window_ms=30)
assisted, unassisted = [], []
for k in range(4):
    assisted.append(wearer.throw(2.0, k, session=1, assist=ctrl))
    print(f"assisted throw {k}: goal estimate {ctrl.goal_estimate:.2f} m, miss {assisted[-1].miss:+.2f} m, scored={assisted[-1].scored}")
    unassisted.append(wearer.throw(2.0, k, session=1))
    print(f"   the same throw, no assist: miss {unassisted[-1].miss:+.2f} m, scored={unassisted[-1].scored}")

# %%
# Whether the assist helps depends on the wearer, on how well the goal is estimated and on
# how the wearer's own plan and the robot's add up; these are a handful of throws of one
# simulated wearer who has not adapted to the assist. ``goalassist reproduce`` measures it
# over many throws and wearers.

# %%
# One assisted throw: what the controller commanded and what the wearer did.
fig = ga.plot_trial(assisted[0])

# %%
# And as a picture of the arm and the ball (``ga.animate_throw(assisted[0], "a.gif",
# subject=body)`` makes it a GIF).
fig2 = ga.draw_throw(assisted[0], subject=body)
