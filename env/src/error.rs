//! Errors of the simulator crate. Physics outcomes (a slipped object, a bad fit, a NaN)
//! are not errors: they are reported in the throw's [`crate::ThrowStatus`]. Errors are for
//! what a caller passed wrongly; after one, the environment is exactly as before.

use std::fmt;

use thiserror::Error;

/// A number as an error message shows it: Rust's shortest round-trip form (`0.25`,
/// `-1000`) for ordinary magnitudes, scientific notation (`-1e-300`, `1e308`) for extreme
/// ones, so that no message prints a 300-digit decimal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// How many characters of a user's value an error message echoes ([`Clipped`]).
pub const ECHO_CHARS: usize = 80;

/// A user's value (a name, a setting, a line of a file) as an error message echoes it:
/// whole when at most [`ECHO_CHARS`] characters, else its first [`ECHO_CHARS`] characters
/// and `… (N bytes)`, so that a 50 MB value does not become a 50 MB message. Every error
/// of the workspace that echoes a value goes through it (or [`clip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clipped<'a>(pub &'a str);

impl fmt::Display for Clipped<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.char_indices().nth(ECHO_CHARS) {
            None => f.write_str(self.0),
            Some((end, _)) => write!(f, "{}… ({} bytes)", &self.0[..end], self.0.len()),
        }
    }
}

/// [`Clipped`] as a `String`.
pub fn clip(text: &str) -> String {
    Clipped(text).to_string()
}

/// The longest line [`clip_message`] leaves whole, characters.
pub const MESSAGE_LINE_CHARS: usize = 1000;

/// The most lines [`clip_message`] keeps.
pub const MESSAGE_LINES: usize = 40;

/// A message that embeds a user's values where they cannot be told apart (a parser's
/// error: serde's `invalid type: string "…"`, TOML's snippet of the offending line),
/// bounded: a line of at most [`MESSAGE_LINE_CHARS`] characters is kept whole, a longer
/// one has every quoted part (`` `…` `` or `"…"`) [`clip`]ped and is then cut to
/// [`MESSAGE_LINE_CHARS`] characters and `… (N bytes)`; at most [`MESSAGE_LINES`] lines.
pub fn clip_message(message: &str) -> String {
    let mut out: Vec<String> = Vec::new();
    for (i, line) in message.split('\n').enumerate() {
        if i == MESSAGE_LINES {
            out.push(format!("… ({} bytes in all)", message.len()));
            break;
        }
        if line.chars().nth(MESSAGE_LINE_CHARS).is_none() {
            out.push(line.to_owned());
            continue;
        }
        let mut quoted = String::new();
        let mut rest = line;
        while let Some(start) = rest.find(['`', '"']) {
            let q = &rest[start..start + 1];
            quoted.push_str(&rest[..=start]);
            rest = &rest[start + 1..];
            let end = rest.find(q).unwrap_or(rest.len());
            quoted.push_str(&clip(&rest[..end]));
            rest = &rest[end..];
            if !rest.is_empty() {
                quoted.push_str(q);
                rest = &rest[1..];
            }
        }
        quoted.push_str(rest);
        out.push(match quoted.char_indices().nth(MESSAGE_LINE_CHARS) {
            None => quoted,
            Some((end, _)) => format!("{}… ({} bytes)", &quoted[..end], line.len()),
        });
    }
    out.join("\n")
}

/// A value given as text, shown readably: text that parses as a number is printed as
/// [`Readable`], other text unchanged.
fn readable_text(text: &str) -> String {
    match text.parse::<f64>() {
        Ok(v) => Readable(v).to_string(),
        Err(_) => clip(text),
    }
}

