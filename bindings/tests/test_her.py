"""Hindsight experience replay works on the goal-conditioned form (issue 25, part 4): SB3's
SAC with its unmodified ``HerReplayBuffer`` on ``ThrowGoalVecEnv`` (the recipe of
``bindings/hyperparams/sac_her.yml``: sac.yml's SAC, 16 gradient steps per 8 throws,
'future' relabelling, one throw per episode), trained briefly on random goals in G, throws
clearly better than the model alone.

The model-alone floor is ~54 mm over G (the ``model-inverse`` learner: 54.1 mm median on
the random-goal scenario; ``test_rl_learns.py``'s ``MODEL_FLOOR``). The budget here is
small (3,000 throws, ~2,000 of them learned from); a relabelling that gave wrong rewards
(``compute_reward`` disagreeing with the step's reward, goals in the wrong units) keeps
the median near or above the floor. Measured (2-core reference machine, training seed 0,
256 goals of seed 10000): see ``THRESHOLD``.
"""

from __future__ import annotations

import time

import numpy as np

import throwlab
from conftest import optional

#: The model-alone floor over G, m (model-inverse, random-goal scenario: 54.1 mm).
MODEL_FLOOR = 0.054
#: What "clearly below the floor" means here, m (measured: see the module doc).
THRESHOLD = 0.025
TRAINING_THROWS = 3_000
TRAINING_SEED = 0
EVAL_SEED = 10_000  # disjoint from the training env seeds (0..8)
EVAL_GOALS = 256


def test_sac_with_her_learns_below_the_model_floor() -> None:
    sb3 = optional("stable_baselines3")
    torch = optional("torch")
    from throwlab.sb3_goal import ThrowGoalVecEnv

    torch.set_num_threads(1)
    venv = ThrowGoalVecEnv(8, goals="random", max_throws=1)
    venv.seed(TRAINING_SEED)
    model = sb3.SAC(
        "MultiInputPolicy",
        venv,
        gamma=0.0,
        learning_rate=lambda progress: 1.07e-3 * progress,
        batch_size=512,
        buffer_size=TRAINING_THROWS,
        learning_starts=1_000,
        train_freq=1,
        gradient_steps=16,
        tau=0.01,
        target_entropy=-12.0,
        policy_kwargs={"net_arch": [256, 256]},
        replay_buffer_class=sb3.HerReplayBuffer,
        replay_buffer_kwargs={"goal_selection_strategy": "future", "n_sampled_goal": 4},
        seed=TRAINING_SEED,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=TRAINING_THROWS)
    wall = time.perf_counter() - t0

    evaluation = throwlab.ThrowGoalVectorEnv(EVAL_GOALS, goals="random", max_throws=1)
    obs, _ = evaluation.reset(seed=EVAL_SEED)
    action, _ = model.predict(obs, deterministic=True)
    _, _, _, _, info = evaluation.step(action)
    errors = np.where(info["measured"], info["error_m"], np.inf)
    median = float(np.median(errors))
    print(
        f"SAC+HER {TRAINING_THROWS} throws in {wall:.0f} s: median {1000 * median:.1f} mm, "
        f"p90 {1000 * np.percentile(errors, 90):.1f} mm, misses {np.mean(~np.isfinite(errors)):.3f}"
    )
    assert median < THRESHOLD < MODEL_FLOOR, f"median {1000 * median:.1f} mm"
    assert np.mean(np.isfinite(errors)) > 0.95
