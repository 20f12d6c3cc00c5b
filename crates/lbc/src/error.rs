//! Errors for bad policies, banks and controller settings; each names the argument.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("{name}: {reason}")]
    Invalid { name: &'static str, reason: String },
    /// A mode's name, or a setting given to a mode that does not take it (see `ModeName`).
    #[error("{0}")]
    Mode(String),
    #[error("{name} must be finite")]
    NonFinite { name: &'static str },
    /// A bank built from items that carry no model, and no model given.
    #[error("model is required when the policies are Solutions (Policy items carry their model)")]
    MissingModel,
    /// Item `index` of a bank was planned for another model than the bank's.
    #[error("policies[{index}] was planned for a different model than the bank's")]
    ModelMismatch { index: usize },
}

pub(crate) fn invalid<T>(name: &'static str, reason: impl Into<String>) -> Result<T, Error> {
    Err(Error::Invalid { name, reason: reason.into() })
}
