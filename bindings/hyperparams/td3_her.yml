# TD3 with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25), tuned with Optuna at its full budget (10,000 throws per trial) on the
# tuning seeds (2026-12-24, closed-form arm step, the 2-core machine shared with a CI run):
#   python bindings/examples/tune_sb3.py --algo td3-her --trials 40 --trial-throws 10000 \
#       --budget 10000 --timeout 2700 --storage sqlite:///td3her.db
#   python bindings/examples/tune_sb3.py --algo td3-her --trials 0 --trial-throws 10000 \
#       --budget 10000 --storage sqlite:///td3her.db --rescore 2 --parallel 2
# 13 trials in the 2700 s (td3_her.yml.trials.csv; trial 0 the hand recipe this file held:
# td3.yml's TD3 with HER 'future', 4 sampled goals, and 16 gradient steps per 8 throws),
# training seeds 1000+trial, scored on 256 throws at the goals of seed 20000; the 2 best
# rescored with seeds 1100 and 1101 (td3_her.yml.rescore.csv). Chosen: trial 12,
# 7.13 / 9.92 / 7.77 mm, mean 8.27; the hand recipe scored 11.00 (seed 1000). The other
# rescored trial (2, 7.47 mm on its seed) collapsed to 88 mm on both others. A short
# study: 13 trials, most of them in TPE's 8 random start-up trials. What it showed:
# relabelling only with apexes in G ('her-G', 1 sampled goal), a linear learning rate
# from 2.67e-3, a small net (64, 64), tau 0.05 and exploration noise 0.2 from throw 500;
# noise 0.02 with learning from throw 25 or 50 collapsed (86-112 mm, trials 1, 3, 4, 7).
# One throw is a one-step goal-conditioned problem (gamma 0; sac_her.yml explains what
# the goal selection strategies do with one-throw episodes). Results: learning_curves.py
# --agents sb3-td3-her, sb3_compare.py --algo td3-her.
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.00267
  n_envs: 8
  batch_size: 256
  buffer_size: 100000
  learning_starts: 500
  train_freq: 1
  gradient_steps: 16
  tau: 0.05
  policy_kwargs: dict(net_arch=[64, 64])
  replay_buffer_class: RegionHerReplayBuffer
  noise_type: normal
  noise_std: 0.2
  policy_delay: 1
  env_kwargs: dict(reward_clip=100.0)
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=1)
