//! The throwing condition h(t) = n + μ w [paper, eq. 10] tick by tick around the release,
//! from a traced throw (θ̈ by central differences of the traced speed): where h creeps
//! along just above zero, a small change of μ or r_c moves the release by milliseconds
//! (docs/site/noise-floor.md, the map over G).
//! `cargo run --release -p throwlab-env --example throwing_condition_trace -- LAG ALPHA BETA THETA_S MU`,
//! e.g. `-- 0.0005 -2914.4 241.86 -0.8296 0.3`.
use throwlab_env::{ArmCommand, SimConfig, Simulator, ThrowTrace};
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (lag, a, b, t, mu) = (args[0], args[1], args[2], args[3], args[4]);
    let mut c = SimConfig::default();
    c.motor.torque_lag = lag;
    c.camera.noise_std = 0.0;
    let mut sim = Simulator::new(c).unwrap();
    let cmd = ArmCommand::new(a, b, t);
    let mut rng = rand::rng();
    let mut d = sim.nominal_disturbance();
    d.friction_coefficient = mu;
    let mut tr = ThrowTrace::default();
    let r = sim.throw(&cmd, &d, &mut rng, Some(&mut tr));
    println!("release {:?}", r.release.map(|x| x.time * 1e3));
    let (rc, hc, g) = (d.center_radius, d.center_height, 9.81);
    for k in 1..tr.tick_time.len() - 1 {
        let tt = tr.tick_time[k];
        if !(0.070..=0.110).contains(&tt) {
            continue;
        }
        let th = tr.arm_angle[k];
        let v = tr.arm_velocity[k];
        let acc = (tr.arm_velocity[k + 1] - tr.arm_velocity[k - 1])
            / (tr.tick_time[k + 1] - tr.tick_time[k - 1]);
        let n = rc * acc - hc * v * v + g * th.cos();
        let w = rc * v * v + hc * acc - g * th.sin();
        println!(
            "t {:.1} ms theta {:.4} vel {:.3} acc {:.1} torque {:.2} desired {:.4} h {:.3}",
            tt * 1e3,
            th,
            v,
            acc,
            tr.torque[k],
            tr.desired_angle[k],
            n + mu * w
        );
    }
}
