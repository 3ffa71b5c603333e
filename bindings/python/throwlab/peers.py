"""The optimisers users try first, as learners (issue 23 part 5): ask/tell optimisers from
pycma, nevergrad, Optuna and scikit-optimize behind the Python learner protocol
(:mod:`throwlab.byo`), on the same terms as the Rust black-box learners (``spsa``,
``fdsa``, ``cmaes``, ``cem``, ``pgpe``; ``throwlab_agents::learners::common``):

- one optimiser per goal, made when the goal is first proposed for and resumed when it
  comes back, searching the offset x = z − z₀ of the scaled command
  z = (α/4000, β/(τmax/I), θs/(π/2)) from the goal's prior z₀, the ``model-inverse``
  command (:class:`throwlab._native.CommandSpace`, from Rust);
- every point asked for is projected onto the feasible set F inside h_M (in Rust) and
  that projection is thrown; optimisers that accept a repaired point (pycma) are told it,
  the others are told the loss of the point they asked for;
- loss ‖e‖² in m², ``FAILED_LOSS`` = (0.5 m)² for a throw without measurement (Rust's
  ``loss_of``);
- seeded: each optimiser's generator is seeded from the episode seed and the goal's
  number in the episode, so an episode is a pure function of (settings, seed).

Needs the optional extra ``peers`` (``pip install ./bindings[peers]``; pinned in
``bindings/requirements-peers.txt``). Each peer is imported when it is first built.
``bindings/examples/peers_compare.py`` tunes and ranks them (``docs/leaderboard-peers``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from . import _native
from ._native import InvalidConfigError

__all__ = [
    "FAILED_LOSS",
    "PEERS",
    "AskTell",
    "AskTellLearner",
    "CmaOptimizer",
    "NevergradOptimizer",
    "OptunaOptimizer",
    "SkoptOptimizer",
    "make_peer",
]

#: Loss of a throw without measurement, m² (Rust's ``FAILED_LOSS``).
FAILED_LOSS: float = _native.FAILED_LOSS

Vector = NDArray[np.float64]


class AskTell(Protocol):
    """An ask/tell minimiser of the offset x ∈ R³ from the prior (scaled units)."""

    def ask(self) -> Vector: ...

    def tell(self, asked: Vector, thrown: Vector, loss: float) -> None:
        """The loss of the point last asked for; ``thrown`` is the offset that was thrown
        (the asked point projected onto F)."""


def _seed(seed: int, slot: int, salt: int) -> int:
    """A 31-bit seed from the episode seed, the goal's slot and a per-peer salt."""
    h = (seed * 0x9E3779B1 + slot * 0x85EBCA77 + salt * 0xC2B2AE3D) % (2**31 - 1)
    return h + 1


class AskTellLearner:
    """A learner (the :mod:`throwlab.byo` protocol) of one :class:`AskTell` optimiser per
    goal, made by ``make(seed)`` with a seed derived from the episode's; see the module
    doc for the command space and the loss."""

    #: They see only the loss ‖e‖² (SPEC §10).
    learner_class = "black-box"

    def __init__(self, name: str, make: Callable[[int], AskTell], salt: int = 0) -> None:
        self.name = name
        self._make = make
        self._salt = salt
        self._space = _native.CommandSpace()
        self._seed = 0
        self._slots: dict[tuple[float, float], tuple[AskTell, Vector]] = {}
        self._pending: tuple[AskTell, Vector, Vector] | None = None

    def reset(self, seed: int) -> None:
        self._seed = seed
        self._slots = {}
        self._pending = None

    def propose(self, goal: tuple[float, float], observation: Any, throw_index: int) -> Any:
        key = (float(goal[0]), float(goal[1]))
        if key not in self._slots:
            z0 = np.array(self._space.prior_z(key))
            self._slots[key] = (self._make(_seed(self._seed, len(self._slots), self._salt)), z0)
        opt, z0 = self._slots[key]
        asked = np.asarray(opt.ask(), dtype=np.float64).reshape(3)
        z = z0 + np.where(np.isfinite(asked), asked, 0.0)
        thrown = np.array(self._space.project((float(z[0]), float(z[1]), float(z[2]))))
        self._pending = (opt, asked, thrown - z0)
        return self._space.command((float(thrown[0]), float(thrown[1]), float(thrown[2])))

    def learn(
        self,
        goal: tuple[float, float],
        command: Any,
        measured_apex: tuple[float, float] | None,
        throw_index: int,
    ) -> None:
        if self._pending is None:
            return
        opt, asked, thrown = self._pending
        self._pending = None
        opt.tell(asked, thrown, self._space.loss((goal[0], goal[1]), measured_apex))


