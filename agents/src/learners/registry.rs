//! The public learner registry (SPEC §10, issues #23 and #26): one [`LearnerEntry`] per
//! learner, written once, from which everything else about the learner is derived.
//!
//! An entry holds the learner's name, its [`LearnerClass`], a one-line summary, its tune
//! space (the [`Knob`]s `throwlab tune` samples) and its builder, a plain
//! `fn(ModelParams, &S) -> Result<Box<dyn Learner>, BuildError>` over the learner's
//! settings type `S` ([`Settings`]: serde, [`Default`] = the reference values, and a
//! `validate` that names the field out of range). [`Registry`] keeps the entries in order,
//! type-erased behind [`DynLearnerEntry`], which works on the serde form of the settings
//! ([`LearnerSettings`]: learner name + fields), so that settings files, `--learner-config`,
//! the tuner's sampler and the leaderboard work for any learner, including one defined in
//! another crate (see `examples/byo-learner`).
//!
//! | derived from the entries | where |
//! |---|---|
//! | the names, in the leaderboard's default order | [`Registry::names`], [`Registry::default_names`], [`super::LEARNER_NAMES`] |
//! | the class | [`Registry::class_of`], [`super::class_of`] |
//! | reference settings, validation, settings from a serde value | [`Registry::reference`], [`Registry::resolve`], [`Registry::settings`] |
//! | the tuner's search space | [`Registry::tune_space`] (`throwlab_eval::tune::search_space`) |
//! | the builder | [`Registry::build`], [`super::build_learner_with`] |
//!
//! The built-in entries are the one table in [`super::builtin`]; [`Registry::builtin`]
//! registers them (the `torch` learners only with the cargo feature `torch`). A user's
//! learner is registered beside them:
//!
//! ```
//! use throwlab_agents::learners::registry::{Knob, KnobScale, LearnerEntry, Registry};
//! use throwlab_agents::learners::{LearnerClass, spsa};
//! use throwlab_agents::learners::settings::SpsaConfig;
//!
//! const MY_SPSA: LearnerEntry<SpsaConfig> = LearnerEntry::new(
//!     "my-spsa",
//!     LearnerClass::BlackBox,
//!     "SPSA under another name",
//!     |params, s| Ok(Box::new(spsa::spsa_with(params, *s))),
//! )
//! .with_tune_space(&[Knob::new("a", 0.01, 30.0, KnobScale::Log)]);
//!
//! let mut registry = Registry::with_builtins();
//! registry.register(MY_SPSA).unwrap();
//! assert!(registry.register(MY_SPSA).is_err()); // a name is registered once
//! assert!(registry.get("my-spsa").is_some());
//! ```
//!
//! Registration refuses a duplicate or malformed name (kebab-case: lowercase letters,
//! digits and single dashes; not `tuning`, the settings files' record table) and a tune
//! space whose knob names no field of the settings or reaches outside the field's range
//! ([`RegistryError`]).

use std::fmt;
use std::sync::Arc;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::class::LearnerClass;
use super::erased::LearnerSettings;
use super::settings_error::SettingsError;
use super::{BuildError, UnknownLearner};
use crate::learner::Learner;
use crate::model::ModelParams;

/// How a knob is drawn by the tuner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KnobScale {
    /// Log-uniform in [low, high] (low > 0).
    Log,
    /// Uniform in [low, high].
    Linear,
    /// Uniform over the integers low…high.
    Integer,
    /// A boolean, true with probability ½ (low and high are ignored).
    Flag,
}

/// One tuned field of a learner's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Knob {
    /// The settings field.
    pub field: &'static str,
    /// Lower end of the range.
    pub low: f64,
    /// Upper end of the range.
    pub high: f64,
    /// How it is drawn.
    pub scale: KnobScale,
}

impl Knob {
    /// The knob `field` drawn on `scale` in [low, high].
    pub const fn new(field: &'static str, low: f64, high: f64, scale: KnobScale) -> Knob {
        Knob {
            field,
            low,
            high,
            scale,
        }
    }
}

