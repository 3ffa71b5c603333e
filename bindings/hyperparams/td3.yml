# TD3 on throwlab (rl-baselines3-zoo format), tuned with Optuna:
#   python bindings/examples/tune_sb3.py --algo td3 --trials 0 --trial-throws 20000 --budget 100000 --sampler-seed 0
# 10 trials of 20000 throws (TPE, median pruner), training
# seeds 1000+trial, scored on 256 throws at the goals of seed
# 20000; best trial 5: median 12.66 mm.
# n_timesteps is the documented budget; results: sb3_compare.py --algo td3.
throwlab/Throw-v0:
  n_timesteps: 100000.0
  policy: MlpPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.000296
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 2
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  noise_type: normal
  noise_std: 0.1
  policy_delay: 2
