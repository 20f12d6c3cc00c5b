//! Shared set-up for the criterion benches: the default subject's plant, built in Rust
//! with the same numbers as `goalassist.Subject()` (checked by `tests/test_defaults.py`).
