"""The simulated assist study (all subjects SIMULATED): the paper's experiment on model wearers.

Modules
    config           `StudyConfig`, the estimator variants, the sweep parameters
    protocol         what a subject goes through (NR, NA, familiarisation, A, A5, goal given)
    estimation       the goal-estimator variants and their checks
    pipeline         the tasks of one subject and `run_study`
    engine           joblib locally or a Dask cluster
    results          `StudyResult` (``results.json``, `StudyResult.load`)
    stats            intervals, tests, effect sizes, mixed models
    analysis         the statistics of a result
    report           ``report.md`` from saved results; `write_report`
    report_sections  the sections of ``report.md``, its verdict and conclusions
    markdown         how the report writes numbers and tables
    figures          the figures, from saved results only
    sweep            sensitivity analyses over wearer and controller parameters
    harness          the falsification checks of the simulation (``goalassist check-harness``)
"""

from .config import ALL_CONDITIONS, BANKS, CONDITION_LABELS, CONDITIONS, ESTIMATORS, KNOWN_GOAL, StudyConfig
from .pipeline import blend_labels, middle_distance, run_studies, run_study
from .protocol import subject_seeds
from .results import TRAJECTORY_COLUMNS, BankResult, ConditionTrials, Estimation, ReleaseError, StudyResult, SubjectResult, VariantFit


def write_report(*args, **kwargs):
    """See `goalassist.study.report.write_report`."""
    from .report import write_report as _write

    return _write(*args, **kwargs)


__all__ = [
    "ALL_CONDITIONS",
    "BANKS",
    "BankResult",
    "CONDITIONS",
    "CONDITION_LABELS",
    "ConditionTrials",
    "ESTIMATORS",
    "Estimation",
    "KNOWN_GOAL",
    "ReleaseError",
    "StudyConfig",
    "StudyResult",
    "SubjectResult",
    "TRAJECTORY_COLUMNS",
    "VariantFit",
    "blend_labels",
    "middle_distance",
    "run_studies",
    "run_study",
    "subject_seeds",
    "write_report",
]
