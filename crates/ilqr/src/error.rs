//! Errors for bad input; how a solve ended is a [`crate::Status`], not an error.

/// Invalid arguments or settings. Every variant names the argument at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("{name} must be finite")]
    NonFinite { name: &'static str },
    #[error("{name} must be > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name} must be >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
    #[error("{name}: {reason}")]
    Invalid { name: &'static str, reason: String },
    #[error("{name} must have length {expected}, got {found}")]
    Length { name: &'static str, expected: usize, found: usize },
}
