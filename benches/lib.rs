//! Shared set-up for the criterion benches: the default subject's plant and throw problem
//! (the numbers `goalassist.Subject()` computes; `tests/test_defaults.py` checks them).

pub use ilqr::testing::{default_arm_pam, throw_problem, throw_warm_start, RELEASE_TARGETS};
