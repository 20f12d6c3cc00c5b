"""Policy bank files: exact round trip; corrupt, truncated and unknown-version files refused."""

import json

import numpy as np
import pytest

import goalassist as ga
from goalassist._core import bank_metadata


@pytest.fixture(scope="module")
def bank():
    s = ga.Subject(body_mass=65.0, height=1.62)
    return ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 2.0, 3.0)], temperature=123.0)


def test_round_trip_is_exact(bank, tmp_path):
    path = tmp_path / "bank.gab"
    ga.save_policies(path, bank)
    loaded = ga.load_policies(path)
    assert loaded == bank and loaded.temperature == 123.0 and loaded.n_policies == 3
    x = ga.ThrowTask().start_state() + 0.01
    for k in (0, 150, 399):
        np.testing.assert_array_equal(loaded.control(x, k, [0.2, 0.3, 0.5]), bank.control(x, k, [0.2, 0.3, 0.5]))
    for a, b in zip(loaded.policies, bank.policies):
        assert a.task == b.task and a.subject == b.subject and a.weights == b.weights
        np.testing.assert_array_equal(a.solution.u, b.solution.u)
        np.testing.assert_array_equal(a.solution.K, b.solution.K)
        assert a.solution.cost == b.solution.cost and a.solution.status == b.solution.status
    # Saving what was loaded gives the same bytes.
    ga.save_policies(tmp_path / "again.gab", loaded)
    assert (tmp_path / "again.gab").read_bytes() == path.read_bytes()


def test_lists_of_solutions_round_trip(tmp_path):
    lin = ga.LinearModel([[1.0, 0.01], [0.0, 1.0]], [[0.0], [0.01]])
    sols = [ga.solve(lin, [0.0, 0.0], ga.Cost(R=1.0, Qf=10.0, x_target=[g, 0.0]), 50, 0.01) for g in (-1.0, 1.0)]
    path = tmp_path / "lq.gab"
    ga.save_policies(path, ga.BlendedPolicy(sols, model=lin, temperature=0.5))
    loaded = ga.load_policies(path)
    assert loaded.model == lin and isinstance(loaded.policies[0], ga.Solution)
    np.testing.assert_array_equal(loaded.control([0.3, 0.0], 0, [0.5, 0.5]), ga.BlendedPolicy(sols, model=lin, temperature=0.5).control([0.3, 0.0], 0, [0.5, 0.5]))


def test_truncated_corrupt_and_wrong_version_files_are_refused(bank, tmp_path):
    path = tmp_path / "bank.gab"
    ga.save_policies(path, bank)
    data = path.read_bytes()
    cases = [
        ("truncated", data[: len(data) // 2]),
        ("truncated", data[:-1]),
        ("truncated", data[:10]),
        ("checksum", data[:5000] + bytes([data[5000] ^ 0x01]) + data[5001:]),
        ("checksum", data[:-1] + bytes([data[-1] ^ 0x80])),
        ("version", data[:16] + (99).to_bytes(4, "little") + data[20:]),
        ("magic", b"XX" + data[2:]),
    ]
    for what, bad in cases:
        p = tmp_path / f"{what}.gab"
        p.write_bytes(bad)
        with pytest.raises(ga.PolicyFileError, match=what):
            ga.load_policies(p)
    assert issubclass(ga.PolicyFileError, ValueError)
    with pytest.raises(ga.PolicyFileError):
        bank_metadata(b"")


def test_metadata_describes_the_plant_and_each_policy(bank, tmp_path):
    path = tmp_path / "bank.gab"
    ga.save_policies(path, bank)
    meta = json.loads(bank_metadata(path.read_bytes()))
    assert meta["format"] == "goalassist-policy-bank" and meta["model"]["kind"] == "ArmPam"
    assert [p["task"]["distance"] for p in meta["policies"]] == [1.0, 2.0, 3.0]
    assert meta["policies"][0]["subject"]["body_mass"] == 65.0