class CmaOptimizer:
    """pycma's ``CMAEvolutionStrategy`` from x = 0 with step ``sigma0`` (scaled units) and
    population ``popsize`` (None: Hansen's 4 + ⌊3 ln n⌋ = 7); a generation is told when all
    its λ throws are in, with the repaired (thrown) points."""

    def __init__(self, sigma0: float, seed: int, popsize: int | None = None) -> None:
        import cma  # type: ignore[import-untyped, import-not-found, unused-ignore]

        opts: dict[str, Any] = {"seed": seed, "verbose": -9}
        if popsize is not None:
            opts["popsize"] = popsize
        self.es = cma.CMAEvolutionStrategy(np.zeros(3), sigma0, inopts=opts)
        self._queue: list[Vector] = []
        self._x: list[Vector] = []
        self._f: list[float] = []

    def ask(self) -> Vector:
        if not self._queue:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self._queue = [np.asarray(x, dtype=np.float64) for x in self.es.ask()]
        return self._queue.pop(0)

    def tell(self, asked: Vector, thrown: Vector, loss: float) -> None:
        self._x.append(thrown)
        self._f.append(loss)
        if len(self._x) == self.es.popsize:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self.es.tell(self._x, self._f)
            self._x, self._f = [], []


def _daemon_recast_threads() -> None:
    """Makes nevergrad's recast optimisers' threads (``recaster._MessagingThread``: scipy
    or pycma run in a thread, fed by ask/tell) daemons, so that a learner left with some
    at the end of a run does not keep the interpreter from exiting (nevergrad stops them
    only when their optimiser is collected)."""
    from nevergrad.optimization import recaster  # type: ignore[import-untyped, import-not-found, unused-ignore]

    cls: Any = recaster._MessagingThread
    if getattr(cls, "_throwlab_daemon", False):
        return
    original = cls.__init__

    def init(self: Any, *args: Any, **kwargs: Any) -> None:
        original(self, *args, **kwargs)
        self.daemon = True

    cls.__init__ = init
    cls._throwlab_daemon = True


class NevergradOptimizer:
    """nevergrad's ``optimizer`` (default ``NGOpt``, its algorithm selector) on the box
    x ∈ [−width, width]³ with initial mutation step ``sigma`` (None: nevergrad's default
    for the box, width / 3, the box spanning 6 σ), budget ``budget`` throws (the
    selector's input), one worker, and the function declared noisy
    (``parametrization.function.deterministic = False``: a throw is). With that NGOpt
    1.0.12 selects, for 3 dimensions and 400 throws, a chain of a portfolio (DiagonalCMA,
    PSO, GeneticDE) for half the budget, then OptimisticNoisyOnePlusOne; declared
    deterministic it would select a MetaModel over CmaFmin2, which fails with numpy 2.4
    (``float`` of a 1-element array, in
    ``nevergrad.optimization.metamodel``)."""

    def __init__(
        self,
        width: float,
        seed: int,
        budget: int = 400,
        sigma: float | None = None,
        optimizer: str = "NGOpt",
    ) -> None:
        import nevergrad as ng  # type: ignore[import-untyped, import-not-found, unused-ignore]

        _daemon_recast_threads()
        param = ng.p.Array(init=np.zeros(3), lower=-width, upper=width)
        param.function.deterministic = False
        if sigma is not None:
            param.set_mutation(sigma=sigma)
        param.random_state = np.random.RandomState(seed)
        self.opt = ng.optimizers.registry[optimizer](
            parametrization=param, budget=budget, num_workers=1
        )
        self._candidate: Any = None

    def ask(self) -> Vector:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._candidate = self.opt.ask()
        return np.asarray(self._candidate.value, dtype=np.float64)

    def tell(self, asked: Vector, thrown: Vector, loss: float) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.opt.tell(self._candidate, loss)

    def selected(self) -> str:
        """The algorithm NGOpt selected (its name)."""
        inner = getattr(self.opt, "optim", None)
        return type(inner).__name__ if inner is not None else type(self.opt).__name__


