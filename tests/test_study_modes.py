"""The study's assist modes: ``--assist`` validation, one entry per mode in results.json and the
report, a default run without any, and a round trip with them."""

import json

import numpy as np
import pytest

from goalassist.study import StudyConfig, StudyResult, run_study, write_report
from goalassist.study.config import ASSIST_MODES, arm_parts, mode_condition

MODES = ("lbc-clock", "lbc-phase", "transparent", "emg-proportional", "lbc-clock/refined")
EXTRA = MODES[1:]


@pytest.fixture(scope="module")
def modes_study():
    cfg = StudyConfig(n_subjects=1, throws=2, seed=0, blend_goals=(2.0,), latencies_ms=(60.0, 80.0), assist=MODES, jobs=2)
    return run_study(cfg, progress=False)


def test_assist_is_validated_and_left_out_of_the_default_config():
    assert StudyConfig().assist == ("lbc-clock",) and "assist" not in StudyConfig().to_dict()
    cfg = StudyConfig(assist="lbc-phase")
    assert cfg.assist == ("lbc-phase",) and cfg.extra_modes() == ("lbc-phase",)
    assert StudyConfig.from_dict(cfg.to_dict(), jobs=cfg.jobs) == cfg
    assert StudyConfig(assist=MODES).extra_modes() == EXTRA
    for bad in ((), ("lbc-clock", "lbc-clock"), ("emg",), ("lbc-clock/bogus",), ("emg/paper",)):
        with pytest.raises(ValueError, match="^assist must be distinct modes among"):
            StudyConfig(assist=bad)
    assert [mode_condition(m) for m in ASSIST_MODES] == ["A", "A:lbc-phase", "A:transparent", "A:emg-proportional"]
    assert arm_parts("lbc-clock/refined") == ("lbc-clock", "refined") and arm_parts("lbc-phase") == ("lbc-phase", None)
    assert mode_condition("lbc-clock/refined") == "A:lbc-clock/refined"


def test_every_mode_is_its_own_condition_with_one_entry_in_results_and_report(modes_study, tmp_path):
    s = modes_study.subjects[0]
    assert set(s.modes) == set(EXTRA)
    for m in EXTRA:
        t = s.condition(mode_condition(m))
        assert t.condition == mode_condition(m) and t.scored.shape == (3, 2)
        assert np.all(t.peak_pressure <= 0.8) and np.all(t.peak_pressure >= 0)
    # The transparent robot carries its own links, not the throw: it differs from the blend.
    assert not np.array_equal(s.condition("A:transparent").peak_pressure, s.condition("A").peak_pressure)
    # The myoelectric robot follows the wearer's own drive: pressure on every throw, well above
    # what the vented robot of NA shows.
    assert np.all(s.condition("A:emg-proportional").peak_pressure.max(axis=-1) > s.condition("NA").peak_pressure.max() + 0.05)
    entries = modes_study.stats()["assist_modes"]
    assert [e["mode"] for e in entries] == list(MODES) and [e["reference"] for e in entries] == [True] + [False] * len(EXTRA)
    ref = modes_study.stats()["shoot_rate"]["A"]["pooled"]
    assert [entries[0]["shoot_rate"][f"{d:g}"]["pooled"] for d in (1.0, 2.0, 3.0)] == ref
    for e in entries:
        for d in ("1", "2", "3"):
            r = e["shoot_rate"][d]["pooled"]
            assert 0 <= r["low"] <= r["estimate"] <= r["high"] <= 1 and r["n"] == 2
            assert e["mvc_mean"][d] > 0
        assert np.isfinite(e["mvc_ratio_to_na"])
    paths = write_report(modes_study, tmp_path, banks=False, results=True)
    data = json.loads((tmp_path / "results.json").read_text())
    assert [e["mode"] for e in data["statistics"]["assist_modes"]] == list(MODES)
    assert data["config"]["assist"] == list(MODES) and set(data["subjects"][0]["modes"]) == set(EXTRA)
    report = (tmp_path / "report.md").read_text()
    assert "## Assist modes" in report
    table = report.split("## Assist modes")[1].split("##")[0]
    assert [row.split("|")[1].strip() for row in table.splitlines() if row.startswith("| ") and "---" not in row][1:] == list(MODES) + ["NA (no assist)"]
    back = StudyResult.load(tmp_path)
    assert back.to_json() == modes_study.to_json()
    assert paths


