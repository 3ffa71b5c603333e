"""RLlib: the throwlab environment registered with Ray Tune's registry, and PPO with a
stable-baselines3 recipe as a ``PPOConfig``: ``recipe="tuned"`` (the default,
:data:`PPO_TUNED_RECIPE`) is ``bindings/hyperparams/ppo.yml`` after its full-budget study
(a learning rate falling linearly from 2.37e-3 to 0 over the training budget, RLlib's
``lr`` schedule in timesteps, and log σ₀ = −2.4), ``recipe="hand"``
(:data:`PPO_RECIPE`) the hand recipe of issue 13 (trial 0 of every PPO study,
``bindings/hyperparams/ppo.yml.trials.csv``; a constant 1e-3, log σ₀ = −1).

```python
import ray
import throwlab.rllib

ray.init()                       # or ray.init(address="auto") on a cluster
config = throwlab.rllib.ppo_config(num_env_runners=2, seed=0, timesteps=200_000)  # registers the env
algo = config.build_algo()
while algo.train()["env_runners"]["num_env_steps_sampled_lifetime"] < 200_000:
    pass
policy = throwlab.rllib.Policy.from_algorithm(algo)   # greedy actions, SB3's predict()
obs, _ = throwlab.ThrowVectorEnv(512, goals="random", max_throws=1).reset(seed=30_000)
action, _ = policy.predict(obs, deterministic=True)
```

Or only the environment, for a recipe of one's own::

    throwlab.rllib.register()    # "throwlab/Throw-rllib-v0"
    PPOConfig().environment("throwlab/Throw-rllib-v0", env_config={"preset": "windy"})

The environment (:func:`make_env`) is :class:`throwlab.ThrowEnv` with the RL-ready
defaults of issue 13 (the ``rl`` action box, scaled observations, the ε reward) and the
recipe's task, :data:`ENV_DEFAULTS`: random goals in G, one throw per episode. RLlib's
``env_config`` overrides any of the thirteen environment keywords; any other key raises
:class:`throwlab.InvalidConfigError` naming it. With ``gym_env_vectorize_mode=
"vector_entry_point"`` (the recipe's) RLlib asks for ``num_envs`` environments at once
and gets the native :class:`throwlab.ThrowVectorEnv` (stepped in Rust, NEXT_STEP
autoreset as RLlib's env runners expect); otherwise one ``ThrowEnv`` per sub-environment.

Ray is imported by the functions of this module only when they run: ``import throwlab``
(and ``import throwlab.rllib``) work without it. Needs ``ray[rllib]`` and torch (pinned in
``bindings/requirements-ray.txt``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from ._native import InvalidConfigError
from ._options import MAX_NUM_ENVS, OPTION_NAMES, check_int
from ._ray import import_ray
from .env import ThrowEnv
from .vector import ThrowVectorEnv

__all__ = [
    "DEFAULT_ENV_ID",
    "ENV_DEFAULTS",
    "LEARNER_CLASS_NAME",
    "MODULE_CLASS_NAME",
    "PPO_RECIPE",
    "PPO_TUNED_RECIPE",
    "RECIPES",
    "Policy",
    "env_options",
    "learner_class",
    "make_env",
    "minibatch_rows",
    "module_class",
    "ppo_config",
    "register",
]

#: The name :func:`register` gives the environment by default.
DEFAULT_ENV_ID = "throwlab/Throw-rllib-v0"

#: The task of the recipe (the zoo files' ``throwlab/Throw-v0`` with ``max_throws: 1``):
#: random goals in G, one throw per episode. The rest are ``ThrowEnv``'s defaults.
ENV_DEFAULTS: dict[str, Any] = {"goals": "random", "max_throws": 1}

#: The SB3 PPO hand recipe of issue 13 (trial 0 of ``bindings/hyperparams/ppo.yml.trials.csv``;
#: ``ppo.yml`` itself until 2026-12-17) in SB3's names, with
#: SB3's defaults that the file leaves implicit (``ent_coef``, ``vf_coef``,
#: ``max_grad_norm``, ``clip_range_vf``); :func:`ppo_config` maps them onto RLlib's.
PPO_RECIPE: dict[str, Any] = {
    "n_envs": 16,
    "n_steps": 32,
    "batch_size": 256,
    "n_epochs": 10,
    "learning_rate": 1e-3,
    "gamma": 0.0,
    "gae_lambda": 1.0,
    "clip_range": 0.2,
    "clip_range_vf": None,
    "ent_coef": 0.0,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
    "log_std_init": -1.0,
    "net_arch": [64, 64],
}

#: ``bindings/hyperparams/ppo.yml`` (tuned at the full budget, 2026-12-17) in the same names:
#: the hand recipe with ``learning_rate: lin_0.00237`` (``lr_schedule`` "linear": from
#: 2.37e-3 at the first throw to 0 at the training budget) and ``log_std_init`` −2.4
#: (a test keeps it equal to the file).
PPO_TUNED_RECIPE: dict[str, Any] = {
    **PPO_RECIPE,
    "learning_rate": 2.37e-3,
    "lr_schedule": "linear",
    "log_std_init": -2.4,
}

#: The recipes :func:`ppo_config` knows, by name.
RECIPES: dict[str, dict[str, Any]] = {"tuned": PPO_TUNED_RECIPE, "hand": PPO_RECIPE}

#: The training budget a linear schedule falls to 0 at when none is given: ``ppo.yml``'s
#: ``n_timesteps``.
DEFAULT_TIMESTEPS = 200_000

#: The key of the RLModule's model config that holds the initial log σ (read by
#: :func:`module_class`'s setup; RLlib passes unknown keys through).
LOG_STD_INIT_KEY = "throwlab_log_std_init"

#: The recipe's RLModule class, an attribute of this module created on first access
#: (it subclasses RLlib's ``DefaultPPOTorchRLModule``, so it needs Ray).
MODULE_CLASS_NAME = "ThrowlabPPOTorchRLModule"

#: The recipe's Learner class (RLlib's ``PPOTorchLearner`` with SB3's per-minibatch
#: advantage normalisation), created on first access like the module class.
LEARNER_CLASS_NAME = "ThrowlabPPOTorchLearner"

_ENV_KEYS = frozenset(OPTION_NAMES)
# The key RLlib adds to env_config when it calls a vector entry point.
_NUM_ENVS = "num_envs"
# Sub-env seeds of one vector reset: env i of a reset with seed s gets s * _SEED_STRIDE + i.
_SEED_STRIDE = 2**32


def _ray(module: str) -> Any:
    """``ray.<module>``, imported when first needed (Ray is optional: ``import throwlab``
    and ``import throwlab.rllib`` work without it; a function that needs it raises
    :class:`throwlab.ThrowlabError` saying what to install)."""
    return import_ray(f"ray.{module}", "rllib")


class _RLlibVectorEnv(ThrowVectorEnv):
    """``ThrowVectorEnv`` whose integer reset seed ``s`` seeds env i with
    ``s * 2**32 + i`` instead of ``s + i``.

    RLlib seeds env runner ``w`` with ``seed + w``; with ``s + i`` the sub-environments of
    runners 1 and 2 would share all but one seed (the same goals and noise). The stride
    keeps every runner's envs distinct, and away from the small seeds the evaluations use.
    """

    def reset(
        self, *, seed: Any = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            base = check_int(seed, "seed", 0, 2**200)
            seed = [base * _SEED_STRIDE + i for i in range(self.num_envs)]
        return super().reset(seed=seed, options=options)


def env_options(env_config: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """:data:`ENV_DEFAULTS` overridden by ``env_config`` (RLlib's ``EnvContext`` or any
    mapping), without RLlib's ``num_envs``.

    Raises
    ------
    InvalidConfigError
        If ``env_config`` is not a mapping or holds a key that is not one of the
        environment keywords (``preset``, ``goals``, ``max_throws``, ...); the message
        names the keys.
    """
    if env_config is None:
        env_config = {}
    if not isinstance(env_config, Mapping):
        raise InvalidConfigError(
            f"env_config must be a mapping of ThrowEnv keywords, got {type(env_config).__name__}"
        )
    unknown = sorted(str(k) for k in set(env_config) - _ENV_KEYS - {_NUM_ENVS})
    if unknown:
        raise InvalidConfigError(
            f"unknown throwlab env_config key(s) {', '.join(map(repr, unknown))}; "
            f"the keys are {', '.join(sorted(_ENV_KEYS))}"
        )
    options = dict(ENV_DEFAULTS)
    options.update((k, v) for k, v in env_config.items() if k != _NUM_ENVS)
    return options


def make_env(env_config: Mapping[str, Any] | None = None) -> ThrowEnv | ThrowVectorEnv:
    """The environment creator :func:`register` registers.

    Parameters
    ----------
    env_config
        RLlib's ``env_config`` (an ``EnvContext``): any of ``ThrowEnv``'s keywords, over
        :data:`ENV_DEFAULTS`. RLlib's vector entry point adds ``num_envs``.

    Returns
    -------
    ThrowEnv or ThrowVectorEnv
        One ``ThrowEnv``; with ``num_envs`` a ``ThrowVectorEnv`` of that many (an integer
        reset seed ``s`` seeds env i with ``s * 2**32 + i``, so the envs of RLlib's env
        runners, seeded ``seed + runner index``, never share a seed).

    Raises
    ------
    InvalidConfigError
        For an unknown key (named in the message) or a bad value (as ``ThrowEnv`` raises
        it).
    """
    options = env_options(env_config)
    if env_config is not None and _NUM_ENVS in env_config:
        num_envs = check_int(env_config[_NUM_ENVS], "num_envs", 1, MAX_NUM_ENVS)
        return _RLlibVectorEnv(num_envs, **options)
    return ThrowEnv(**options)


def register(env_id: str = DEFAULT_ENV_ID) -> str:
    """Registers :func:`make_env` with ``ray.tune.registry.register_env`` as ``env_id``.

    Call it in the driver, before or after ``ray.init()`` (Ray sends the registry to the
    workers); then ``config.environment(env_id, env_config={...})``.

    Parameters
    ----------
    env_id
        The name the environment gets in Ray's registry.

    Returns
    -------
    str
        ``env_id``.

    Raises
    ------
    InvalidConfigError
        If ``env_id`` is not a non-empty string.
    """
    register_env = _ray("tune.registry").register_env

    if not isinstance(env_id, str) or not env_id:
        raise InvalidConfigError(f"env_id must be a non-empty string, got {env_id!r}")
    register_env(env_id, make_env)
    return env_id


def ppo_config(
    num_env_runners: int = 2,
    *,
    seed: int | None = None,
    env_config: Mapping[str, Any] | None = None,
    num_envs_per_env_runner: int | None = None,
    env_id: str = DEFAULT_ENV_ID,
    recipe: str = "tuned",
    timesteps: int = DEFAULT_TIMESTEPS,
) -> Any:
    """PPO with an SB3 recipe (:data:`RECIPES`: ``ppo.yml``'s tuned one by default, or the
    hand recipe) in RLlib's terms.

    The mapping (SB3 → RLlib, new API stack): ``n_envs × n_steps`` = 512 →
    ``train_batch_size_per_learner`` (16 envs over the runners, fragments of 32 throws),
    ``batch_size`` 256 throws → ``minibatch_size`` 512 rows (:func:`minibatch_rows`),
    ``n_epochs`` → ``num_epochs`` 10,
    ``learning_rate`` → ``lr`` (hand: 1e-3; tuned: the schedule ``[[0, 2.37e-3],
    [timesteps, 0]]``, SB3's ``lin_0.00237`` over ``timesteps`` throws), ``gamma`` 0, ``gae_lambda`` → ``lambda_`` 1,
    ``clip_range`` → ``clip_param`` 0.2, ``vf_coef`` → ``vf_loss_coeff`` 0.5,
    ``max_grad_norm`` → ``grad_clip`` 0.5 (global norm), ``ent_coef`` 0. Where RLlib's PPO
    differs from SB3's by default it is set to SB3's: no KL penalty
    (``use_kl_loss=False``), no clipping of the value loss (``vf_clip_param`` = inf;
    RLlib's 10 would cut the gradient of a value error above √10 ε), separate policy and
    value MLPs of 64-64 tanh units, a state-independent log σ starting at the recipe's
    ``log_std_init`` (hand −1, tuned −2.4) and SB3's orthogonal initialisation (gains √2, 0.01 for the mean,
    1 for the value) by the module class :func:`module_class`, and advantages
    standardised per minibatch over its throws by the learner class
    :func:`learner_class` (RLlib: over the whole batch, its masked bootstrap rows
    included). Left as RLlib does it: Adam's ε = 1e-8 (SB3: 1e-5).

    Parameters
    ----------
    num_env_runners
        Ray actors that sample (one CPU each); 0 samples in the driver.
    seed
        Seeds the env runners (runner w: ``seed + w``), their environments and torch;
        None: unseeded.
    env_config
        Environment keywords over :data:`ENV_DEFAULTS`; checked here by building one
        ``ThrowEnv``.
    num_envs_per_env_runner
        Environments per runner; default: the recipe's 16 split over the runners
        (``16 // num_env_runners``, at least 1).
    env_id
        The registry name (registered here with :func:`register`).
    recipe
        ``"tuned"`` (:data:`PPO_TUNED_RECIPE`) or ``"hand"`` (:data:`PPO_RECIPE`).
    timesteps
        The training budget in throws (env steps) that the tuned recipe's learning rate
        falls to 0 at (after it, 0); the hand recipe's is constant.

    Returns
    -------
    ray.rllib.algorithms.ppo.PPOConfig
        The recipe; ``.build_algo()`` trains it (``ray.init()`` first, or it starts a
        local Ray).

    Raises
    ------
    InvalidConfigError
        For a bad ``env_config`` (key or value), a negative ``num_env_runners``,
        ``num_envs_per_env_runner`` < 1, a seed outside [0, 2**31), an unknown
        ``recipe`` or ``timesteps`` < 1.
    """
    PPOConfig = _ray("rllib.algorithms.ppo").PPOConfig
    DefaultModelConfig = _ray("rllib.core.rl_module.default_model_config").DefaultModelConfig
    RLModuleSpec = _ray("rllib.core.rl_module.rl_module").RLModuleSpec

    if recipe not in RECIPES:
        raise InvalidConfigError(
            f"recipe must be one of {', '.join(map(repr, RECIPES))}, got {recipe!r}"
        )
    budget = check_int(timesteps, "timesteps", 1, 10**12)
    runners = check_int(num_env_runners, "num_env_runners", 0, 1024)
    if num_envs_per_env_runner is None:
        per_runner = max(1, PPO_RECIPE["n_envs"] // max(1, runners))
    else:
        per_runner = check_int(
            num_envs_per_env_runner, "num_envs_per_env_runner", 1, MAX_NUM_ENVS
        )
    if seed is not None:
        seed = check_int(seed, "seed", 0, 2**31 - 1)
    env_cfg = dict(env_config) if env_config is not None else {}
    if _NUM_ENVS in env_cfg:
        raise InvalidConfigError(
            "env_config must not hold 'num_envs': use num_envs_per_env_runner"
        )
    probe = make_env(env_cfg)  # bad keys and values fail here, not in a Ray actor
    max_throws = int(probe.config["max_throws"])
    probe.close()
    register(env_id)

    r = RECIPES[recipe]
    hidden = list(r["net_arch"])
    lr: float | list[list[float]] = r["learning_rate"]
    if r.get("lr_schedule") == "linear":
        lr = [[0, r["learning_rate"]], [budget, 0.0]]
    model_config = dataclasses.asdict(
        DefaultModelConfig(
            fcnet_hiddens=hidden,
            fcnet_activation="tanh",
            vf_share_layers=False,
            free_log_std=True,
        )
    )
    model_config[LOG_STD_INIT_KEY] = float(r["log_std_init"])
    config = (
        PPOConfig()
        .environment(env_id, env_config=env_cfg)
        .framework("torch")
        .env_runners(
            num_env_runners=runners,
            num_envs_per_env_runner=per_runner,
            gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT,
            rollout_fragment_length="auto",
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0, learner_class=learner_class())
        .training(
            train_batch_size_per_learner=r["n_envs"] * r["n_steps"],
            minibatch_size=minibatch_rows(r["batch_size"], max_throws),
            num_epochs=r["n_epochs"],
            lr=lr,
            gamma=r["gamma"],
            lambda_=r["gae_lambda"],
            clip_param=r["clip_range"],
            vf_clip_param=math.inf,
            vf_loss_coeff=r["vf_coef"],
            entropy_coeff=r["ent_coef"],
            use_kl_loss=False,
            kl_coeff=0.0,
            grad_clip=r["max_grad_norm"],
            grad_clip_by="global_norm",
        )
        .rl_module(
            rl_module_spec=RLModuleSpec(
                module_class=module_class(),
                model_config=model_config,
            )
        )
        .debugging(seed=seed)
    )
    return config


def minibatch_rows(samples: int, max_throws: int) -> int:
    """RLlib's ``minibatch_size`` (rows) for minibatches of ``samples`` throws.

    RLlib's PPO learner appends one artificial, loss-masked step to every episode (for
    the value bootstrap), so a batch of episodes of ``max_throws`` throws has
    ``1 + 1 / max_throws`` rows per throw: twice as many with one throw per episode. SB3's
    ``batch_size`` counts throws, so the recipe's 256 become 512 rows (two minibatches of
    about 256 throws per epoch, as in SB3).

    Parameters
    ----------
    samples
        Throws per minibatch (SB3's ``batch_size``).
    max_throws
        Throws per episode.

    Returns
    -------
    int
        Rows per minibatch.
    """
    return samples + -(-samples // max_throws)


_module_class_cache: list[type[Any]] = []


def module_class() -> type[Any]:
    """The recipe's RLModule class, :data:`MODULE_CLASS_NAME`, built on the first call
    (it subclasses RLlib's ``DefaultPPOTorchRLModule``, so it needs Ray and torch).

    RLlib's default PPO module with SB3's initialisation (``ortho_init``): orthogonal
    weights with gain √2 in the hidden layers, 0.01 for the action mean and 1 for the
    value, zero biases, and a free (state-independent) log σ starting at the recipe's
    ``log_std_init`` (the model config's :data:`LOG_STD_INIT_KEY`; without it the hand
    recipe's −1).

    Returns
    -------
    type
        The ``RLModule`` subclass, also the attribute ``throwlab.rllib.<MODULE_CLASS_NAME>``
        (so that Ray's workers find it by name).
    """
    if not _module_class_cache:
        base = _ray("rllib.algorithms.ppo.torch.default_ppo_torch_rl_module")
        cls = type(
            MODULE_CLASS_NAME,
            (base.DefaultPPOTorchRLModule,),
            {"setup": _module_setup, "__module__": __name__, "__doc__": module_class.__doc__},
        )
        _module_class_cache.append(cls)
    return _module_class_cache[0]


def _module_setup(self: Any) -> None:
    """``setup`` of :func:`module_class`: RLlib's, then SB3's initialisation."""
    import torch

    super(module_class(), self).setup()
    with torch.no_grad():
        _orthogonal(self.encoder, math.sqrt(2.0), None)
        _orthogonal(self.pi, math.sqrt(2.0), 0.01)
        if hasattr(self, "vf"):  # not in the env runners' inference-only module
            _orthogonal(self.vf, math.sqrt(2.0), 1.0)
        log_std = getattr(self.pi, "log_std", None)
        if log_std is not None:
            config = self.model_config if isinstance(self.model_config, dict) else {}
            log_std.fill_(float(config.get(LOG_STD_INIT_KEY, PPO_RECIPE["log_std_init"])))


_learner_class_cache: list[type[Any]] = []


def learner_class() -> type[Any]:
    """The recipe's learner class, :data:`LEARNER_CLASS_NAME`, built on the first call (it
    subclasses RLlib's ``PPOTorchLearner``, so it needs Ray and torch).

    RLlib's PPO learner with SB3's advantage normalisation: the advantages are
    standardised per minibatch, over the throws of the minibatch only. RLlib's own
    standardises once over the whole train batch, the loss-masked bootstrap rows it
    appends to every episode included: half the rows with one throw per episode, whose
    "advantage" −V(s) shifts the real ones by about half the mean reward.

    Returns
    -------
    type
        The ``Learner`` subclass, also the attribute
        ``throwlab.rllib.<LEARNER_CLASS_NAME>``.
    """
    if not _learner_class_cache:
        base = _ray("rllib.algorithms.ppo.torch.ppo_torch_learner")
        cls = type(
            LEARNER_CLASS_NAME,
            (base.PPOTorchLearner,),
            {
                "compute_loss_for_module": _learner_loss,
                "__module__": __name__,
                "__doc__": learner_class.__doc__,
            },
        )
        _learner_class_cache.append(cls)
    return _learner_class_cache[0]


def _learner_loss(
    self: Any, *, module_id: Any, config: Any, batch: Any, fwd_out: Any
) -> Any:
    """``compute_loss_for_module`` of :func:`learner_class`: RLlib's PPO loss on the
    minibatch with its advantages standardised over its unmasked rows (SB3's
    ``normalize_advantage``)."""
    advantages = _ray("rllib.evaluation.postprocessing").Postprocessing.ADVANTAGES
    loss_mask = _ray("rllib.core.columns").Columns.LOSS_MASK

    adv = batch[advantages]
    mask = batch[loss_mask] if loss_mask in batch else None
    real = adv if mask is None else adv[mask]
    if real.numel() > 1:
        batch = dict(batch)
        batch[advantages] = (adv - real.mean()) / (real.std() + 1e-8)
    return super(learner_class(), self).compute_loss_for_module(
        module_id=module_id, config=config, batch=batch, fwd_out=fwd_out
    )


def _orthogonal(net: Any, gain: float, last_gain: float | None) -> None:
    """Orthogonal weights (``gain``; the last linear layer ``last_gain`` if given) and
    zero biases for every linear layer of the torch module ``net``."""
    import torch

    layers = [m for m in net.modules() if isinstance(m, torch.nn.Linear)]
    for i, layer in enumerate(layers):
        g = last_gain if last_gain is not None and i == len(layers) - 1 else gain
        torch.nn.init.orthogonal_(layer.weight, gain=g)
        if layer.bias is not None:
            torch.nn.init.zeros_(layer.bias)


def __getattr__(name: str) -> Any:
    # PEP 562: the module class is created on first access (it needs Ray), and is found
    # by name when Ray unpickles the recipe in an env runner.
    if name == MODULE_CLASS_NAME:
        return module_class()
    if name == LEARNER_CLASS_NAME:
        return learner_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class Policy:
    """Greedy (deterministic) actions of a trained RLlib module, with SB3's ``predict``
    signature so evaluations written for SB3 models (``sb3_zoo.evaluate``) take it.

    Parameters
    ----------
    module
        An RLlib torch ``RLModule`` with a diagonal-Gaussian policy (the recipe's).
    """

    def __init__(self, module: Any) -> None:
        self.module = module

    @classmethod
    def from_algorithm(cls, algo: Any) -> Policy:
        """The policy of the RLlib ``Algorithm`` ``algo`` (its default module)."""
        return cls(algo.get_module())

    def predict(
        self, observation: NDArray[np.floating[Any]], deterministic: bool = True
    ) -> tuple[NDArray[np.float32], None]:
        """Actions for a batch of observations (or one), clipped to [-1, 1] as RLlib's env
        runner clips them.

        Parameters
        ----------
        observation
            ``(n, 8)`` or ``(8,)`` observations.
        deterministic
            Must be True: the action is the mean of the Gaussian.

        Returns
        -------
        tuple
            The ``(n, 3)`` (or ``(3,)``) float32 actions and None (SB3's state).
        """
        import torch

        if not deterministic:
            raise ValueError("Policy.predict gives greedy actions only (deterministic=True)")
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        batch = torch.from_numpy(np.atleast_2d(obs))
        with torch.no_grad():
            out = self.module.forward_inference({"obs": batch})
        inputs = out["action_dist_inputs"].numpy()
        dim = inputs.shape[-1] // 2  # [mean, log_std] of the diagonal Gaussian
        action = np.clip(inputs[:, :dim], -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), None
