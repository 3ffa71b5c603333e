//! `nelder-mead`: the Nelder–Mead simplex method on the scaled command z (a black-box
//! learner: it sees only the loss ‖e‖² of each throw).
//!
//! Reference: J. A. Nelder and R. Mead, *A simplex method for function minimization*,
//! The Computer Journal 7 (1965), with the standard coefficients of Lagarias et al.,
//! *Convergence properties of the Nelder–Mead simplex method in low dimensions*, SIAM J.
//! Optim. 9 (1998): reflection 1, expansion 2, contraction ½, shrink ½.
//!
//! One simplex per goal, started at the `model-inverse` command z₀ (the prior every
//! model-free learner starts from, [`ModelFreeLearner`]) and z₀ + step·eᵢ, i = 1…3. Every
//! point the method evaluates is one real throw; points outside F are projected onto it
//! by the learner machinery and the simplex keeps the projected point. Throw noise makes a
//! vertex's loss a single noisy draw, so when the simplex has shrunk below `min_size` it
//! restarts around its best vertex with the initial step \[ours: the usual restart for
//! noisy objectives\].

use serde::{Deserialize, Serialize};
use throwlab_agents::learners::SettingsError;
use throwlab_agents::learners::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use throwlab_agents::learners::registry::Settings;
use throwlab_agents::learners::settings::check_range;
use throwlab_agents::model::ModelParams;

/// Settings of `nelder-mead` (scaled command units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NelderMeadSettings {
    /// Edge of the initial simplex, in [1e-4, 0.5]. Default 0.01 (a few mm of apex, a few
    /// times the throw noise, as `secant-ilc`'s probe).
    pub step: f64,
    /// Expansion coefficient γ, in [1.05, 5]. Default 2.
    pub expansion: f64,
    /// Contraction coefficient ρ, in [0.05, 0.95]. Default 0.5.
    pub contraction: f64,
    /// Shrink coefficient σ, in [0.05, 0.95]. Default 0.5.
    pub shrink: f64,
    /// Largest vertex distance from the best vertex below which the simplex restarts, in
    /// [0, 0.1]. Default 2e-4.
    pub min_size: f64,
}

impl Default for NelderMeadSettings {
    fn default() -> Self {
        NelderMeadSettings {
            step: 0.01,
            expansion: 2.0,
            contraction: 0.5,
            shrink: 0.5,
            min_size: 2e-4,
        }
    }
}

impl Settings for NelderMeadSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check_range(l, "step", self.step, 1e-4, 0.5)?;
        check_range(l, "expansion", self.expansion, 1.05, 5.0)?;
        check_range(l, "contraction", self.contraction, 0.05, 0.95)?;
        check_range(l, "shrink", self.shrink, 0.05, 0.95)?;
        check_range(l, "min_size", self.min_size, 0.0, 0.1)
    }
}

type Z = [f64; 3];

/// What the point last asked for is.
#[derive(Debug, Clone, Copy)]
enum Pending {
    /// Vertex `i` of a new (or shrunk) simplex.
    Vertex(usize),
    /// The reflected point.
    Reflect,
    /// The expanded point, with the reflected point and its loss.
    Expand(Z, f64),
    /// A contracted point, with the loss it must beat.
    Contract(f64),
}

/// The Nelder–Mead method as an ask/tell minimiser on z.
#[derive(Debug, Clone)]
pub struct NelderMead {
    s: NelderMeadSettings,
    /// Vertices and their losses (NaN: not evaluated yet).
    simplex: [(Z, f64); 4],
    pending: Pending,
    /// The point last asked for.
    asked: Z,
}

fn lerp(a: &Z, b: &Z, t: f64) -> Z {
    std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
}

impl NelderMead {
    /// A simplex at `z0` and z0 + step·eᵢ.
    pub fn new(s: NelderMeadSettings, z0: Z) -> Self {
        let mut nm = NelderMead {
            s,
            simplex: [(z0, f64::NAN); 4],
            pending: Pending::Vertex(0),
            asked: z0,
        };
        nm.restart(z0);
        nm
    }