class OptunaOptimizer:
    """An Optuna study (ask/tell) over x ∈ [−width, width]³: ``sampler="tpe"``
    (``TPESampler``, multivariate, ``n_startup_trials`` random trials first, Optuna's
    default 10) or ``"cmaes"`` (``CmaEsSampler`` from x0 = 0 with ``sigma0``; Optuna's
    CMA-ES works on the box mapped to [0, 1]³, so ``sigma0`` is in box units: the step in x
    is ``sigma0`` × 2 ``width``); the prior x = 0 is enqueued as the first trial of both."""

    def __init__(
        self,
        sampler: str,
        width: float,
        seed: int,
        sigma0: float | None = None,
        n_startup_trials: int = 10,
    ) -> None:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self._names = ("x_alpha", "x_beta", "x_theta_s")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ExperimentalWarning of multivariate TPE
            if sampler == "tpe":
                s: Any = optuna.samplers.TPESampler(
                    seed=seed, multivariate=True, n_startup_trials=n_startup_trials
                )
            elif sampler == "cmaes":
                s = optuna.samplers.CmaEsSampler(
                    x0={n: 0.0 for n in self._names}, sigma0=sigma0, seed=seed
                )
            else:
                raise InvalidConfigError(f"sampler = {sampler!r}; use 'tpe' or 'cmaes'")
            self.study = optuna.create_study(sampler=s)
        # The first trial is the prior (x = 0), as the other peers start there (the
        # CmaEsSampler's first trial would be drawn by its independent sampler).
        self.study.enqueue_trial({n: 0.0 for n in self._names})
        self.width = width
        self._trial: Any = None

    def ask(self) -> Vector:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._trial = self.study.ask()
            x = [self._trial.suggest_float(n, -self.width, self.width) for n in self._names]
        return np.asarray(x, dtype=np.float64)

    def tell(self, asked: Vector, thrown: Vector, loss: float) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.study.tell(self._trial, loss)


