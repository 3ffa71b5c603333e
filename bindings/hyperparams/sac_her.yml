# SAC with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25), tuned with Optuna at its full budget (10,000 throws per trial) on the
# tuning seeds (2026-12-24, closed-form arm step, the 2-core machine, two study processes
# on one storage):
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 40 --trial-throws 10000 \
#       --budget 10000 --timeout 4800 --storage sqlite:///sac-her-10k.db --no-hand-recipe \
#       --enqueue bindings/hyperparams/sac_her.enqueue.jsonl     (run twice at once)
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 0 --trial-throws 10000 \
#       --budget 10000 --storage sqlite:///sac-her-10k.db --rescore 2 \
#       --rescore-where buffer=her,her-G --parallel 2
# 27 trials in the 4,800 s (sac_her.study-10k.trials.csv: 13 complete, 13 pruned, the last
# one stopped by hand and marked FAIL), training seeds 1000+trial, scored on 256 throws at
# the goals of seed 20000. Trials 0-3 enqueued: sac_small.yml's recipe (no relabelling),
# this file's recipe before (the best HER trial of the 2,000-throw study), and
# sac_small.yml's recipe with 'future' relabelling (2 sampled goals) and with relabelling
# in G only (1 sampled goal); then TPE (8 start-up trials). The space is sac_small.yml's
# (tune_sb3.py's sample_her), relabelling none included; the rule, fixed before the
# rescore: the 2 best trials that relabel, also trained with seeds 1100 and 1101, the
# lowest mean chosen (sac_her.study-10k.rescore.csv):
#   trial 2  (future, 2 goals):  1.08 / 1.13 / 2.02 mm, mean 1.41  <- chosen
#   trial 24 (in G, 1 goal, learning from throw 25, tau 0.05, lr lin 2.0e-3):
#                                1.08 / 1.99 / 1.38 mm, mean 1.48
# Chosen: trial 2, sac_small.yml's recipe with HerReplayBuffer ('future', n_sampled_goal
# 2). Against the same recipe without relabelling (trial 0, sac_small.yml;
# sac_her.study-10k.none-baseline.csv) on the same training seeds 1002 / 1100 / 1101:
# 1.23 / 1.46 / 1.79 mm, mean 1.49: relabelling is better on two seeds of three and
# 0.08 mm on the mean, within the seeds' spread (1.1-2.0 mm). What the study showed:
# every trial under 1.5 mm has 24 gradient steps per 8 throws (3 per throw); 4 of the 5
# best relabel; the former recipe (trial 1: 16 steps, batches of 128) scored 2.33.
# 'future' with one throw per episode (max_throws 1) relabels a throw with its own
# measured apex (reward 0, the best); n_sampled_goal 2: two thirds of each batch
# relabelled. The rate falls linearly to 0 at 10,000 throws, the budget of the issue's
# 2 mm target. Before this study (2026-12-23): the 2,000-throw study's best HER trial
# (sac_her.yml.trials.csv, sac_her.yml.rescore.csv: trial 1, constant rate 1.05e-3,
# 16 steps, batches of 128). Results: learning_curves.py --agents sb3-sac-her,
# her_compare.py, sb3_compare.py --algo sac-her.
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.00258
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 100
  train_freq: 1
  gradient_steps: 24
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  replay_buffer_class: HerReplayBuffer
  ent_coef: auto
  target_entropy: -12.0
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=2)