    fn restart(&mut self, center: Z) {
        for (i, v) in self.simplex.iter_mut().enumerate() {
            let mut z = center;
            if i > 0 {
                z[i - 1] += self.s.step;
            }
            *v = (z, f64::NAN);
        }
        self.pending = Pending::Vertex(0);
    }

    /// The best vertex so far.
    pub fn best(&self) -> Z {
        self.simplex
            .iter()
            .filter(|v| v.1.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(self.simplex[0].0, |v| v.0)
    }

    fn sort(&mut self) {
        self.simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    }

    fn centroid(&self) -> Z {
        std::array::from_fn(|i| self.simplex[..3].iter().map(|v| v.0[i]).sum::<f64>() / 3.0)
    }

    /// The next point of an iteration on the evaluated simplex: the reflection, or a
    /// restart when the simplex is too small.
    fn iterate(&mut self) -> Z {
        self.sort();
        let best = self.simplex[0].0;
        let size = self.simplex[1..]
            .iter()
            .map(|v| {
                v.0.iter()
                    .zip(&best)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max);
        if size < self.s.min_size {
            self.restart(best);
            return self.simplex[0].0;
        }
        self.pending = Pending::Reflect;
        lerp(&self.centroid(), &self.simplex[3].0, -1.0)
    }
}

impl BlackBox for NelderMead {
    fn ask(&mut self, _rng: &mut Rng) -> Z {
        self.asked = match self.pending {
            Pending::Vertex(i) => self.simplex[i].0,
            _ => self.asked,
        };
        self.asked
    }

    fn tell(&mut self, thrown: Z, loss: f64) {
        let c = self.centroid();
        let next = match self.pending {
            Pending::Vertex(i) => {
                self.simplex[i] = (thrown, loss);
                match self.simplex.iter().position(|v| v.1.is_nan()) {
                    Some(j) => {
                        self.pending = Pending::Vertex(j);
                        self.simplex[j].0
                    }
                    None => self.iterate(),
                }
            }
            Pending::Reflect => {
                let (f_best, f_second, f_worst) =
                    (self.simplex[0].1, self.simplex[2].1, self.simplex[3].1);
                if loss < f_best {
                    self.pending = Pending::Expand(thrown, loss);
                    lerp(&c, &thrown, self.s.expansion)
                } else if loss < f_second {
                    self.simplex[3] = (thrown, loss);
                    self.iterate()
                } else if loss < f_worst {
                    self.pending = Pending::Contract(loss);
                    lerp(&c, &thrown, self.s.contraction)
                } else {
                    self.pending = Pending::Contract(f_worst);
                    lerp(&c, &self.simplex[3].0, self.s.contraction)
                }
            }
            Pending::Expand(reflected, f_reflected) => {
                self.simplex[3] = if loss < f_reflected {
                    (thrown, loss)
                } else {
                    (reflected, f_reflected)
                };
                self.iterate()
            }
            Pending::Contract(to_beat) => {
                if loss < to_beat {
                    self.simplex[3] = (thrown, loss);
                    self.iterate()
                } else {
                    let best = self.simplex[0].0;
                    for v in &mut self.simplex[1..] {
                        *v = (lerp(&best, &v.0, self.s.shrink), f64::NAN);
                    }
                    self.pending = Pending::Vertex(1);
                    self.simplex[1].0
                }
            }
        };
        self.asked = next;
    }
}

/// The `nelder-mead` learner on the nominal model `params` with `settings`.
pub fn nelder_mead(
    name: &str,
    params: ModelParams,
    settings: NelderMeadSettings,
) -> ModelFreeLearner<NelderMead> {
    ModelFreeLearner::new(name, params, 0x4e4d, move |z0, _f: &Feasible| {
        NelderMead::new(settings, *z0)
    })
}