/// A learner's settings type: serde (unknown fields refused, missing ones defaulted:
/// `#[serde(default, deny_unknown_fields)]`), [`Default`] = the reference values, and a
/// range check.
pub trait Settings:
    Serialize + DeserializeOwned + Default + Clone + fmt::Debug + Send + Sync + 'static
{
    /// Whether the learner takes a settings file (`false`: e.g. `ppo`, whose knobs are its
    /// pretrained policy; its settings are refused with [`SettingsError::NoSettingsFor`]).
    const TAKES_FILE: bool = true;

    /// Checks every field against its documented range; `learner` is the entry's name, for
    /// the error ([`SettingsError::OutOfRange`] names the learner and the field).
    fn validate(&self, learner: &'static str) -> Result<(), SettingsError>;
}

/// The builder of a learner from the nominal model and its (validated) settings.
pub type Builder<S> = fn(ModelParams, &S) -> Result<Box<dyn Learner>, BuildError>;

/// One learner's registry entry: everything the CLI, the leaderboard and the tuner need
/// to know about it. Build one with [`LearnerEntry::new`] (a `const fn`, so an entry can
/// be a `const`).
#[non_exhaustive]
pub struct LearnerEntry<S> {
    /// The name on the command line, in settings files (`[name]`) and on the leaderboard;
    /// kebab-case.
    pub name: &'static str,
    /// What the learner knows about the throw (SPEC §10).
    pub class: LearnerClass,
    /// One line on what it is.
    pub summary: &'static str,
    /// The fields `throwlab tune` samples; empty: not tuned.
    pub tune_space: &'static [Knob],
    /// Whether the leaderboard runs it when no learners are named (`false` for the
    /// `torch` learners, which train a policy first).
    pub by_default: bool,
    /// The builder.
    pub build: Builder<S>,
}

impl<S> Clone for LearnerEntry<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for LearnerEntry<S> {}

impl<S> fmt::Debug for LearnerEntry<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LearnerEntry")
            .field("name", &self.name)
            .field("class", &self.class)
            .field("settings", &std::any::type_name::<S>())
            .field("tune_space", &self.tune_space)
            .field("by_default", &self.by_default)
            .finish_non_exhaustive()
    }
}

impl<S: Settings> LearnerEntry<S> {
    /// The entry of `name` (no tune space, run by default).
    pub const fn new(
        name: &'static str,
        class: LearnerClass,
        summary: &'static str,
        build: Builder<S>,
    ) -> Self {
        LearnerEntry {
            name,
            class,
            summary,
            tune_space: &[],
            by_default: true,
            build,
        }
    }

    /// With the tune space `space`.
    pub const fn with_tune_space(mut self, space: &'static [Knob]) -> Self {
        self.tune_space = space;
        self
    }

    /// Not run by the leaderboard unless named.
    pub const fn not_by_default(mut self) -> Self {
        self.by_default = false;
        self
    }

    /// `settings` in the registry's serde form, for this learner.
    pub fn settings(&self, settings: &S) -> LearnerSettings {
        LearnerSettings::from_typed(self.name, settings)
    }
}

/// A registry entry with its settings type erased: what [`Registry`] holds. Implemented
/// for every [`LearnerEntry`]; settings cross it as [`LearnerSettings`].
pub trait DynLearnerEntry: fmt::Debug + Send + Sync {
    /// The learner's name.
    fn name(&self) -> &'static str;
    /// Its class.
    fn class(&self) -> LearnerClass;
    /// One line on what it is.
    fn summary(&self) -> &'static str;
    /// Its tune space (empty: not tuned).
    fn tune_space(&self) -> &'static [Knob];
    /// Run by the leaderboard when no learners are named.
    fn by_default(&self) -> bool;
    /// The Rust type of its settings.
    fn settings_type(&self) -> &'static str;
    /// Its reference settings; `None` for a learner without a settings file.
    fn reference(&self) -> Option<LearnerSettings>;
    /// Settings from the serde value of (a subset of) its fields: unknown fields and
    /// values of the wrong type refused, missing ones at their reference values,
    /// validated; returned complete, in the settings type's field order.
    fn settings(&self, fields: serde_json::Value) -> Result<LearnerSettings, SettingsError>;
    /// The learner on the nominal model `params` with `settings` (for this learner;
    /// validated here), or its reference settings when `None`.
    fn build(
        &self,
        params: ModelParams,
        settings: Option<&LearnerSettings>,
    ) -> Result<Box<dyn Learner>, BuildError>;
}

impl<S: Settings> LearnerEntry<S> {
    fn typed(&self, fields: serde_json::Value) -> Result<S, SettingsError> {
        if !S::TAKES_FILE {
            return Err(SettingsError::NoSettingsFor(self.name.to_owned()));
        }
        let s: S = serde_json::from_value(fields).map_err(|e| SettingsError::Fields {
            learner: self.name.to_owned(),
            message: e.to_string(),
        })?;
        s.validate(self.name)?;
        Ok(s)
    }
}

