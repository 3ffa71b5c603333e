//! The throw drawings: an SVG and an RGB frame (for Gymnasium's `rgb_array`).

use throwlab_env::{ArmCommand, EnvConfig, ThrowEnv, ThrowTrace, render_rgb, render_svg};

fn traced() -> ThrowTrace {
    let mut env = ThrowEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(4));
    let mut trace = ThrowTrace::default();
    env.step_traced(ArmCommand::new(-2400.0, 184.0, -0.1), &mut trace)
        .unwrap();
    trace
}

#[test]
fn trace_holds_the_whole_throw() {
    let t = traced();
    let r = t.report.unwrap();
    // The arm is traced past the release (env/tests/trace_length.rs), the object until it
    // leaves.
    assert!(t.tick_time.len() > 100);
    assert!(t.object_path.len() > 30);
    assert_eq!(t.camera_frames.len() as u32, r.camera_frames);
    // A traced throw reports exactly what an untraced one does.
    let mut env = ThrowEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(4));
    let plain = env
        .step(ArmCommand::new(-2400.0, 184.0, -0.1))
        .unwrap()
        .report;
    assert_eq!(plain, r);
}

#[test]
fn rgb_frame_has_the_requested_shape_and_draws_the_path() {
    let t = traced();
    let (w, h) = (320u32, 240u32);
    let frame = render_rgb(&t, w, h).unwrap();
    assert_eq!(frame.len(), (w * h * 3) as usize);
    let blue = frame
        .chunks(3)
        .filter(|p| p[2] > 200 && p[0] < 60 && p[1] < 60)
        .count();
    let white = frame
        .chunks(3)
        .filter(|p| p.iter().all(|&c| c == 255))
        .count();
    assert!(blue > 50, "{blue} blue pixels of the object path");
    assert!(white > (w * h / 2) as usize);
    assert!(render_rgb(&t, 0, 10).is_err());
}

#[test]
fn svg_draws_the_throw() {
    let svg = render_svg(&traced(), 600, 500).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    assert!(svg.contains("polyline") || svg.contains("path"));
    // The caption names the outcome and the command.
    assert!(svg.contains("throw: measured"), "caption missing");
    assert!(svg.contains("alpha -2400"), "command missing");
}
