"""Policy bank files: the Rust core's versioned, checksummed format (``lbc::bank_io``) with
this package's description of every policy (task, subject, weights, plant) as JSON metadata.

A bank saved and loaded blends bit-identically; a corrupt, truncated or unknown-version file
raises ``PolicyFileError`` (a ``ValueError``). Stored per policy: `x, u, K, v, vx, vxx` (with
`vxx` PSD-projected, as the blend uses it) and the solve's status, cost and iterations; the
final feedforward `k` (about 0 at convergence) is not stored and loads as zeros.
"""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from ._validation import atomic_path
from ._core import ArmPam, BankFile, BlendedPolicy, LinearModel, PamParams, PolicyFileError, TwoLinkArm
from .planning import Policy, Solution, ThrowWeights
from .subject import ExoskeletonLinks, Subject
from .throw import ThrowTask

FORMAT = "goalassist-policy-bank"
META_VERSION = 1

_PAM_FIELDS = (
    "alpha0", "k", "l0", "r0", "rp", "q0", "eps0", "eps_max", "p_max", "tc_rise", "tc_fall", "kappa", "slack_width",
    "force_gain", "passive_stiffness", "passive_contraction", "passive_width", "braid_friction", "joint_coulomb", "joint_viscous", "friction_velocity",
)
_ARM_FIELDS = ("masses", "lengths", "coms", "inertias", "gravity", "damping")


def _model_spec(model) -> dict:
    if isinstance(model, ArmPam):
        return {"kind": "ArmPam", "arm": _model_spec(model.arm), "pams": [{f: getattr(p, f) for f in _PAM_FIELDS} for p in model.pams]}
    if isinstance(model, TwoLinkArm):
        return {"kind": "TwoLinkArm", **{f: getattr(model, f) for f in _ARM_FIELDS}}
    if isinstance(model, LinearModel):
        return {"kind": "LinearModel", "A": model.A.tolist(), "B": model.B.tolist()}
    raise ValueError(f"cannot describe a model of type {type(model).__name__}")


def _model_from(spec: dict):
    kind = spec["kind"]
    if kind == "ArmPam":
        return ArmPam(_model_from(spec["arm"]), tuple(PamParams(**p) for p in spec["pams"]))
    if kind == "TwoLinkArm":
        return TwoLinkArm(**{f: spec[f] for f in _ARM_FIELDS})
    if kind == "LinearModel":
        return LinearModel(np.array(spec["A"]), np.array(spec["B"]))
    raise PolicyFileError(f"unknown model kind {kind!r} in the bank metadata")


def _subject_spec(subject: Subject) -> dict:
    d = dataclasses.asdict(subject)
    return d


def _subject_from(d: dict) -> Subject:
    d = dict(d)
    exo = d.pop("exoskeleton")
    return Subject(exoskeleton=None if exo is None else ExoskeletonLinks(**exo), **{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def _item_spec(item) -> dict:
    sol = item.solution if isinstance(item, Policy) else item
    spec = {"status": sol.status, "cost": sol.cost, "iterations": sol.iterations}
    if isinstance(item, Policy):
        spec.update(task=dataclasses.asdict(item.task), subject=_subject_spec(item.subject), weights=dataclasses.asdict(item.weights))
    return spec


def save_policies(path, blend_or_policies) -> None:
    """Write a bank (a ``BlendedPolicy``, or a list of policies at the default temperature)."""
    blend = blend_or_policies if isinstance(blend_or_policies, BlendedPolicy) else BlendedPolicy(list(blend_or_policies))
    meta = {
        "format": FORMAT,
        "meta_version": META_VERSION,
        "model": _model_spec(blend.model),
        "policies": [_item_spec(p) for p in blend.policies],
    }
    data = blend.to_bytes(json.dumps(meta))
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(data)


def _item_from(spec: dict, arrays: dict, model):
    n = arrays["u"].shape[0]
    sol = Solution(
        x=arrays["x"],
        u=arrays["u"],
        k=np.zeros_like(arrays["u"]),
        K=arrays["K"],
        v=arrays["v"],
        vx=arrays["vx"],
        vxx=arrays["vxx"],
        cost=float(spec["cost"]),
        iterations=int(spec["iterations"]),
        status=str(spec["status"]),
        dt=float(arrays["dt"]),
        trace={},
    )
    assert sol.horizon == n
    if "task" not in spec:
        return sol
    task = ThrowTask(**{k: tuple(v) if isinstance(v, list) else v for k, v in spec["task"].items()})
    weights = ThrowWeights(**{k: tuple(v) if isinstance(v, list) else v for k, v in spec["weights"].items()})
    return Policy(solution=sol, task=task, subject=_subject_from(spec["subject"]), model=model, weights=weights)


def load_policies(path) -> BlendedPolicy:
    """Read a bank written by ``save_policies``; its ``.policies`` are the Policy (or
    Solution) items, its temperature the saved one."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        return _load(data)
    except PolicyFileError:
        raise
    except Exception as e:  # crafted content: any failure to rebuild the bank is a file problem
        raise PolicyFileError(f"{os.fspath(path)}: the bank cannot be rebuilt from its metadata ({type(e).__name__}: {e})") from None


def _load(data: bytes) -> BlendedPolicy:
    file = BankFile(data)  # one pass: magic, version, sizes, checksum and contents
    try:
        meta = json.loads(file.metadata)
    except json.JSONDecodeError as e:
        raise PolicyFileError(f"the bank metadata is not valid JSON: {e}") from None
    if not isinstance(meta, dict):
        raise PolicyFileError(f"the bank metadata must be a JSON object, got {type(meta).__name__}")
    if meta.get("format") != FORMAT:
        raise PolicyFileError(f"not a goalassist policy bank (format {meta.get('format')!r})")
    if meta.get("meta_version") != META_VERSION:
        raise PolicyFileError(f"unsupported bank metadata version {meta.get('meta_version')!r} (this build reads {META_VERSION})")
    specs = meta.get("policies")
    if not isinstance(specs, list) or len(specs) != file.n_policies:
        raise PolicyFileError(f"the bank metadata describes {len(specs) if isinstance(specs, list) else 'no list of'} policies, the file holds {file.n_policies}")
    model = _model_from(meta["model"])
    items = [_item_from(spec, file.policy_arrays(i), model) for i, spec in enumerate(specs)]
    return file.bank(model, items)
