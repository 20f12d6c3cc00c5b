//! Errors for bad policies, banks and controller settings; each names the argument.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("{name}: {reason}")]
    Invalid { name: &'static str, reason: String },
    #[error("{name} must be finite")]
    NonFinite { name: &'static str },
}

pub(crate) fn invalid<T>(name: &'static str, reason: impl Into<String>) -> Result<T, Error> {
    Err(Error::Invalid { name, reason: reason.into() })
}
