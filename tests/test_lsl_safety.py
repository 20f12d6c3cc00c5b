"""The live loop's last line of the safety chain, fed directly: `safe_command` is what
every command passes through before the outlet, so whatever reaches it must leave inside
0-0.8 MPa, and a value it cannot trust vents (0 MPa), never the limit."""

import math

import numpy as np
import pytest

from goalassist import PRESSURE_MAX as P_MAX
from goalassist.realtime.safety import P_MIN, safe_command


@pytest.mark.parametrize(
    "u, expected",
    [
        ((0.85, -0.05), (0.8, 0.0)),
        ((0.8000001, 1e300), (0.8, 0.8)),
        ((-1e300, 0.3), (0.0, 0.3)),
        ((0.8, 0.0), (0.8, 0.0)),
        ((math.nan, 0.5), (0.0, 0.5)),
        ((math.inf, -math.inf), (0.0, 0.0)),
    ],
)
def test_safe_command_clamps_and_vents(u, expected):
    out = safe_command(np.array(u))
    assert out.shape == (2,) and out.dtype == np.float64
    assert out.tolist() == list(expected)


def test_the_outlet_range_is_the_actuators():
    assert (P_MIN, P_MAX) == (0.0, 0.8)
    assert safe_command([0.9, 0.9]).tolist() == [0.8, 0.8]


def test_run_without_the_lsl_extra_says_what_to_install(monkeypatch):
    import importlib.util

    from goalassist.realtime import commands as cli

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "pylsl" else real(name, *a))
    with pytest.raises(SystemExit) as e:
        cli._run(None)  # before anything else, even the arguments, is looked at
    msg = str(e.value)
    assert msg == "goalassist run: error: the live loop needs the 'lsl' extra (pylsl missing): pip install \".[lsl]\" from a clone of goalassist"
    assert "\n" not in msg


def test_errors_name_the_flags_typed():
    from goalassist.cli import main

    with pytest.raises(SystemExit, match=r"--timeout-ms must be > 0, got -1"):
        main(["run", "--bank", "b.gab", "--estimator", "e.npz", "--timeout-ms", "-1"])
    from goalassist.realtime.commands import _flagged

    assert _flagged("latency_ms must be in [0, 2000] ms, got -5") == "--latency-ms must be in [0, 2000] ms, got -5"
    assert _flagged("window_ms and emg_lag_ms") == "--window-ms and --emg-lag-ms"
    with pytest.raises(SystemExit, match=r"either --trials FILE \.\.\. \(recordings\) or --simulated SEED"):
        main(["train", "--out", "x.npz"])
