//! The arm phase compiled twice, for the baseline x86-64 CPU and for one with AVX2, and
//! picked at run time (issue 28).
//!
//! A wheel or a `cargo install` is built for the baseline x86-64 target (SSE2), whose
//! two-operand instructions make the compiler copy a register before nearly every
//! arithmetic operation that must keep its input. The arm's tick is a long chain of scalar
//! floating-point arithmetic, so those copies were a seventh of a `paper` throw's
//! instructions: 53.3 k → 46.3 k per throw under callgrind (`scripts/count_throw.sh`) with
//! the arm phase in the three-operand VEX encoding of AVX, 44.6 k with the whole program
//! built for `x86-64-v3`. The flight stays in the baseline build: compiled for AVX2 it
//! saved nothing, as its steps call functions the compiler does not inline. The arm phase
//! compiled with `#[target_feature(enable = "avx2")]` is picked when the CPU has AVX2 (asked
//! once: `is_x86_feature_detected!` caches the answer); every other CPU and target runs
//! the baseline build.
//!
//! **The bits are the same on both paths.** Rust never contracts a multiply and an add into
//! a fused multiply-add by itself (it has no fast-math), and AVX2 does not bring FMA in;
//! the libm functions the tick calls are the same either way (glibc picks their variant by
//! itself). Every scalar operation is the same IEEE operation in another encoding, so the
//! two builds give the same reports bit for bit. This module's test compares them over
//! thousands of throws of every preset (released and stopped at a joint limit, saturated
//! and not), `env/tests/current_loop.rs` holds nine throws to bits committed long before
//! the dispatch, and the bits hash of `callgrind_throw` (plain and `--varied`, every
//! preset) was unchanged by it.
//!
//! Written by hand: it is one check and one wrapper, where a multiversioning crate would
//! bring a procedural macro for it.

use super::{ArmPhase, Simulator, ThrowDisturbance};
use crate::report::ThrowTrace;
use crate::trajectory::ArmCommand;

impl Simulator {
    /// [`Simulator::arm_servo`] in the fastest build this CPU runs (see the module doc).
    #[inline]
    pub(super) fn arm_servo_dispatched<const TRACED: bool, const ONE_SUBSTEP: bool>(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above, and that is all
            // `arm_servo_avx2` asks of it.
            return unsafe { self.arm_servo_avx2::<TRACED, ONE_SUBSTEP>(command, d, trace) };
        }
        self.arm_servo::<TRACED, ONE_SUBSTEP>(command, d, trace)
    }

    /// [`Simulator::arm_perfect_tracking`] in the fastest build this CPU runs.
    #[inline]
    pub(super) fn arm_perfect_tracking_dispatched(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: as in `arm_servo_dispatched`.
            return unsafe { self.arm_perfect_tracking_avx2(command, d, trace) };
        }
        self.arm_perfect_tracking(command, d, trace)
    }

    /// [`Simulator::arm_servo`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn arm_servo_avx2<const TRACED: bool, const ONE_SUBSTEP: bool>(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        self.arm_servo::<TRACED, ONE_SUBSTEP>(command, d, trace)
    }

    /// [`Simulator::arm_perfect_tracking`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn arm_perfect_tracking_avx2(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        self.arm_perfect_tracking(command, d, trace)
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    use super::*;
    use crate::config::{ArmScheme, NoisePreset, SimConfig};
    use crate::report::ThrowStatus;

    /// Everything the arm phase decides, its numbers as bits.
    fn bits(a: &ArmPhase) -> (Option<ThrowStatus>, u32, Vec<u64>) {
        let mut numbers = vec![a.max_tracking_error.to_bits()];
        if let Some(r) = a.release {
            numbers.extend(
                [
                    r.time,
                    r.angle,
                    r.angular_velocity,
                    r.angular_acceleration,
                    r.position[0],
                    r.position[1],
                    r.velocity[0],
                    r.velocity[1],
                ]
                .map(f64::to_bits),
            );
        }
        (a.failure, a.saturated_ticks, numbers)
    }

    /// Every preset, and `paper` with 3 substeps per tick by either arm scheme (the
    /// substep loop the default's single substep compiles away).
    fn configs() -> Vec<(String, SimConfig)> {
        let mut out: Vec<_> = NoisePreset::ALL
            .iter()
            .map(|&p| (p.name().to_string(), SimConfig::preset(p)))
            .collect();
        for scheme in [ArmScheme::ClosedForm, ArmScheme::Rk4] {
            let mut c = SimConfig::preset(NoisePreset::Paper);
            c.integrator.arm_substeps = 3;
            c.integrator.arm_scheme = scheme;
            out.push((format!("paper, 3 substeps, {scheme:?}"), c));
        }
        out
    }

    #[test]
    fn both_builds_give_the_same_bits() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("this CPU has no AVX2: only the baseline build runs here");
            return;
        }
        let (mut released, mut failed, mut saturated) = (0, 0, 0);
        let mut throws = 0;
        for (name, config) in configs() {
            let sim = Simulator::new(config).expect("valid");
            let one_substep = sim.config().integrator.arm_substeps == 1;
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(28);
            let mut trace = ThrowTrace::default();
            for i in 0..500u64 {
                let u = |k: u64| ((i * 2_654_435_761 + k * 40_503) % 1000) as f64 / 1000.0;
                // Around the paper's commands and far beyond them: saturation and joint
                // limits.
                let command = ArmCommand::new(
                    -300.0 - 6000.0 * u(1),
                    40.0 + 600.0 * u(2),
                    -0.05 - 1.4 * u(3),
                );
                let d = sim.draw_disturbance(&mut rng, sim.config().friction.mu_nominal);
                let (c, tr) = (&command, Some(&mut trace));
                // SAFETY: AVX2 checked above.
                let (base, fast) = unsafe {
                    match (sim.config().servo.perfect_tracking, one_substep) {
                        (true, _) => (
                            sim.arm_perfect_tracking(c, &d, None),
                            sim.arm_perfect_tracking_avx2(c, &d, None),
                        ),
                        (false, true) => (
                            sim.arm_servo::<false, true>(c, &d, None),
                            sim.arm_servo_avx2::<false, true>(c, &d, None),
                        ),
                        (false, false) => (
                            sim.arm_servo::<false, false>(c, &d, None),
                            sim.arm_servo_avx2::<false, false>(c, &d, None),
                        ),
                    }
                };
                // SAFETY: AVX2 checked above.
                let fast_traced = unsafe {
                    if sim.config().servo.perfect_tracking {
                        sim.arm_perfect_tracking_avx2(c, &d, tr)
                    } else {
                        sim.arm_servo_avx2::<true, false>(c, &d, tr)
                    }
                };
                assert_eq!(bits(&base), bits(&fast), "{name}, throw {i}");
                assert_eq!(bits(&base), bits(&fast_traced), "{name}, throw {i}, traced");
                released += usize::from(base.release.is_some());
                failed += usize::from(base.failure.is_some());
                saturated += usize::from(base.saturated_ticks > 0);
                throws += 1;
            }
        }
        // The commands span releases and failures (joint limits), saturated and unsaturated
        // throws.
        assert!(
            released > throws / 4 && released < throws,
            "{released} of {throws}"
        );
        assert!(failed > throws / 4, "{failed} of {throws} failed");
        assert!(
            saturated > 0 && saturated < throws,
            "{saturated} of {throws}"
        );
        eprintln!("{throws} throws: {released} released, {failed} failed, {saturated} saturated");
    }
}
