"""What the refined goal estimate is trained on: three fits, the same wearers and test throws.

    python benches/refinement_training.py [--wearers 6]

The study's ``refined`` variant (`goalassist.refinement`) fits its maps on the assisted
training throws, where the controller knew the goal; on the A test throws the robot blends by
the paper's online estimate instead. On 20 wearers (``results/refined20``) its last estimate
was worse than the onset's at 2 and 3 m. This script checks two explanations on the first
``--wearers`` wearers of the study's seed 0 (the protocol of `goalassist.study.protocol` up to
the training block; then the A test block with the paper's estimate):

- ``full``: the study's fit (onset features + the latest window's 12 features);
- ``emg``: the latest window's EMG only (the robot moves the joints directly; the EMG only
  through the wearer's feedback);
- ``online-trained``: the study's features, fitted on a second block at the training goals
  driven like the test throws (the paper's online estimate), the wearer not learning from it.

Prints, per fit and distance, the RMSE and the median absolute error (m) of the last refined
estimate of the A test throws, beside the onset estimate's. No asserts.

Measured (6 wearers, 10 throws per goal and distance; RMSE / median |error|, m):

| fit | 1 m | 2 m | 3 m |
|---|---|---|---|
| onset (paper) | 1.34 / 0.39 | 1.37 / 1.07 | 1.46 / 0.55 |
| full | 1.13 / 0.44 | 1.74 / 1.29 | 3.23 / 0.61 |
| emg | 1.27 / 0.49 | 2.33 / 1.03 | 4.08 / 0.71 |
| online-trained | 0.80 / 0.42 | 1.50 / 1.19 | 5.70 / 0.76 |

Neither explanation holds: dropping the kinematics or training on throws driven as the test
throws are does not remove the 3 m failure. What is left is the fit itself: 24 features, one
PLS direction and about 20 training throws per update, extrapolating on test throws.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

from goalassist.estimator import GoalEstimator
from goalassist.refinement import movement_features, refinement_times
from goalassist.study.config import StudyConfig
from goalassist.study.estimation import fit_variant, has_feature_window
from goalassist.study.pipeline import _online_controller
from goalassist.study.protocol import TRAIN_SESSION, Setup, subject_seeds

#: The columns of the 24 movement features each fit reads.
FITS = {"full": np.arange(24), "emg": np.r_[np.arange(12), np.arange(12, 20)], "online-trained": np.arange(24)}


def fit_maps(trials, cols, latency, window) -> list:
    maps = []
    for tau in refinement_times():
        X, y = [], []
        for t in trials:
            try:
                X.append(movement_features(t, tau, latency, window)[cols])
                y.append(t.goal)
            except ValueError:
                pass
        maps.append(GoalEstimator(n_components=1).fit(np.array(X), np.array(y)) if len(set(y)) > 1 and len(y) >= 4 else None)
    return maps


def last_estimate(t, maps, cols, latency, window, onset: float) -> float:
    y = onset
    for tau, m in zip(refinement_times(), maps):
        try:
            f = movement_features(t, tau, latency, window)[cols]
        except ValueError:
            break
        if m is not None:
            y = float(m.predict(f[None])[0])
    return y


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wearers", type=int, default=6)
    a = ap.parse_args()
    warnings.simplefilter("ignore")
    cfg = StudyConfig(n_subjects=a.wearers, throws=10, seed=0, jobs=1)
    seeds = subject_seeds(cfg)
    out = {k: {d: [] for d in cfg.distances} for k in ("onset", *FITS)}
    for i in range(cfg.n_subjects):
        s = Setup(i, seeds[i], cfg)
        s.block(cfg.distances, condition="NR", robot=False)
        s.familiarise_na()
        s.block(cfg.distances, condition="NA")
        train = s.block(cfg.train_goals, condition="training", session=TRAIN_SESSION, assist=lambda d: s.known_goal_controller("A", d))
        usable = lambda t: has_feature_window(t, max(cfg.latencies_ms), cfg.window_ms)  # noqa: E731
        known = {g: [t for t, _, _ in row if usable(t)] for g, row in zip(cfg.train_goals, train)}
        known.update({g: [] for g in cfg.known_goal_goals if g not in known})
        fit = fit_variant("paper", known, cfg)
        lat, win = fit["latency_ms"], fit["window_ms"]
        snapshot = s.state()
        driven = s.block(cfg.train_goals, condition="training-online", session=TRAIN_SESSION + 10, assist=_online_controller(s, "A", fit), learn=False)
        s.restore(snapshot)
        sources = {"full": [t for g in cfg.train_goals for t in known[g]], "online-trained": [t for row in driven for t, _, _ in row if usable(t)]}
        sources["emg"] = sources["full"]
        maps = {k: fit_maps(sources[k], cols, lat, win) for k, cols in FITS.items()}
        rows = s.block(cfg.distances, condition="A", assist=_online_controller(s, "A", fit))
        for d, row in zip(cfg.distances, rows):
            for t, est, _ in row:
                onset = np.nan if est is None else est
                out["onset"][d].append(onset)
                for k, cols in FITS.items():
                    out[k][d].append(last_estimate(t, maps[k], cols, lat, win, onset))
        print(f"wearer {i + 1} of {cfg.n_subjects} done", flush=True)
    print(f"{'fit':>15} " + " ".join(f"{f'{d:g} m RMSE / median':>22}" for d in cfg.distances))
    for k, v in out.items():
        cells = [f"{np.sqrt(np.nanmean((np.array(x) - d) ** 2)):10.3f} / {np.nanmedian(np.abs(np.array(x) - d)):9.3f}" for d, x in v.items()]
        print(f"{k:>15} " + " ".join(f"{c:>22}" for c in cells))


if __name__ == "__main__":
    main()
