//! The error of learner settings and the range check every [`super::Settings::validate`]
//! uses: a leaf module, so that a learner's file can check its own settings without
//! importing the table of settings ([`super::settings`]) that re-exports its type.

use super::UnknownLearner;

/// A settings value outside its range, or settings for another learner.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// A field outside its documented range.
    #[error(
        "learner `{learner}`: setting `{field}` = {value} is outside [{min}, {max}]; \
         give a value in that range"
    )]
    OutOfRange {
        /// Learner name.
        learner: &'static str,
        /// Field name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// Two fields that contradict each other.
    #[error("learner `{learner}`: {reason}")]
    Inconsistent {
        /// Learner name.
        learner: &'static str,
        /// What is wrong and what to do.
        reason: String,
    },
    /// Settings of one learner given to another.
    #[error(
        "the settings are for learner `{settings}`, not `{learner}`: name the learner \
         `{settings}` or give a `[{learner}]` table"
    )]
    WrongLearner {
        /// The learner the settings are for.
        settings: String,
        /// The learner asked for.
        learner: String,
    },
    /// A learner without a settings struct (e.g. `ppo`).
    #[error("learner `{0}` takes no settings file")]
    NoSettingsFor(String),
    /// Settings for a learner the registry does not know.
    #[error(transparent)]
    UnknownLearner(#[from] UnknownLearner),
    /// Fields that do not fit the learner's settings type (an unknown field, a value of
    /// the wrong type).
    #[error("settings of learner `{learner}`: {message}")]
    Fields {
        /// Learner name.
        learner: String,
        /// serde's message.
        message: String,
    },
}

/// `Ok` when `value` is finite and in [min, max], else the [`SettingsError::OutOfRange`]
/// naming `learner` and `field`: the range check of a [`Settings::validate`](super::registry::Settings::validate), for the
/// built-in learners and any other.
pub fn check_range(
    learner: &'static str,
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<(), SettingsError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(SettingsError::OutOfRange {
            learner,
            field,
            value,
            min,
            max,
        })
    }
}