impl<S: Settings> DynLearnerEntry for LearnerEntry<S> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn class(&self) -> LearnerClass {
        self.class
    }
    fn summary(&self) -> &'static str {
        self.summary
    }
    fn tune_space(&self) -> &'static [Knob] {
        self.tune_space
    }
    fn by_default(&self) -> bool {
        self.by_default
    }
    fn settings_type(&self) -> &'static str {
        std::any::type_name::<S>()
    }
    fn reference(&self) -> Option<LearnerSettings> {
        S::TAKES_FILE.then(|| self.settings(&S::default()))
    }
    fn settings(&self, fields: serde_json::Value) -> Result<LearnerSettings, SettingsError> {
        self.typed(fields).map(|s| LearnerEntry::settings(self, &s))
    }
    fn build(
        &self,
        params: ModelParams,
        settings: Option<&LearnerSettings>,
    ) -> Result<Box<dyn Learner>, BuildError> {
        let Some(settings) = settings else {
            return (self.build)(params, &S::default());
        };
        if !S::TAKES_FILE {
            return Err(SettingsError::NoSettingsFor(self.name.to_owned()).into());
        }
        if settings.learner() != self.name {
            return Err(SettingsError::WrongLearner {
                settings: settings.learner().to_owned(),
                learner: self.name.to_owned(),
            }
            .into());
        }
        let s = self.typed(settings.fields_value())?;
        (self.build)(params, &s)
    }
}

/// Error of [`Registry::register`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// A learner of that name is registered already.
    #[error("learner `{0}` is registered already; give your learner another name")]
    Duplicate(String),
    /// The name is not kebab-case, or reserved.
    #[error(
        "learner name `{name}` is malformed ({reason}); use kebab-case: lowercase letters, \
         digits and single dashes, e.g. `nelder-mead`"
    )]
    BadName {
        /// The name.
        name: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A knob of the tune space that names no field of the settings, or reaches outside
    /// the field's range.
    #[error("learner `{learner}`: tune-space knob `{field}` {reason}")]
    BadKnob {
        /// The learner.
        learner: String,
        /// The knob's field.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// Why `name` is not a learner name, if it is not one.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("empty")
    } else if name == "tuning" {
        Some("`tuning` is the settings files' record table")
    } else if !name
        .bytes()
        .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
    {
        Some("a character other than a-z, 0-9 or -")
    } else if !name.as_bytes()[0].is_ascii_lowercase() {
        Some("it does not start with a letter")
    } else if name.ends_with('-') || name.contains("--") {
        Some("a dash at the end or two in a row")
    } else {
        None
    }
}

/// Checks every knob of `entry`'s tune space against its reference settings: a real
/// field, a finite range low ≤ high (low > 0 on a log scale), both ends valid.
fn check_knobs(entry: &dyn DynLearnerEntry) -> Result<(), RegistryError> {
    let name = entry.name();
    let bad = |field: &str, reason: String| RegistryError::BadKnob {
        learner: name.to_owned(),
        field: field.to_owned(),
        reason,
    };
    let space = entry.tune_space();
    if space.is_empty() {
        return Ok(());
    }
    let reference = entry.reference().ok_or_else(|| {
        bad(
            space[0].field,
            "is given for a learner without settings".into(),
        )
    })?;
    for k in space {
        if reference.get(k.field).is_none() {
            return Err(bad(
                k.field,
                format!("names no field of {}", entry.settings_type()),
            ));
        }
        if k.scale == KnobScale::Flag {
            for v in [false, true] {
                let mut s = reference.clone();
                s.set(k.field, serde_json::Value::from(v));
                match entry.settings(s.fields_value()) {
                    // A rule between fields (at least two probed axes) is the sampler's to
                    // redraw, as below.
                    Ok(_) | Err(SettingsError::Inconsistent { .. }) => {}
                    Err(e) => return Err(bad(k.field, format!("is not a flag: {e}"))),
                }
            }
            continue;
        }
        if !(k.low.is_finite() && k.high.is_finite() && k.low <= k.high)
            || (k.scale == KnobScale::Log && k.low <= 0.0)
        {
            return Err(bad(
                k.field,
                format!(
                    "has the range [{}, {}]; give finite low ≤ high (low > 0 on a log scale)",
                    k.low, k.high
                ),
            ));
        }
        for v in [k.low, k.high] {
            let mut s = reference.clone();
            s.set(
                k.field,
                if k.scale == KnobScale::Integer {
                    serde_json::Value::from(v as u64)
                } else {
                    serde_json::Value::from(v)
                },
            );
            match entry.settings(s.fields_value()) {
                // A rule between two fields (e.g. σ₀ ≤ σ_max) is the sampler's to redraw.
                Ok(_) | Err(SettingsError::Inconsistent { .. }) => {}
                Err(e) => return Err(bad(k.field, format!("reaches {v}, outside it: {e}"))),
            }
        }
    }
    Ok(())
}

