//! Why a tune cannot start.

use crate::scenario::ScenarioError;

/// Why a tune cannot start (or a tell was refused). Each names the path at fault, if any.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TuneError {
    /// No scenario field has this path.
    #[error("{0}: unknown field")]
    UnknownPath(String),
    /// The path names something other than a number.
    #[error("{0}: not a number (an object, a list, a name or a flag)")]
    NotNumeric(String),
    /// A number with no entry in the ranges table (such as `version`).
    #[error("{0}: no valid range is known for this field, so it cannot be tuned")]
    NotTunable(String),
    /// A known field this scenario does not have (another variant: `gains.cmac.switching.phi`
    /// with sgn switching, `time_law.feed` with the paper's time law).
    #[error("{0}: this scenario has no such field (it belongs to another variant)")]
    NotInScenario(String),
    /// The same path given twice.
    #[error("{0}: given twice")]
    DuplicatePath(String),
    /// min = max.
    #[error("{path}: empty range (min = max = {value})")]
    EmptyRange {
        /// The field.
        path: String,
        /// Both bounds.
        value: f64,
    },
    /// min > max.
    #[error("{path}: inverted range (min {min} > max {max})")]
    InvertedRange {
        /// The field.
        path: String,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A log scale needs min > 0.
    #[error("{path}: a log scale needs min > 0, and the range starts at {min}")]
    LogTouchesZero {
        /// The field.
        path: String,
        /// Lower bound.
        min: f64,
    },
    /// Another problem with a field's bounds or value.
    #[error("{path}: {message}")]
    Field {
        /// The field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// No free field.
    #[error("no free field to tune")]
    NoFreeParams,
    /// A budget of zero evaluations.
    #[error("budget: must be at least 1 evaluation")]
    ZeroBudget,
    /// A bad setting of the tune itself (σ₀, population, weights, stop rule, window).
    #[error("{field}: {message}")]
    Setting {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The base scenario is invalid.
    #[error("base scenario: {0}")]
    InvalidBase(ScenarioError),
    /// `tell` with no candidates asked.
    #[error("tell: no candidates were asked")]
    NothingAsked,
    /// `tell` got a different number of values than `ask` gave candidates.
    #[error("tell: {got} values for {expected} candidates")]
    TellMismatch {
        /// Candidates asked.
        expected: usize,
        /// Values told.
        got: usize,
    },
}