def test_a_default_run_has_no_mode_entries(modes_study):
    # The same subject as the default run keeps it: condition A only, no "modes" anywhere.
    import dataclasses

    default = dataclasses.replace(modes_study.config, assist=("lbc-clock",))
    subjects = tuple(dataclasses.replace(s, modes={}) for s in modes_study.subjects)
    data = json.loads(dataclasses.replace(modes_study, config=default, subjects=subjects, statistics=None).to_json())
    assert "assist_modes" not in data["statistics"] and "assist" not in data["config"]
    assert all("modes" not in s for s in data["subjects"])


def test_every_condition_keeps_the_robots_and_the_wearers_joint_work(modes_study):
    # NR carries no robot, so no robot work; the wearer always works.
    s = modes_study.subjects[0]
    assert np.all(s.nr.work[..., 0] == 0) and np.all(s.nr.work[..., 1] != 0)
    for c in ("NA", "A", *(mode_condition(m) for m in EXTRA)):
        w = s.condition(c).work
        assert w.shape == (3, 2, 2) and np.all(np.isfinite(w))


def test_joint_work_is_the_integral_of_torque_times_speed():
    from goalassist.study.pipeline import joint_work
    from goalassist.study.protocol import make_wearer
    from goalassist.trials import Trial

    n, rate = 501, 1000.0
    q = np.tile([0.3, 0.8], (n, 1))
    qd = np.tile([0.5, -0.25], (n, 1))
    p = np.tile([0.4, 0.2], (n, 1))
    t = Trial(time=np.arange(n) / rate, q=q, qd=qd, rate=rate, tau_human=np.tile([2.0, 1.0], (n, 1)), pressure=p)
    span = slice(1, n)  # 500 samples, 0.5 s
    assert joint_work(t, span) == pytest.approx([0.0, (2.0 * 0.5 - 1.0 * 0.25) * 0.5], rel=1e-12)
    plant = make_wearer(0, 0, StudyConfig(n_subjects=1, throws=2)).plant
    pams = plant.pams
    tau = [pams[j].torque(p[0, j], q[0, j])[0] + pams[j].friction(p[0, j], qd[0, j])[0] for j in (0, 1)]
    assert tau[0] > 0.1  # the PAM pulls at 0.4 MPa
    assert joint_work(t, span, plant)[0] == pytest.approx((tau[0] * 0.5 + tau[1] * -0.25) * 0.5, rel=1e-9)


def test_the_refined_arm_refines_and_the_report_shows_its_error_and_the_feature_sets(modes_study, tmp_path):
    s = modes_study.subjects[0]
    a, refined = s.condition("A"), s.condition("A:lbc-clock/refined")
    # The same throws' draws, the estimate made at the onset the same (the paper's fit), then refined.
    v = s.estimation.variants["refined"]
    assert v.refine_times_ms.size > 0 and v.refine_estimate.shape == (3, 2, v.refine_times_ms.size)
    assert np.isfinite(refined.goal_estimate).any() and not np.allclose(refined.goal_estimate, a.goal_estimate, equal_nan=True)
    st = modes_study.stats()
    err = st["refinement"]
    assert err["times_ms"][0] == 0.0 and err["times_ms"][1:] == list(v.refine_times_ms)
    paper = s.estimation.variants["paper"].test_estimate
    for j, d in enumerate((1.0, 2.0, 3.0)):
        e = err["distances"][f"{d:g}"]
        ok = np.isfinite(paper[j])
        assert e["rmse"][0] == pytest.approx(float(np.sqrt(np.mean((paper[j][ok] - d) ** 2))), rel=1e-12)
        assert e["median_abs"][0] == pytest.approx(float(np.median(np.abs(paper[j][ok] - d))), rel=1e-12)
        assert e["throws"][0] == ok.sum()
    sets = st["feature_sets"]
    assert list(sets) == ["paper", "windows", "slopes", "onset-time"]
    assert s.estimation.feature_sets["paper"]["n_train"] > 0 and np.isfinite(sets["paper"]["cv_rmse"]["median"])
    write_report(modes_study, tmp_path, banks=False, results=True)
    report = (tmp_path / "report.md").read_text()
    assert "## Goal estimate refined during the movement" in report and "## Features beyond the paper's" in report
    assert (tmp_path / "estimate_refinement.png").stat().st_size > 10_000
