//! Linear Bellman combination of pre-computed policies (SPEC 7; da Silva et al. 2009,
//! Todorov 2009).

pub mod blend;
