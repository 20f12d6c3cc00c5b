"""The study report (moved to `goalassist.study.report` and `goalassist.study.report_sections`; this name is kept)."""

from .study.report import *  # noqa: F401,F403
from .study.report import __all__ as _report_all
from .study.report_sections import *  # noqa: F401,F403
from .study.report_sections import __all__ as _sections_all

__all__ = sorted([*_report_all, *_sections_all])
