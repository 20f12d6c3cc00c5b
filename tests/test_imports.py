"""``import goalassist`` costs the Rust core and numpy: plotting, signal processing, estimation,
live streams and the study load when one of their names is first used."""

import subprocess
import sys

import pytest

import goalassist as ga

HEAVY = ("matplotlib", "scipy", "sklearn", "pandas", "statsmodels", "pylsl", "h5py", "goalassist.study", "goalassist.wearer", "goalassist.realtime", "goalassist.animation")


def _loaded_after(code: str) -> set:
    out = subprocess.run([sys.executable, "-c", f"import sys\n{code}\nprint('\\n'.join(sys.modules))"], capture_output=True, text=True, check=True).stdout
    return set(out.split())


def test_import_goalassist_loads_no_plotting_study_or_estimation_code():
    loaded = _loaded_after("import goalassist")
    assert not {m for m in loaded for h in HEAVY if m == h or m.startswith(h + ".")}


def test_a_name_loads_its_home_on_first_use():
    loaded = _loaded_after("import goalassist\ngoalassist.GoalEstimator")
    assert "sklearn" in loaded and "goalassist.estimator" in loaded and "goalassist.study" not in loaded


@pytest.mark.parametrize("name", sorted(ga.__all__))
def test_every_public_name_resolves_to_its_home(name):
    value = getattr(ga, name)
    assert getattr(value, "__name__", name) == name or name in {"OutOfRangeWarning"}
    assert name in dir(ga)


def test_unknown_names_and_submodules():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        ga.no_such_name  # noqa: B018
    from goalassist.study import run_study

    assert ga.study.run_study is run_study  # applications load as submodules, by their own names


def test_the_command_line_parser_loads_no_heavy_code():
    # every command's options are registered (``--version``, ``--help`` and argparse errors
    # answer at once), yet no pipeline, filter, estimator, plotting or LSL code is loaded
    loaded = _loaded_after("from goalassist.cli import build_parser\nbuild_parser()")
    heavy = ("matplotlib", "scipy", "sklearn", "pylsl", "h5py", "goalassist.study.pipeline", "goalassist.realtime.loop", "goalassist.wearer.subject", "goalassist.emg")
    assert not {m for m in loaded for h in heavy if m == h or m.startswith(h + ".")}
    assert {"goalassist.study.commands", "goalassist.realtime.commands", "goalassist.wearer.commands", "goalassist.commands"} <= loaded
