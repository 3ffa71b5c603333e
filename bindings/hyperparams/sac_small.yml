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
# NO relabelling (DictReplayBuffer). The best HER trial (sac_her.yml) scored 5.96 / 5.10 /
# 4.96, mean 5.34. What mattered at this budget: 16 gradient steps per 8 throws (2 per
# throw) from the 100th throw on, a constant learning rate 2.58e-3 and batches of 512.
# The learning rate is constant, so the first 2,000 throws of a longer run are the trials'
# run: n_timesteps is 10,000, the budget of the issue's 2 mm target; results:
# learning_curves.py --agents sb3-sac-small.
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.00258
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 100
  train_freq: 1
  gradient_steps: 16
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  ent_coef: auto
  target_entropy: -12.0
  replay_buffer_class: DictReplayBuffer
