# PPO on throwlab (rl-baselines3-zoo format), tuned with Optuna (TPE, median pruner):
#   python bindings/examples/tune_sb3.py --algo ppo --trials 60 --trial-throws 30000 \
#       --budget 200000 --sampler-seed 0 --timeout 2700 --storage sqlite:///ppo.db
# stopped by hand after 15 trials (2026-12-17, to free the 2-core machine for SAC and TD3)
# and resumed for one more with --trials 1 (same storage): 16 trials of 30000 throws,
# training seeds 1000+trial, scored on 256 throws at the goals of seed 20000. Best:
# trial 0, the hand recipe (bindings/tests/test_rl_learns.py), median 14.97 mm at 30k
# throws; the best other trial 17.17 mm (every trial: ppo.yml.trials.csv).
# n_timesteps is the documented budget; results: sb3_compare.py --algo ppo.
throwlab/Throw-v0:
  n_timesteps: 200000.0
  policy: MlpPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.001
  n_envs: 16
  n_steps: 32
  batch_size: 256
  n_epochs: 10
  clip_range: 0.2
  gae_lambda: 1.0
  policy_kwargs: dict(log_std_init=-1, net_arch=[64, 64])
