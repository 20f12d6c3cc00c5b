"""The simulated assist study (all subjects SIMULATED): the paper's experiment on model wearers.

Modules
    config           `StudyConfig`, the estimator variants, the sweep parameters
    protocol         what a subject goes through (NR, NA, familiarisation, A, A5, goal given)
    estimation       the goal-estimator variants and their checks
    pipeline         the tasks of one subject and `run_study`
    engine           a local process pool or a Dask cluster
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

from .._lazy import lazy_names

#: Where each name lives. They load on first use (PEP 562), so that the commands' parser and
#: ``import goalassist.study.config`` do not load the study's pipeline (and scikit-learn).
_HOMES = {
    "config": ("ALL_CONDITIONS", "BANKS", "CONDITION_LABELS", "CONDITIONS", "ESTIMATORS", "KNOWN_GOAL", "StudyConfig"),
    "pipeline": ("blend_labels", "middle_distance", "run_studies", "run_study"),
    "protocol": ("subject_seeds",),
    "report": ("write_report",),
    "results": ("TRAJECTORY_COLUMNS", "BankResult", "ConditionTrials", "Estimation", "ReleaseError", "StudyResult", "SubjectResult", "VariantFit"),
}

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

__getattr__, __dir__ = lazy_names(__name__, _HOMES, __all__)