class SkoptOptimizer:
    """scikit-optimize's GP Bayesian optimisation (``Optimizer``, ``base_estimator="GP"``,
    expected improvement, ``acq_optimizer="sampling"`` over 2000 points, one BLAS thread)
    over x ∈ [−width, width]³ for ``calls`` throws (the prior x = 0 first, then
    ``initial_points`` random points, then the GP's proposals); after them it keeps
    throwing its best point (lowest loss seen). The GP refit costs about 0.1-0.5 s per call
    here (growing with the calls told), so the budget is censored at ``calls`` (30 by
    default; ``peers_compare.py`` uses 60, the issue author's budget, about 17 s per
    400-throw ``budget`` episode on this machine's 2 shared cores) and said so."""

    def __init__(self, width: float, seed: int, calls: int = 30, initial_points: int = 8) -> None:
        import skopt  # type: ignore[import-untyped, import-not-found, unused-ignore]

        self.opt = skopt.Optimizer(
            [(-width, width)] * 3,
            base_estimator="GP",
            n_initial_points=initial_points,
            acq_func="EI",
            acq_optimizer="sampling",
            acq_optimizer_kwargs={"n_points": 2000},
            random_state=seed,
        )
        self.calls = calls
        self.told = 0
        self.best: tuple[float, Vector] = (math.inf, np.zeros(3))

    def ask(self) -> Vector:
        if self.told >= self.calls:
            return self.best[1]
        if self.told == 0:
            return np.zeros(3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return np.asarray(self.opt.ask(), dtype=np.float64)

    def tell(self, asked: Vector, thrown: Vector, loss: float) -> None:
        if self.told >= self.calls:
            return
        self.told += 1
        if loss < self.best[0]:
            self.best = (loss, np.asarray(asked, dtype=np.float64))
        from threadpoolctl import threadpool_limits  # type: ignore[import-untyped, import-not-found, unused-ignore]

        with warnings.catch_warnings(), threadpool_limits(1):
            warnings.simplefilter("ignore")
            self.opt.tell([float(v) for v in asked], float(loss), fit=self.told < self.calls)


def _cma(s: Mapping[str, Any]) -> Callable[[int], AskTell]:
    popsize = s.get("popsize")
    return lambda seed: CmaOptimizer(
        float(s["sigma0"]), seed, None if popsize is None else int(popsize)
    )


def _ng(s: Mapping[str, Any]) -> Callable[[int], AskTell]:
    sigma = s.get("sigma")
    return lambda seed: NevergradOptimizer(
        float(s["width"]),
        seed,
        budget=int(s.get("budget", 400)),
        sigma=None if sigma is None else float(sigma),
    )


def _tpe(s: Mapping[str, Any]) -> Callable[[int], AskTell]:
    return lambda seed: OptunaOptimizer(
        "tpe", float(s["width"]), seed, n_startup_trials=int(s.get("n_startup_trials", 10))
    )


def _optuna_cma(s: Mapping[str, Any]) -> Callable[[int], AskTell]:
    return lambda seed: OptunaOptimizer("cmaes", float(s["width"]), seed, float(s["sigma0"]))


def _skopt(s: Mapping[str, Any]) -> Callable[[int], AskTell]:
    return lambda seed: SkoptOptimizer(float(s["width"]), seed, int(s.get("calls", 60)))


#: The peers: name -> (builder of an optimiser factory from settings, default settings,
#: salt of its seeds). The defaults are what ``bindings/examples/peers_compare.py`` chose
#: on ``budget``, tuning seeds 1000-1031 (skopt-gp: 1000-1007), for its main knob
#: (``docs/leaderboard-peers/README.md``; NGOpt's tuned declared budget of 100 stays an
#: optional setting).
PEERS: dict[str, tuple[Callable[[Mapping[str, Any]], Callable[[int], AskTell]], dict[str, Any], int]] = {
    "pycma": (_cma, {"sigma0": 0.08}, 1),
    "nevergrad-ngopt": (_ng, {"width": 0.000625}, 2),
    "optuna-tpe": (_tpe, {"width": 0.2}, 3),
    "optuna-cmaes": (_optuna_cma, {"width": 0.2, "sigma0": 0.2}, 4),
    "skopt-gp": (_skopt, {"width": 0.32, "calls": 60}, 5),
}


#: Settings a peer takes beside its defaults (None or absent: the package's default).
OPTIONAL_SETTINGS: dict[str, tuple[str, ...]] = {
    "pycma": ("popsize",),
    "nevergrad-ngopt": ("sigma", "budget"),
    "optuna-tpe": ("n_startup_trials",),
}


def make_peer(name: str, settings: Mapping[str, Any] | None = None) -> AskTellLearner:
    """The peer ``name`` (one of :data:`PEERS`) as a learner, with ``settings`` over its
    defaults; an unknown name or setting raises :class:`throwlab.InvalidConfigError`."""
    if name not in PEERS:
        raise InvalidConfigError(f"unknown peer `{name}`: use one of {', '.join(PEERS)}")
    build, defaults, salt = PEERS[name]
    merged = dict(defaults)
    for key, value in (settings or {}).items():
        if key not in defaults and key not in OPTIONAL_SETTINGS.get(name, ()):
            raise InvalidConfigError(f"peer `{name}` has no setting `{key}`")
        merged[key] = value
    return AskTellLearner(name, build(merged), salt)
