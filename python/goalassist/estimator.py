"""Motor-goal estimation: PLS regression from the onset features psi to the goal distance.

`GoalEstimator` is a scikit-learn regressor around ``PLSRegression`` (the paper projects
psi on one PLS direction and regresses the goal on it). Its fitted map is affine in the
raw features, ``y_hat = coef @ psi + intercept``, which `GoalEstimator.to_linear` exports
for the Rust controller to evaluate online.

Estimator files (``.npz``, version 1)
-------------------------------------
`GoalEstimator.save` writes a NumPy archive (read with ``allow_pickle=False``, never a
pickle): ``format`` = ``"goalassist.estimator"``, ``version`` = `ESTIMATOR_VERSION`,
``meta`` (JSON: the hyper-parameters, the scikit-learn version and a free ``context``
dict, e.g. the feature latency and window and the subject's ``emg_max``), the fitted PLS
arrays, and a probe: 13 feature vectors (zero and the 12 unit vectors) with the predictions
of the saved model. `GoalEstimator.load` rebuilds the PLS model and refuses the file
(`EstimatorFileError`) if it is truncated or corrupt (zip CRC), has another magic or
version, or if the rebuilt model does not reproduce the probe predictions to 1e-12, which
is what a scikit-learn whose PLS internals changed would do. The interval's CV residuals are
part of ``meta``; a file without them loads with an unbounded interval.

Intervals
---------
`GoalEstimator.predict_interval` gives ``y_hat +/- h``, a split-conformal interval built from
the estimator's own K-fold cross-validation: each training throw is predicted by the map
fitted without it, ``r_i = |y_i - y_hat_(-i)|``, and ``h`` is the ``ceil((n + 1) c)``-th
smallest of the ``n`` residuals for the nominal coverage ``c``. For throws exchangeable with
the training ones this covers the true goal with probability at least ``c`` (Vovk et al.
2005; Barber et al. 2021 for the cross-validated form, which can lose a little of it). With
too few residuals for that rank, ``h`` is infinite: the data cannot bound the error at ``c``.
A goal the estimator was not trained on (2 m for the paper's 1 m + 3 m training) is not
exchangeable with the training throws, so there the coverage is an empirical question, which
the study measures.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.cross_decomposition import PLSRegression
from sklearn.model_selection import KFold
from sklearn.utils.validation import check_is_fitted, validate_data

from ._validation import ArgumentTypeError, OutOfRangeWarning, atomic_path
ESTIMATOR_FORMAT = "goalassist.estimator"
ESTIMATOR_VERSION = 1
#: Fitted PLS attributes stored in an estimator file (the leading-underscore ones are the
#: centring and scaling ``predict``/``transform`` apply; the probe check guards them).
_PLS_ARRAYS = ("coef_", "intercept_", "x_weights_", "y_weights_", "x_loadings_", "y_loadings_", "x_rotations_", "y_rotations_", "_x_mean", "_x_std", "_y_mean", "_y_std")


class EstimatorFileError(ValueError):
    """An estimator file that cannot be used: truncated, corrupt, wrong magic or version, or
    a model that does not reproduce its saved predictions."""


class GoalEstimator(RegressorMixin, BaseEstimator):
    """PLS regression of the goal distance (m) on the onset features.

    Parameters
    ----------
    n_components : int
        PLS components (the paper uses 1). More than the data allow (``min(n_samples,
        n_features)``) is reduced to that bound at fit time, as ``n_components_``.
    scale : bool
        Scale each feature to unit variance before PLS (EMG in %MVC and angles in rad
        have different spreads).
    coverage : float
        Nominal coverage of `predict_interval`, in (0, 1).
    cv : int
        Folds (>= 2) of the cross-validation whose residuals size the interval; shuffled
        with a fixed seed, since training throws usually come sorted by goal.

    Attributes
    ----------
    pls_ : PLSRegression
        The fitted model.
    n_components_ : int
        Components actually fitted.
    n_features_in_ : int
        Number of features seen by `fit` (12 for psi).
    constant_features_ : ndarray of bool, shape (n_features,)
        Features that did not vary over the training samples (spread at round-off level,
        ``ptp <= 4 eps max|x|``). They carry no information about the goal and get a zero
        coefficient: scikit-learn's PLS already does so for exactly constant columns (their
        standard deviation is taken as 1, so the centred column is 0), and `fit` makes a
        column that differs only by round-off exactly constant first, so that scaling does not
        blow its round-off up to unit variance. A constant feature whose value changes later
        (a dead electrode that comes back) is therefore ignored, never extrapolated.
    goal_range_ : (float, float)
        The calibrated range (m): the smallest and largest goal estimate on the training
        features. `predict` warns (`OutOfRangeWarning`) when an estimate falls outside it,
        since the linear map then extrapolates beyond every throw it was trained on.
    cv_residuals_ : ndarray, shape (n_samples,)
        ``|y_i - y_hat_(-i)|`` of each training sample, predicted by the map fitted on the
        other folds; NaN where that fold's training set had a single goal.
    interval_halfwidth_ : float
        ``h`` of `predict_interval` (m); ``inf`` when the finite residuals are too few for
        the nominal coverage.
    """

    def __init__(self, n_components=1, scale=True, coverage=0.9, cv=5):
        self.n_components = n_components
        self.scale = scale
        self.coverage = coverage
        self.cv = cv

    def fit(self, X, y):
        """Fit the PLS map.

        Parameters
        ----------
        X : array_like, shape (n_samples, n_features)
            Features psi.
        y : array_like, shape (n_samples,)
            Goal distances (m).

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If no feature varies over the samples (every column constant: the same trial
            repeated, or features from a recording without EMG and movement), or if every
            goal is the same (a goal map needs throws to at least two goals). Constant
            columns among varying ones are fine (see ``constant_features_``).
        """
        X, y = validate_data(self, _real(X, "X"), y if y is None else _real(y, "y"), y_numeric=True, ensure_min_samples=2)
        n = self.n_components
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n_components must be an integer >= 1, got {n!r}")
        if isinstance(self.coverage, bool) or not isinstance(self.coverage, (int, float, np.floating)) or not 0.0 < self.coverage < 1.0:
            raise ValueError(f"coverage must be a number in (0, 1), got {self.coverage!r}")
        if isinstance(self.cv, bool) or not isinstance(self.cv, (int, np.integer)) or self.cv < 2:
            raise ValueError(f"cv must be an integer >= 2, got {self.cv!r}")
        self._fit_map(X, y)
        self.cv_residuals_ = self._cv_residuals(X, y)
        self.interval_halfwidth_ = conformal_halfwidth(self.cv_residuals_, self.coverage)
        return self

    def _fit_map(self, X, y):
        """The PLS map alone (no interval): what `fit` and each of its CV folds fit."""
        X, self.constant_features_ = _drop_constant(X, y)
        self.n_components_ = int(min(self.n_components, X.shape[0], X.shape[1]))
        self.pls_ = PLSRegression(n_components=self.n_components_, scale=self.scale).fit(X, y)
        # The centred constant columns are 0 up to the round-off of their mean: make their
        # weights exactly 0, so predict and transform ignore those features whatever they hold.
        for name in ("coef_", "x_weights_", "x_rotations_", "x_loadings_"):
            a = getattr(self.pls_, name)
            if name == "coef_":
                a[:, self.constant_features_] = 0.0
            else:
                a[self.constant_features_, :] = 0.0
        fitted = np.ravel(self.pls_.predict(X))
        self.goal_range_ = (float(fitted.min()), float(fitted.max()))
        return self

    def _cv_residuals(self, X, y) -> np.ndarray:
        y = np.ravel(np.asarray(y, dtype=np.float64))
        r = np.full(len(y), np.nan)
        n_splits = min(int(self.cv), len(y))
        if n_splits < 2:
            return r
        for train, test in KFold(n_splits, shuffle=True, random_state=0).split(X):
            fold = GoalEstimator(n_components=self.n_components, scale=self.scale)
            try:
                fold._fit_map(X[train], y[train])
            except ValueError:  # one goal (or no varying feature) left in this fold's training set
                continue
            r[test] = np.abs(y[test] - np.ravel(fold.pls_.predict(X[test])))
        return r

    def predict_interval(self, X):
        """The goal estimate and its interval at the nominal `coverage`.

        Parameters
        ----------
        X : array_like, shape (n_samples, n_features)

        Returns
        -------
        y, lo, hi : ndarray, shape (n_samples,)
            ``lo = y - h``, ``hi = y + h`` with ``h = interval_halfwidth_`` (m).
        """
        y = self.predict(X)
        h = self.interval_halfwidth_
        return y, y - h, y + h

    def predict(self, X):
        """Estimated goal (m).

        Parameters
        ----------
        X : array_like, shape (n_samples, n_features)

        Returns
        -------
        ndarray, shape (n_samples,)
        """
        check_is_fitted(self)
        X = validate_data(self, _real(X, "X"), reset=False)
        y = np.ravel(self.pls_.predict(X))
        lo, hi = self.goal_range_
        outside = (y < lo) | (y > hi)
        if np.any(outside):
            # One text per fitted estimator, so Python's default filter shows it once
            # rather than once per call of a loop over trials.
            warnings.warn(
                f"X gives goal estimates outside the calibrated range [{lo:.2f}, {hi:.2f}] m of the training features; "
                "they are extrapolated",
                OutOfRangeWarning,
                stacklevel=2,
            )
        return y

    def project(self, X):
        """The PLS scores ``mu`` (the paper's low-dimensional feature, Fig. of PLS vs goal).

        Returns
        -------
        ndarray, shape (n_samples, n_scores)
            One column per fitted component (``n_components_``).
        """
        check_is_fitted(self)
        X = validate_data(self, _real(X, "X"), reset=False)
        return self.pls_.transform(X)

    def to_linear(self) -> tuple[np.ndarray, float]:
        """The fitted map as ``(coef, intercept)`` on the raw features.

        ``coef @ psi + intercept == predict(psi)``. ``PLSRegression.coef_`` is already
        divided by the feature scale but ``predict`` also subtracts the (private) feature
        mean; evaluating ``predict`` at psi = 0 folds that centring into the intercept
        using public behaviour only.

        Returns
        -------
        coef : ndarray, shape (n_features,)
        intercept : float
            m.
        """
        check_is_fitted(self)
        coef = np.ascontiguousarray(np.asarray(self.pls_.coef_, dtype=np.float64).reshape(-1, self.n_features_in_)[0])
        intercept = float(np.ravel(self.pls_.predict(np.zeros((1, self.n_features_in_))))[0])
        return coef, intercept

    def save(self, path, **context) -> None:
        """Write the fitted estimator to `path` (``.npz``, see the module docstring).

        Parameters
        ----------
        path : str or os.PathLike
        **context
            JSON-serialisable facts stored with the model and returned by `load` as
            ``context_`` (e.g. ``latency_ms``, ``window_ms``, ``emg_max`` as a list).
        """
        import json

        check_is_fitted(self)
        try:
            meta = json.dumps(
                {
                    "n_components": int(self.n_components),
                    "scale": bool(self.scale),
                    "n_components_": self.n_components_,
                    "n_features_in_": int(self.n_features_in_),
                    "goal_range_": list(self.goal_range_),
                    "coverage": float(self.coverage),
                    "cv": int(self.cv),
                    "cv_residuals_": [None if not np.isfinite(r) else float(r) for r in getattr(self, "cv_residuals_", [])],
                    "constant_features_": [bool(c) for c in getattr(self, "constant_features_", np.zeros(self.n_features_in_, bool))],
                    "sklearn": _sklearn_version(),
                    "context": context,
                }
            )
        except TypeError as e:
            raise ValueError(f"context must be JSON-serialisable: {e}") from None
        probe = _probe(self.n_features_in_)
        with warnings.catch_warnings():  # the probe is not data: no range warning for it
            warnings.simplefilter("ignore", OutOfRangeWarning)
            probe_prediction = self.predict(probe)
        arrays = {f"pls.{name}": np.asarray(getattr(self.pls_, name), dtype=np.float64) for name in _PLS_ARRAYS}
        with atomic_path(path, ".npz") as tmp:
            np.savez_compressed(
                tmp,
                format=np.array(ESTIMATOR_FORMAT),
                version=np.array(ESTIMATOR_VERSION, dtype=np.int64),
                meta=np.array(meta),
                probe=probe,
                probe_prediction=probe_prediction,
                **arrays,
            )

    @classmethod
    def load(cls, path) -> "GoalEstimator":
        """Read an estimator written by `save`; its ``context_`` is the saved context.

        Raises
        ------
        EstimatorFileError
            Truncated or corrupt file, wrong magic or version, missing entries, or a rebuilt
            model that does not reproduce the saved probe predictions.
        FileNotFoundError
        """
        import json
        import os
        import zipfile
        import zlib

        where = os.fspath(path)
        if not os.path.exists(where):
            raise FileNotFoundError(where)
        try:
            with np.load(where, allow_pickle=False) as z:
                names = set(z.files)
                if "format" not in names or str(z["format"]) != ESTIMATOR_FORMAT:
                    raise EstimatorFileError(f"{where}: not a goalassist estimator file")
                version = int(z["version"])
                if version != ESTIMATOR_VERSION:
                    raise EstimatorFileError(f"{where}: estimator file version {version}; this build reads version {ESTIMATOR_VERSION}")
                meta = json.loads(str(z["meta"]))
                arrays = {name: np.array(z[f"pls.{name}"]) for name in _PLS_ARRAYS}
                probe, expected = np.array(z["probe"]), np.array(z["probe_prediction"])
        except EstimatorFileError:
            raise
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, KeyError) as e:
            raise EstimatorFileError(f"{where}: truncated or corrupt estimator file ({type(e).__name__}: {e})") from None
        est = cls(n_components=meta["n_components"], scale=meta["scale"], coverage=meta.get("coverage", 0.9), cv=meta.get("cv", 5))
        est.cv_residuals_ = np.array([np.nan if r is None else r for r in meta.get("cv_residuals_", [])], dtype=np.float64)
        est.interval_halfwidth_ = conformal_halfwidth(est.cv_residuals_, est.coverage)
        pls = PLSRegression(n_components=meta["n_components_"], scale=meta["scale"])
        for name, value in arrays.items():
            setattr(pls, name, value)
        pls.n_features_in_ = meta["n_features_in_"]
        pls._predict_1d = True
        pls._n_features_out = meta["n_components_"]
        est.pls_, est.n_components_, est.n_features_in_ = pls, meta["n_components_"], meta["n_features_in_"]
        est.context_ = dict(meta.get("context", {}))
        est.constant_features_ = np.array(meta.get("constant_features_", [False] * int(meta["n_features_in_"])), dtype=bool)
        try:
            est.goal_range_ = tuple(float(x) for x in meta["goal_range_"])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", OutOfRangeWarning)
                got = est.predict(probe)
        except Exception as e:  # a scikit-learn whose PLS no longer accepts these attributes
            raise EstimatorFileError(f"{where}: the saved PLS model cannot be rebuilt here ({type(e).__name__}: {e})") from None
        if got.shape != expected.shape or not np.allclose(got, expected, rtol=0, atol=1e-12 * max(1.0, float(np.max(np.abs(expected))))):
            raise EstimatorFileError(
                f"{where}: the rebuilt model does not reproduce its saved predictions (saved with scikit-learn "
                f"{meta.get('sklearn')}, this is {_sklearn_version()}); refit it from the training trials"
            )
        return est


def conformal_halfwidth(residuals, coverage: float) -> float:
    """The split-conformal half-width: the ``ceil((n + 1) coverage)``-th smallest of the
    ``n`` finite absolute residuals, ``inf`` if that rank exceeds ``n``."""
    r = np.sort(np.asarray(residuals, dtype=np.float64))
    r = r[np.isfinite(r)]
    k = int(np.ceil((r.size + 1) * coverage - 1e-9))  # the tolerance: (9 + 1) * 0.9 is 9, not 9.000000000000002
    return float(r[k - 1]) if 1 <= k <= r.size else float("inf")


def _real(value, name: str):
    """`value` unchanged if it is numeric array data, else `ArgumentTypeError` naming it.

    scikit-learn's own messages ("float() argument must be a string or a real number",
    "Complex data not supported") are kept inside ours: its estimator checks look for them.
    """
    if sp.issparse(value):
        return value  # scikit-learn says that sparse input is not supported
    if isinstance(value, (str, bytes)) or value is None or isinstance(value, dict):
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got {type(value).__name__}")
    try:
        a = np.asarray(value)
    except ValueError as e:  # a ragged nested sequence
        raise ValueError(f"{name} must be a rectangular array of real numbers ({e})") from None
    if a.dtype.kind == "c":
        raise ArgumentTypeError(f"{name} must be real: Complex data not supported")
    if a.dtype.kind in "USV":
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got dtype {a.dtype}")
    if a.dtype.kind == "O":
        if any(x is None for x in a.ravel().tolist()):  # numpy would make None a NaN
            raise ArgumentTypeError(f"{name} must be an array of real numbers, got None inside")
        try:
            a.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ArgumentTypeError(f"{name} must be an array of real numbers ({e})") from None
    return value


def _drop_constant(X: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`X` with its round-off-constant columns made exactly constant, and their mask.

    A column is constant when its spread is at most 4 ulp of its magnitude. PLS centres
    each column, so an exactly constant one becomes 0 and gets a zero weight; with nothing
    but such columns (or one goal only) there is no direction to fit, which is an error
    here rather than NaNs inside the PLS power iteration.
    """
    eps = 4.0 * np.finfo(np.float64).eps
    constant = np.ptp(X, axis=0) <= eps * np.max(np.abs(X), axis=0)
    n, m = X.shape
    if constant.all():
        raise ValueError(
            f"X has no variance: all {m} features are constant over the {n} training samples "
            "(the same trial repeated, or features without EMG and movement); the goal map needs features that vary"
        )
    yy = np.asarray(y, dtype=np.float64).reshape(n, -1)
    if np.all(np.ptp(yy, axis=0) <= eps * np.max(np.abs(yy), axis=0)):
        raise ValueError(f"y is constant (every training goal is {yy[0, 0]:g} m): the goal map needs throws to at least two different goals")
    if constant.any():
        X = X.copy()
        X[:, constant] = X[0, constant]
    return X, constant


def _probe(n: int) -> np.ndarray:
    return np.vstack([np.zeros(n), np.eye(n)])


def _sklearn_version() -> str:
    import sklearn

    return sklearn.__version__
