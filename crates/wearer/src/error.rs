//! Errors for a bad throw set-up; each names the argument. A tick cannot fail.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("{name}: {reason}")]
    Invalid { name: &'static str, reason: String },
    #[error("{name} must be finite")]
    NonFinite { name: &'static str },
    #[error("{name} must have {expected} rows, got {found}")]
    Rows { name: &'static str, expected: usize, found: usize },
    #[error("the throw is over (done): call finish()")]
    Over,
}

pub(crate) fn invalid<T>(name: &'static str, reason: impl Into<String>) -> Result<T, Error> {
    Err(Error::Invalid { name, reason: reason.into() })
}
