//! The unit tests of `config` (kept apart so the module reads as its code).

use super::*;

#[test]
fn every_preset_is_valid_and_named_round_trip() {
    for p in NoisePreset::ALL {
        SimConfig::preset(p).validate().unwrap();
        assert_eq!(p.name().parse::<NoisePreset>().unwrap(), p);
    }
    assert!("nope".parse::<NoisePreset>().is_err());
}

#[test]
fn drag_constant_matches_spec() {
    let k = SimConfig::default().drag_constant();
    assert!((k - 0.01107).abs() < 1e-4, "k = {k}");
    assert_eq!(SimConfig::preset(NoisePreset::Ideal).drag_constant(), 0.0);
}

#[test]
fn invalid_fields_are_named() {
    let mut c = SimConfig::default();
    c.object.mass = -1.0;
    let e = c.validate().unwrap_err();
    assert!(e.to_string().contains("object.mass"), "{e}");

    let mut c = SimConfig::default();
    c.friction.mu_nominal = f64::NAN;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("friction.mu_nominal")
    );

    let mut c = SimConfig::default();
    c.servo.control_period = 0.0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("servo.control_period")
    );

    let mut c = SimConfig::default();
    c.camera.fov_x = [1.0, 1.0];
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("camera.fov_x")
    );
}
