//! Errors of the SQP solver.

/// Why the solver refused to start. Runtime trouble (no progress, non-finite values
/// during the iteration) is reported through [`super::SolveStatus`] instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SqpError {
    /// The problem declares no variables.
    #[error("the problem has 0 variables; an NLP needs at least one variable (fix num_vars)")]
    NoVariables,
    /// A vector passed to the solver has the wrong length.
    #[error("`{what}` has length {got} but the problem needs {expected}; pass one value per {per}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
        /// Unit of the length ("variable", "equality constraint", ...).
        per: &'static str,
    },
    /// The starting point has a NaN or infinite entry.
    #[error("starting point x0[{index}] = {value:?} is not finite; start from a finite point")]
    NonFiniteStart {
        /// Index of the first bad entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A warm-start multiplier has a NaN or infinite entry.
    #[error(
        "warm-start multiplier `{what}`[{index}] is not finite; pass finite multipliers or none"
    )]
    NonFiniteMultiplier {
        /// Which multiplier vector.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
    },
    /// The problem functions are not finite at the starting point.
    #[error(
        "the {what} is not finite at the starting point; start where the objective, constraints and derivatives are defined"
    )]
    NonFiniteAtStart {
        /// Which function ("objective", "gradient", ...).
        what: &'static str,
    },
    /// The Hessian mode needs derivatives the problem does not provide.
    #[error("{mode} needs {needs} from the problem; implement it or choose HessianMode::Bfgs")]
    MissingDerivatives {
        /// The mode asked for.
        mode: &'static str,
        /// What is missing.
        needs: &'static str,
    },
    /// A setting is out of its valid range.
    #[error("invalid SQP setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Field name.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// The valid range.
        reason: &'static str,
    },
    /// Multi-start got an empty list of starting points.
    #[error("multi-start needs at least one starting point; supply a non-empty list")]
    NoStartingPoints,
}
