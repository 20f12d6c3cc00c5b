"""Shared seeded fixtures."""

import numpy as np
import pytest

import goalassist as ga


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def default_subject():
    return ga.Subject()


#: A tiny simulated study shared by the study, report, figure and CLI tests (one run per session).
TINY_STUDY = dict(n_subjects=2, throws=3, seed=0, blend_goals=(2.0,), latencies_ms=(0.0, 20.0, 40.0, 60.0, 80.0, 100.0))


@pytest.fixture(scope="session")
def tiny_study():
    from goalassist.study import StudyConfig, run_study

    return run_study(StudyConfig(**TINY_STUDY, jobs=2), progress=False)


#: Session and module fixtures that take seconds to minutes to build: under pytest-xdist
#: (``--dist loadgroup``, scripts/test.sh) every test that uses one runs in the same worker,
#: so each is built once per run rather than once per worker.
EXPENSIVE = ("tiny_study", "modes_study")
#: Modules whose tests run one after another in one worker: the live-loop sessions (two
#: real-time processes each, and one bank and estimator per module), which two at a time
#: would only slow each other down.
ONE_WORKER = ("test_lsl_session",)


def pytest_collection_modifyitems(config, items):
    for item in items:
        shared = [name for name in EXPENSIVE if name in getattr(item, "fixturenames", ())]
        module = item.module.__name__.rpartition(".")[2] if getattr(item, "module", None) else ""
        if shared:
            item.add_marker(pytest.mark.xdist_group(shared[0]))
        elif module in ONE_WORKER:
            item.add_marker(pytest.mark.xdist_group(module))
