# TD3 with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25), tuned with Optuna at its full budget (10,000 throws per trial) on the
# tuning seeds (2026-12-24, closed-form arm step, the 2-core machine, two study processes
# on one storage, sampler seeds 0 and 1):
#   python bindings/examples/tune_sb3.py --algo td3-her --trials 40 --trial-throws 10000 \
#       --budget 10000 --timeout 3900 --sampler-seed S --storage sqlite:///td3-her-10k.db \
#       --no-hand-recipe --enqueue bindings/hyperparams/td3_her.enqueue.jsonl   (S = 0, 1 at once)
#   python bindings/examples/tune_sb3.py --algo td3-her --trials 0 --trial-throws 10000 \
#       --budget 10000 --storage sqlite:///td3-her-10k.db --rescore 6 \
#       --rescore-where buffer=her,her-G --parallel 2
# 35 trials in the 3,900 s (td3_her.study-10k.trials.csv: 28 complete, 7 pruned), training
# seeds 1000+trial, scored on 256 throws at the goals of seed 20000. Trials 0-3 enqueued:
# this file's recipe before (the short study's choice: td3_her.yml.trials.csv,
# td3_her.yml.rescore.csv), sac_her.yml's recipe as TD3 (noise 0.2 / policy delay 1 and
# 0.1 / 2), and the recipe before with 24 gradient steps; then TPE (8 start-up trials).
# The rescore (td3_her.study-10k.rescore.csv) first took the 2 best relabelling trials,
# as sac_her.yml's did; both collapsed on one of the two other tuning seeds (trial 28:
# 1.42 / 3.72 / 87.96 mm, trial 16: 1.85 / inf / 2.59), so it was widened to the 6 best
# (the 4 more trained by tune_sb3.score_recipe, the function --rescore runs, on the same
# seeds; --rescore 6 runs these 12 trainings), the lowest mean chosen:
#   trial 29 (in G, 4 goals, 16 steps, lr lin 2.0e-3): 1.99 / 3.73 / 1.96 mm, mean 2.56  <- chosen
#   trial 25 (in G, 4 goals, 32 steps, lr 1.68e-3):    2.06 / 3.14 / 2.72 mm, mean 2.64
#   trial 15: 2.27 / 4.33 / 2.65, mean 3.08; trial 18: 2.33 / 20.89 / 4.35, mean 9.19
# Chosen: trial 29, relabelling only with apexes in G (throwlab.her.RegionHerReplayBuffer,
# 'future', 4 sampled goals), a (256, 256) net, batches of 256, learning from throw 100,
# 16 gradient steps per 8 throws, tau 0.005, exploration noise 0.02, a policy update per
# gradient step and a rate falling linearly from 2.0e-3. What the study showed: every
# trial under 2.1 mm relabels in G with 4 sampled goals, explores with noise 0.02 and has
# the (256, 256) net and the reward clip of 20 (all 9 trials with noise 0.2 are at 5.4 mm
# or worse); 5 of the 6 best have 32 gradient steps, the top of the range; sac_her.yml's
# recipe as TD3 (trials 1, 2) and the recipe before (trial 0: 19.37 mm on seed 1000)
# failed. Small noise learns fast and collapses on some seeds (td3.yml's seed 1 too).
# One throw is a one-step goal-conditioned problem (gamma 0; sac_her.yml explains what
# the goal selection strategies do with one-throw episodes). Results: learning_curves.py
# --agents sb3-td3-her, sb3_compare.py --algo td3-her.
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.002
  n_envs: 8
  batch_size: 256
  buffer_size: 100000
  learning_starts: 100
  train_freq: 1
  gradient_steps: 16
  tau: 0.005
  policy_kwargs: dict(net_arch=[256, 256])
  replay_buffer_class: RegionHerReplayBuffer
  noise_type: normal
  noise_std: 0.02
  policy_delay: 1
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=4)
