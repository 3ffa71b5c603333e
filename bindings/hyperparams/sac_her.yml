# SAC with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25), tuned with Optuna: the best HER trial of the sac-her study (the study,
# its commands and its record: sac_small.yml's header, sac_her.yml.trials.csv,
# sac_her.yml.rescore.csv): trial 1, 5.96 / 5.10 / 4.96 mm (training seeds 1001, 1100,
# 1101), mean 5.34 mm at 2,000 throws on 256 goals of seed 20000; the study's best overall
# (trial 17, mean 4.10 mm) relabels nothing and is sac_small.yml. 'future' with one throw
# per episode (max_throws 1) relabels a throw with its own measured apex (reward 0, the
# best); n_sampled_goal 2: two thirds of each batch relabelled. Before this study the file
# held sac.yml's SAC at 16 gradient steps per 8 throws with 4 sampled goals (trial 0 of the
# study: 11.59 mm). The learning rate is constant: the first 2,000 throws of a longer run
# are the trial's. n_timesteps is 10,000, the budget of the issue's 2 mm target; results:
# learning_curves.py --agents sb3-sac-her, her_compare.py, sb3_compare.py --algo sac-her.
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.00105
  n_envs: 8
  batch_size: 128
  buffer_size: 100000
  learning_starts: 100
  train_freq: 1
  gradient_steps: 16
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  ent_coef: auto
  target_entropy: -12.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=2)