/// A configuration that cannot be simulated.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A field holds a value outside its domain.
    #[error("invalid config field `{field}` = {}: {reason}", readable_text(value))]
    InvalidField {
        /// Dotted path of the field, e.g. `object.mass`.
        field: &'static str,
        /// The rejected value, as text.
        value: String,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// A number outside its documented bounds (the field's doc gives them and why).
    #[error("config field `{field}` = {value} is outside its bounds [{min:?}, {max:?}] {unit}")]
    OutOfBounds {
        /// Dotted path of the field, e.g. `servo.control_period`.
        field: &'static str,
        /// The rejected value, as text (shortest round-trip form, e.g. `1e-9`).
        value: String,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
        /// Unit of the field (empty when dimensionless).
        unit: &'static str,
    },
    /// A key that must hold a table (`[sim.motor]` or `{ ... }`) holds another kind of
    /// value, e.g. an array.
    #[error("config key `{key}` must be a table ([{key}] or {{ ... }}), got {found}")]
    NotATable {
        /// Dotted path of the key, e.g. `sim.motor`.
        key: String,
        /// What it holds instead (`an array`, `a string`, ...).
        found: &'static str,
    },
    /// A preset name that does not exist.
    #[error(
        "unknown noise preset `{name}`: use one of {known}",
        known = crate::config::NoisePreset::ALL.map(crate::config::NoisePreset::name).join(", ")
    )]
    UnknownPreset {
        /// The name given.
        name: String,
    },
    /// The TOML text does not parse or does not match the config's shape.
    #[error("config file does not parse: {}", clip_message(message))]
    Toml {
        /// The parser's message (it names the line and the key).
        message: String,
    },
    /// A goal schedule that cannot produce goals.
    #[error("invalid goal schedule: {reason}")]
    GoalSchedule {
        /// What is wrong.
        reason: String,
    },
}

/// An action (arm command) the environment rejects. The environment's state and RNG are
/// unchanged by it.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ActionError {
    /// A component is NaN or infinite.
    #[error("action field `{field}` is not finite ({}); pass a finite number", Readable(*value))]
    NonFinite {
        /// `alpha`, `beta` or `theta_s` (or `action[i]` for a normalised action).
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A component is outside the domain of SPEC §3 (α < 0, β > 0, −π/2 < θs < 0) or, for a
    /// normalised action, outside [−1, 1].
    #[error(
        "action field `{field}` = {} is out of range: {requirement}",
        Readable(*value)
    )]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What the field must satisfy.
        requirement: &'static str,
    },
    /// A batch of actions whose length differs from the number of environments.
    #[error("got {got} actions for {expected} environments; pass one action per environment")]
    BatchSize {
        /// Number of environments.
        expected: usize,
        /// Number of actions given.
        got: usize,
    },
}

/// Any error of the environment's API.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EnvError {
    /// See [`ConfigError`].
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// See [`ActionError`].
    #[error(transparent)]
    Action(#[from] ActionError),
    /// `step` was called before `reset`, or after the episode ended.
    #[error("the episode has not started or has ended; call reset() before step()")]
    NeedsReset,
    /// An index into a vector environment that does not exist.
    #[error("environment index {index} is out of range for {len} environments")]
    IndexOutOfRange {
        /// The index given.
        index: usize,
        /// Number of environments.
        len: usize,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echoed_values_are_clipped() {
        assert_eq!(clip("short"), "short");
        let long = "é".repeat(100);
        assert_eq!(
            clip(&long),
            format!("{}… (200 bytes)", "é".repeat(ECHO_CHARS))
        );
        let m = clip_message(&format!(
            "unknown field `{}`, expected `a`",
            "y".repeat(5000)
        ));
        assert!(m.ends_with("… (5000 bytes)`, expected `a`"), "{m}");
        let lines = clip_message(&"x\n".repeat(100));
        assert_eq!(lines.lines().count(), MESSAGE_LINES + 1);
        // A short message is untouched.
        assert_eq!(clip_message("a `b` \"c\"\nd"), "a `b` \"c\"\nd");
    }

    #[test]
    fn extreme_values_print_in_scientific_notation() {
        assert_eq!(Readable(-1e-300).to_string(), "-1e-300");
        assert_eq!(Readable(1e308).to_string(), "1e308");
        assert_eq!(Readable(-1000.0).to_string(), "-1000");
        assert_eq!(Readable(0.25).to_string(), "0.25");
        assert_eq!(Readable(f64::NAN).to_string(), "NaN");
        let e = ActionError::OutOfRange {
            field: "alpha",
            value: -1e-300,
            requirement: "must be < 0",
        };
        assert_eq!(
            e.to_string(),
            "action field `alpha` = -1e-300 is out of range: must be < 0"
        );
        let c = ConfigError::InvalidField {
            field: "object.mass",
            value: 1e300.to_string(),
            reason: "must be finite",
        };
        assert_eq!(
            c.to_string(),
            "invalid config field `object.mass` = 1e300: must be finite"
        );
        assert!(e.to_string().len() < 80 && c.to_string().len() < 80);
    }
}
