# SAC on the goal-conditioned form for a small budget (rl-baselines3-zoo format; issue 25):
# the best recipe of the sac-her study, which searched the relabelling (HER with any
# measured apex, HER with apexes in G, none), the update-to-data ratio, the start of
# learning, the reward clip and SAC's own parameters on trials of 2,000 throws:
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 80 --trial-throws 2000 \
#       --budget 2000 --timeout 3000 --storage sqlite:///her2k.db --enqueue enq.jsonl
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 0 --trial-throws 2000 \
#       --budget 2000 --storage sqlite:///her2k.db --rescore 4 --parallel 2
# 18 trials (2026-12-23, the 2-core machine shared with other runs; trial 0: sac_her.yml as
# it was, trials 1-4 enqueued by hand: the first study's best and two guesses at 32
# gradient steps; then TPE), training seeds 1000+trial, scored on 256 throws at the goals
# of seed 20000; the 4 best rescored with seeds 1100 and 1101 (sac_her.yml.trials.csv and
# sac_her.yml.rescore.csv). Chosen: trial 17, 3.33 / 4.97 / 4.00 mm, mean 4.10 mm, with
# NO relabelling (DictReplayBuffer). The best HER trial (sac_her.yml until its own study at
# 10,000 throws per trial, 2026-12-24) scored 5.96 / 5.10 /
# 4.96, mean 5.34. What mattered at this budget: 16 gradient steps per 8 throws (2 per
# throw) from the 100th throw on, a constant learning rate 2.58e-3 and batches of 512.
# A second study (2026-12-23, negative: this file is unchanged) widened the space
# (tune_sb3.py's sample_her: learning_starts also 25, 50; gradient_steps also 24; lr up to
# 4e-3) and began with this recipe:
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 20 --trial-throws 2000 \
#       --budget 10000 --timeout 1500 --storage sqlite:///her2k-b.db --no-hand-recipe \
#       --enqueue bindings/hyperparams/sac_small.enqueue.jsonl --out /tmp/sac_small.yml
#   python bindings/examples/tune_sb3.py --algo sac-her --trials 0 --trial-throws 2000 \
#       --budget 10000 --storage sqlite:///her2k-b.db --rescore 1 --parallel 1 --out /tmp/r.yml
# 16 trials in the 1500 s (sac_small.yml.trials.csv; trial 0 this recipe, 1 and 2 it with
# learning from throw 25 / 24 steps per 8 throws, then TPE). Trial 0 scored 4.68 mm (seed
# 1000); trial 1 (from throw 25) 6.11; trial 2 (24 steps) 4.32; the best, trial 12 (32
# steps per 8 throws, batches of 256, tau 0.05, lr 2.40e-3), 3.29, rescored 4.47 / 5.63
# (seeds 1100 / 1101; sac_small.yml.rescore.csv): mean 4.46 against this recipe's 4.10
# (4.97 / 4.00 on the same two seeds), so not better. 32 steps per 8 throws did not
# diverge with tau 0.05 (it did at tau 0.02, lr 2e-3, first study); learning from throw
# 25 did not help in the one trial of it (single seed); relabelling and reward clips
# above 20 ε again gave nothing better.
# A rescore on the closed-form arm step (issue 28; the studies ran on "rk4"), 2026-12-24:
# this recipe with 16 and with 24 gradient steps per 8 throws (the second study's trial 2,
# otherwise identical), each trained 2,000 throws with the tuning seeds 1000, 1002 and
# 1100-1105 and scored as the study scores (sac_small.yml.scheme-rescore.csv):
#   16 steps: 6.12 5.54 5.12 3.88 4.30 3.13 6.13 5.20 mm, mean 4.93
#   24 steps: 3.90 4.57 2.42 5.31 4.85 2.75 3.03 3.19 mm, mean 3.75  <- chosen: 24 steps
# (the rule, fixed before the runs: the lower mean over the tuning seeds; 24 steps is
# better on 6 of the 8; two 24-step rows ran on 2026-12-23 and were kept to two decimals).
# Per seed: python -c "import tune_sb3; print(tune_sb3.score_recipe('sac-her', PARAMS,
# SEED, 2000))" in bindings/examples, PARAMS the trial's row of sac_small.yml.trials.csv.
# The evaluation seeds 0, 1, 2 (learning_curves.py) gave, with the constant rate, 6.43 7.90
# 2.37 mm at 2,000 throws
# and 1.78 2.33 2.16 at 10,000; the 16-step recipe 1.79 3.34 6.23 and 3.14 2.12 3.52: a
# training seed moves these budgets by more than the choice does (docs/rl-curves).
# A rescore of the learning rate's schedule at the full budget (2026-12-24, closed-form arm
# step): this recipe with its constant rate and with the rate falling linearly from it to
# 0 at 10,000 throws (lr_schedule "linear"), each trained 10,000 throws with the tuning
# seeds 1000, 1002 and 1100 and scored as the study scores (sac_small.yml.lr-rescore.csv;
# the rule, fixed before the runs: the lower mean over those seeds):
#   constant: 1.92 1.51 1.83 mm, mean 1.75
#   linear:   1.31 1.23 1.46 mm, mean 1.34  <- chosen: learning_rate lin_0.00258
# (PARAMS as above with lr_schedule "linear", score_recipe(..., SEED, 10000).) The
# constant rate's evaluation-seed runs are docs/rl-curves/sac-small-constant-lr.csv.
# The rate falls over the run, so the point at 2,000 throws of this 10,000-throw run is
# the recipe part-way (80 % of its rate), not the 2,000-throw trials' recipe: n_timesteps
# is 10,000, the budget of the issue's 2 mm target; results: learning_curves.py --agents
# sb3-sac-small.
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
  ent_coef: auto
  target_entropy: -12.0
  replay_buffer_class: DictReplayBuffer
