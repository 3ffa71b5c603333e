"""The goal-conditioned form (SPEC §7, issue 25): ``throwlab/ThrowGoal-v0``,
``ThrowGoalVectorEnv`` and ``sb3_goal.ThrowGoalVecEnv`` in Gymnasium-Robotics' ``GoalEnv``
convention. ``compute_reward`` is the step's reward (batched and one by one, throws
without measurement included) and Throw-v0's reward; relabelling with the achieved goal
gives the best reward; the forms agree bit for bit; bad goals are typed errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import throwlab
from throwlab import NO_MEASUREMENT_GOAL, InvalidGoalError, ThrowGoalEnv, ThrowGoalVectorEnv
from conftest import optional, random_actions

KEYS = ("observation", "achieved_goal", "desired_goal")


def rollout(
    env: ThrowGoalEnv, flat: throwlab.ThrowEnv, rng: np.random.Generator, steps: int
) -> dict[str, np.ndarray]:
    """``steps`` random throws on the goal env and on Throw-v0 with the same seed; checks
    each step and returns the transitions (achieved, desired before the step, rewards)."""
    obs, _ = env.reset(seed=7)
    fobs, _ = flat.reset(seed=7)
    achieved, desired, rewards, flat_rewards = [], [], [], []
    for _ in range(steps):
        a = random_actions(rng, (3,))
        nobs, r, term, trunc, info = env.step(a)
        fobs_next, fr, fterm, ftrunc, finfo = flat.step(a)
        assert isinstance(r, float) and (term, trunc) == (fterm, ftrunc)
        assert info["error_m"] == finfo["error_m"]
        np.testing.assert_array_equal(nobs["observation"], fobs_next[2:])
        # one by one: the step's reward is compute_reward(next achieved, desired shown before)
        assert r == env.compute_reward(nobs["achieved_goal"], obs["desired_goal"], info)
        achieved.append(nobs["achieved_goal"])
        desired.append(obs["desired_goal"])
        rewards.append(r)
        flat_rewards.append(float(fr))
        obs = nobs
        if term or trunc:
            obs, _ = env.reset()
            flat.reset()
    return {
        "achieved": np.array(achieved),
        "desired": np.array(desired),
        "rewards": np.array(rewards),
        "flat_rewards": np.array(flat_rewards),
    }


@pytest.mark.parametrize(
    "options",
    [{}, {"observation": "raw"}, {"reward": "metres"}, {"reward_clip": 7.0, "max_throws": 5}],
    ids=["default", "raw", "metres", "clip7"],
)
def test_compute_reward_equals_the_step_reward_and_throw_v0s(
    rng: np.random.Generator, options: dict[str, object]
) -> None:
    opts = {"goals": "random", "max_throws": 4, **options}
    env = ThrowGoalEnv(**opts)  # type: ignore[arg-type]
    flat = throwlab.ThrowEnv(**opts)  # type: ignore[arg-type]
    t = rollout(env, flat, rng, 1000)
    # batched over the 1000 throws, and over a (10, 100) leading shape: bit for bit
    batch = env.compute_reward(t["achieved"], t["desired"], [{}] * 1000)
    assert batch.shape == (1000,) and batch.dtype == np.float64
    np.testing.assert_array_equal(batch, t["rewards"])
    grid = env.compute_reward(
        t["achieved"].reshape(10, 100, 2), t["desired"].reshape(10, 100, 2), None
    )
    np.testing.assert_array_equal(grid.ravel(), t["rewards"])
    # Throw-v0's reward (Rust): equal up to the rounding of the scaled goals' round trip
    np.testing.assert_allclose(t["rewards"], t["flat_rewards"], rtol=0, atol=1e-9)
    if options.get("observation") == "raw":
        np.testing.assert_array_equal(t["rewards"], t["flat_rewards"])
    # throws without measurement are in the sample and get the floor
    missed = np.all(t["achieved"] == NO_MEASUREMENT_GOAL, axis=1)
    floor = throwlab.NO_MEASUREMENT_REWARD if options.get("reward") == "metres" else -float(
        options.get("reward_clip", throwlab.REWARD_CLIP)  # type: ignore[arg-type]
    )
    assert 20 < missed.sum() < 500, missed.sum()
    assert np.all(t["rewards"][missed] == floor)
    assert env.goal_reward.floor == floor


def test_relabelling_with_the_achieved_goal_gives_the_best_reward(
    rng: np.random.Generator,
) -> None:
    env = ThrowGoalEnv(goals="random", max_throws=8)
    t = rollout(env, throwlab.ThrowEnv(goals="random", max_throws=8), rng, 300)
    a = t["achieved"]
    missed = np.all(a == NO_MEASUREMENT_GOAL, axis=1)
    relabelled = env.compute_reward(a, a, {})
    assert np.all(relabelled[~missed] == 0.0)  # the best reward: −‖0‖/ε
    assert np.all(relabelled[missed] == -throwlab.REWARD_CLIP)  # a miss achieves nothing
    # a sentinel as the desired goal is never achieved, whatever the throw
    sentinel = np.full_like(a, NO_MEASUREMENT_GOAL)
    assert np.all(env.compute_reward(a, sentinel, None) == -throwlab.REWARD_CLIP)
    # 'future'/'episode' relabelling: another throw's apex gives a reward in [floor, 0]
    other = env.compute_reward(a, np.roll(a, 1, axis=0), None)
    assert np.all((other <= 0.0) & (other >= -throwlab.REWARD_CLIP))
    assert np.all(relabelled >= t["rewards"])


def test_spaces_dtypes_and_shapes() -> None:
    env = gym.make("throwlab/ThrowGoal-v0")
    space = env.observation_space
    assert isinstance(space, spaces.Dict) and set(space.spaces) == set(KEYS)
    assert space["observation"].shape == (throwlab.OBS_DIM - 2,)
    assert space["observation"].dtype == np.float32
    for key in ("achieved_goal", "desired_goal"):
        assert space[key].shape == (2,) and space[key].dtype == np.float64
    assert env.action_space == spaces.Box(-1.0, 1.0, (3,), np.float32)
    obs, _ = env.reset(seed=0)
    assert obs in space
    np.testing.assert_array_equal(obs["achieved_goal"], [NO_MEASUREMENT_GOAL] * 2)
    assert np.all(np.abs(obs["desired_goal"]) <= 1.0)  # scaled over G
    for _ in range(40):
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        assert obs in space
        if term or trunc:
            obs, _ = env.reset()
    # a goal outside G widens desired_goal's bounds to hold it exactly
    far = ThrowGoalEnv(goals="fixed", goal=(0.3, 0.41))
    obs, _ = far.reset(seed=0)
    assert obs in far.observation_space and obs["desired_goal"][0] > 1.0


def test_gymnasium_and_sb3_env_checkers_pass() -> None:
    from gymnasium.utils.env_checker import check_env

    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(ThrowGoalEnv(goals="random"), skip_render_check=True)
        sb3_checker = optional("stable_baselines3.common.env_checker")
        sb3_checker.check_env(ThrowGoalEnv(goals="random", max_throws=3), warn=True)


def test_vector_env_equals_a_sync_vector_env_bit_for_bit(rng: np.random.Generator) -> None:
    n, opts = 4, {"goals": "random", "max_throws": 3}
    native = gym.make_vec("throwlab/ThrowGoal-v0", num_envs=n, max_throws=3)
    assert isinstance(native.unwrapped, ThrowGoalVectorEnv)
    sync = gym.vector.SyncVectorEnv(
        [lambda: ThrowGoalEnv(**opts) for _ in range(n)]  # type: ignore[arg-type]
    )
    assert native.single_observation_space == sync.single_observation_space
    o1, _ = native.reset(seed=11)
    o2, _ = sync.reset(seed=11)
    for step in range(13):  # several episodes: autoreset steps included
        for k in KEYS:
            assert o1[k].dtype == o2[k].dtype and o1[k].tobytes() == o2[k].tobytes(), (step, k)
        a = random_actions(rng, (n, 3))
        prev = o1
        o1, r1, te1, tr1, i1 = native.step(a)
        o2, r2, te2, tr2, _ = sync.step(a)
        assert r1.tobytes() == r2.astype(np.float64).tobytes()
        np.testing.assert_array_equal(te1 | tr1, te2 | tr2)
        thrown = i1["_measured"]
        expect = native.unwrapped.compute_reward(o1["achieved_goal"], prev["desired_goal"], None)
        np.testing.assert_array_equal(r1[thrown], expect[thrown])
        np.testing.assert_array_equal(i1["is_success"][thrown], (i1["error_m"] <= 0.005)[thrown])


def test_sb3_vec_env_form_and_her_interface(rng: np.random.Generator) -> None:
    optional("stable_baselines3")
    sb3 = optional("throwlab.sb3_goal")
    n = 4
    venv = sb3.ThrowGoalVecEnv(n, goals="random", max_throws=2)
    ref = ThrowGoalVectorEnv(n, goals="random", max_throws=2)
    venv.seed(5)
    obs = venv.reset()
    ref_obs, _ = ref.reset(seed=5)
    assert isinstance(venv.observation_space, spaces.Dict)
    for k in KEYS:
        assert obs[k].tobytes() == ref_obs[k].tobytes()
    a = random_actions(rng, (n, 3))
    nobs, rewards, dones, infos = venv.step(a)
    ref_next, ref_r, *_ = ref.step(a)
    assert rewards.dtype == np.float32 and not dones.any()
    np.testing.assert_array_equal(rewards, ref_r.astype(np.float32))
    for k in KEYS:
        assert nobs[k].tobytes() == ref_next[k].tobytes()
    # the call HerReplayBuffer makes
    (again,) = venv.env_method(
        "compute_reward", nobs["achieved_goal"], obs["desired_goal"], infos, indices=[0]
    )
    np.testing.assert_array_equal(again.astype(np.float32), rewards)
    # the episode's end: terminal_observation is the last throw's dict, then a fresh one
    nobs2, rewards2, dones2, infos2 = venv.step(random_actions(rng, (n, 3)))
    assert dones2.all()
    for i, info in enumerate(infos2):
        term = info["terminal_observation"]
        assert set(term) == set(KEYS) and info["TimeLimit.truncated"]
        assert rewards2[i] == np.float32(
            venv.compute_reward(term["achieved_goal"], nobs["desired_goal"][i], None)
        )
        assert info["episode"]["l"] == 2 and isinstance(info["is_success"], bool)
    np.testing.assert_array_equal(nobs2["achieved_goal"], NO_MEASUREMENT_GOAL)


def test_same_seed_same_bits(rng: np.random.Generator) -> None:
    actions = random_actions(rng, (60, 3))

    def run() -> bytes:
        env = ThrowGoalEnv(goals="random", max_throws=7)
        obs, _ = env.reset(seed=123)
        out = [obs[k].tobytes() for k in KEYS]
        for a in actions:
            obs, r, term, trunc, _ = env.step(a)
            out += [obs[k].tobytes() for k in KEYS] + [np.float64(r).tobytes()]
            if term or trunc:
                obs, _ = env.reset()
        return b"".join(out)

    assert run() == run()


def test_compute_terminated_reproduces_terminate_on_success(rng: np.random.Generator) -> None:
    env = ThrowGoalEnv(goals="random", terminate_on_success=True, success_tolerance=0.05)
    obs, _ = env.reset(seed=3)
    seen = 0
    for _ in range(300):
        nobs, _, term, trunc, info = env.step(random_actions(rng, (3,)))
        ended = env.compute_terminated(nobs["achieved_goal"], obs["desired_goal"], info)
        assert term == bool(ended)
        assert term == info["is_success"]
        assert not env.compute_truncated(nobs["achieved_goal"], obs["desired_goal"], info)
        seen += term
        obs = nobs if not (term or trunc) else env.reset()[0]
    assert seen > 5
    never = ThrowGoalEnv(goals="random")
    assert not never.compute_terminated(np.zeros((5, 2)), np.zeros((5, 2)), None).any()


@pytest.mark.parametrize(
    "achieved, desired",
    [
        (np.zeros(3), np.zeros(3)),  # not goals
        (np.zeros((4, 2)), np.zeros((5, 2))),  # shapes differ
        (np.zeros((4, 2)), np.zeros(2)),  # no broadcasting
        (np.float64(1.0), np.float64(1.0)),  # 0-d
        (np.array(["a", "b"]), np.zeros(2)),  # not numbers
        (np.array([np.nan, 0.0]), np.zeros(2)),  # not finite
        (object(), np.zeros(2)),
    ],
)
def test_bad_goals_are_typed_errors(achieved: object, desired: object) -> None:
    env = ThrowGoalEnv(goals="random")
    for method in (env.compute_reward, env.compute_terminated, env.compute_truncated):
        with pytest.raises(InvalidGoalError) as err:
            method(achieved, desired, None)
        assert isinstance(err.value, throwlab.ThrowlabError) and isinstance(err.value, ValueError)


def test_bad_actions_and_options_keep_the_packages_errors() -> None:
    env = ThrowGoalEnv(goals="random")
    with pytest.raises(throwlab.ResetNeededError):
        env.step(np.zeros(3, np.float32))
    env.reset(seed=0)
    with pytest.raises(throwlab.InvalidActionError):
        env.step(np.full(3, 2.0, np.float32))
    with pytest.raises(throwlab.InvalidConfigError):
        ThrowGoalEnv(reward="joules")
    with pytest.raises(TypeError):
        ThrowGoalEnv(goal_mode="x")  # type: ignore[call-arg]
