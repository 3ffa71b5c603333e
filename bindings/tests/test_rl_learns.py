"""Reinforcement learning learns on the default environment (issue 13, part 5): SB3 PPO,
trained briefly on random goals in G with the RL-ready defaults (the ``rl`` action box,
scaled observations, the ε reward), throws clearly better than the model alone.

The model-alone floor is ~54 mm over G (the ``model-inverse`` learner, the committed
leaderboard: 54.1 mm median on the random-goal scenario since issue #10 shrank G; 36.4 mm
on SPEC §7's larger G before). A regression in the RL interface (a box that clips into a
corner, an observation or reward scale that stalls learning) sends the median error back
to 50–300 mm. Measured with this recipe (2-core reference machine, 60,000 training
throws; evaluation on 256 goals of other seeds): seed 0 median 6.1 mm, p90 10.4 mm, no
misses, no command outside h_M, 14 s of training (today's G); before issue #10, 16.0 /
10.2 / 9.3 mm for training seeds 0 / 1 / 2, p90 25 / 21 / 21 mm; the
former forms (``action_box="wide", observation="raw", reward="metres"``) gave 223 mm with
10 % misses after 30,000 throws where the defaults gave 21 mm. The recipe [ours]: γ = 0
(one throw is a contextual bandit, SPEC §10), ``log_std_init = −1`` (issue 13), one throw
per episode, learning rate 1e-3 and 32-step rollouts of 16 envs (tuned on training seed 0
only, by 30,000-throw probes: 14 mm vs 21 mm with SB3's 3e-4 and 64 steps).
"""

from __future__ import annotations

import time

import numpy as np

import throwlab
from conftest import optional, sb3_vec_env

#: The model-alone floor over G, m (model-inverse, random-goal scenario: 54.1 mm).
MODEL_FLOOR = 0.054
#: What "clearly below the floor" means here, m: measured 6.1 mm for this seed (16 mm on
#: SPEC §7's larger G, before issue #10).
THRESHOLD = 0.025
TRAINING_THROWS = 60_000
TRAINING_SEED = 0
EVAL_SEED = 10_000  # disjoint from the training seed's env seeds (0..16)
EVAL_GOALS = 256


def test_sb3_ppo_learns_below_the_model_floor_in_a_minute() -> None:
    sb3 = optional("stable_baselines3")
    torch = optional("torch")
    ThrowVecEnv = sb3_vec_env()
    torch.set_num_threads(1)
    venv = ThrowVecEnv(num_envs=16, goals="random", max_throws=1)
    t0 = time.perf_counter()
    model = sb3.PPO(
        "MlpPolicy",
        venv,
        gamma=0.0,
        gae_lambda=1.0,
        n_steps=32,
        batch_size=256,
        n_epochs=10,
        learning_rate=1e-3,
        seed=TRAINING_SEED,
        device="cpu",
        policy_kwargs={"log_std_init": -1.0},
    ).learn(total_timesteps=TRAINING_THROWS)
    wall = time.perf_counter() - t0

    # Deterministic evaluation throws on goals of other seeds.
    evaluation = throwlab.ThrowVectorEnv(EVAL_GOALS, goals="random", max_throws=1)
    obs, _ = evaluation.reset(seed=EVAL_SEED)
    action, _ = model.predict(obs, deterministic=True)
    _, _, _, _, info = evaluation.step(action)
    errors = np.where(info["measured"], info["error_m"], np.inf)
    outside = float(np.mean(info["outside_actuator_region"]))
    median = float(np.median(errors))
    print(
        f"PPO {TRAINING_THROWS} throws in {wall:.0f} s: median {1000 * median:.1f} mm, "
        f"p90 {1000 * np.percentile(errors, 90):.1f} mm, misses {np.mean(~np.isfinite(errors)):.3f}, "
        f"outside h_M {outside:.3f}"
    )
    assert median < THRESHOLD < MODEL_FLOOR, f"median {1000 * median:.1f} mm"
    assert np.mean(np.isfinite(errors)) > 0.95
    # and it learned to throw inside the actuator region (measured: all 256 commands)
    assert outside < 0.05, outside