/// The learners by name, in registration order (the leaderboard's default order).
#[derive(Clone, Default)]
pub struct Registry {
    entries: Vec<Arc<dyn DynLearnerEntry>>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Registry::default()
    }

    /// Registers `entry` after the others; refuses a duplicate or malformed name and a
    /// malformed tune space.
    pub fn register<S: Settings>(&mut self, entry: LearnerEntry<S>) -> Result<(), RegistryError> {
        self.register_dyn(Arc::new(entry))
    }

    /// [`register`](Self::register) for an erased entry.
    pub fn register_dyn(&mut self, entry: Arc<dyn DynLearnerEntry>) -> Result<(), RegistryError> {
        let name = entry.name();
        if let Some(reason) = name_problem(name) {
            return Err(RegistryError::BadName {
                name: name.to_owned(),
                reason,
            });
        }
        if self.get(name).is_some() {
            return Err(RegistryError::Duplicate(name.to_owned()));
        }
        check_knobs(entry.as_ref())?;
        self.entries.push(entry);
        Ok(())
    }

    /// The entry of `name`.
    pub fn get(&self, name: &str) -> Option<&dyn DynLearnerEntry> {
        self.entries
            .iter()
            .find(|e| e.name() == name)
            .map(|e| e.as_ref())
    }

    /// The entry of `name`, or the error naming the registered learners.
    pub fn entry(&self, name: &str) -> Result<&dyn DynLearnerEntry, UnknownLearner> {
        self.get(name).ok_or_else(|| self.unknown(name))
    }

    /// The error for a name this registry does not know.
    pub fn unknown(&self, name: &str) -> UnknownLearner {
        UnknownLearner::new(name, self.names())
    }

    /// Every entry, in order.
    pub fn entries(&self) -> impl Iterator<Item = &dyn DynLearnerEntry> {
        self.entries.iter().map(|e| e.as_ref())
    }

    /// Every name, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries().map(|e| e.name()).collect()
    }

    /// The names the leaderboard runs when none are given, in order.
    pub fn default_names(&self) -> Vec<&'static str> {
        self.entries()
            .filter(|e| e.by_default())
            .map(|e| e.name())
            .collect()
    }

    /// The names of the learners with a tune space, in order.
    pub fn tunable_names(&self) -> Vec<&'static str> {
        self.entries()
            .filter(|e| !e.tune_space().is_empty())
            .map(|e| e.name())
            .collect()
    }

    /// The class of `name`.
    pub fn class_of(&self, name: &str) -> Option<LearnerClass> {
        self.get(name).map(|e| e.class())
    }

    /// The tune space of `name`; `None` for an unknown learner or one without.
    pub fn tune_space(&self, name: &str) -> Option<&'static [Knob]> {
        self.get(name)
            .map(|e| e.tune_space())
            .filter(|s| !s.is_empty())
    }

    /// The reference settings of `name`; `None` for an unknown learner or one without a
    /// settings file.
    pub fn reference(&self, name: &str) -> Option<LearnerSettings> {
        self.get(name).and_then(|e| e.reference())
    }

    /// Settings of `name` from the serde value of (a subset of) its fields
    /// ([`DynLearnerEntry::settings`]).
    pub fn settings(
        &self,
        name: &str,
        fields: serde_json::Value,
    ) -> Result<LearnerSettings, SettingsError> {
        self.get(name)
            .ok_or_else(|| SettingsError::UnknownLearner(self.unknown(name)))?
            .settings(fields)
    }

    /// `settings` checked against their learner's entry (known learner, known fields of
    /// the right type, in range) and completed with the reference values of the fields
    /// they leave out.
    pub fn resolve(&self, settings: &LearnerSettings) -> Result<LearnerSettings, SettingsError> {
        self.settings(settings.learner(), settings.fields_value())
    }

    /// Builds `name` on the nominal model `params` with `settings` (validated; they must
    /// be for `name`), or with its reference settings when `None`.
    pub fn build(
        &self,
        name: &str,
        params: ModelParams,
        settings: Option<&LearnerSettings>,
    ) -> Result<Box<dyn Learner>, BuildError> {
        self.entry(name)?.build(params, settings)
    }
}

impl fmt::Debug for Registry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}

/// Two registries are equal when they hold the same entries (the same objects) in the
/// same order.
impl PartialEq for Registry {
    fn eq(&self, other: &Self) -> bool {
        self.entries.len() == other.entries.len()
            && self
                .entries
                .iter()
                .zip(&other.entries)
                .all(|(a, b)| Arc::ptr_eq(a, b))
    }
}

#[cfg(test)]
#[path = "registry_tests.rs"]
mod tests;
