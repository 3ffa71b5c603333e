//! The value parsers of the command line's vocabularies, built from the lists the library
//! exports ([`NoisePreset::ALL`], [`ScenarioKind::ALL`]): clap checks every value against
//! them, `--help` lists them (`[possible values: …]`), and an unknown name is a usage
//! error naming the flag, the value given and the values it takes. No name is written
//! here or in the flags' docs.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use throwlab::env::NoisePreset;
use throwlab::eval::scenario::ScenarioKind;

/// `--preset`, `--presets`: a noise preset by name.
pub(crate) fn preset() -> impl TypedValueParser<Value = NoisePreset> {
    PossibleValuesParser::new(NoisePreset::ALL.map(NoisePreset::name))
        .try_map(|name| name.parse::<NoisePreset>())
}

/// `--scenario`, `--scenarios`: a scenario by name.
pub(crate) fn scenario() -> impl TypedValueParser<Value = ScenarioKind> {
    PossibleValuesParser::new(ScenarioKind::ALL.map(ScenarioKind::name))
        .try_map(|name| name.parse::<ScenarioKind>())
}
