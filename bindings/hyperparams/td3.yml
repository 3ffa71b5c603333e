# TD3 on throwlab (rl-baselines3-zoo format; issue 25), tuned with Optuna at its full
# budget, 100,000 throws per trial, on today's simulator and G (2026-12-24, the 2-core
# machine, a SAC study beside it):
#   python bindings/examples/tune_sb3.py --algo td3 --trials 40 --trial-throws 100000 \
#       --budget 100000 --storage sqlite:///td3-100k.db --no-hand-recipe \
#       --enqueue bindings/hyperparams/td3.enqueue.jsonl
#   python bindings/examples/tune_sb3.py --algo td3 --trials 0 --trial-throws 100000 \
#       --budget 100000 --storage sqlite:///td3-100k.db --rescore 3 --parallel 1
# 39 trials (td3.study-100k.trials.csv; 38 ran to the end or were pruned, the 39th was
# stopped to leave the machine to the rescore; trial 0 the recipe this file held before,
# from a 10-trial study of 20,000 throws before issue #10: 2.52 mm), TPE with 8 start-up
# trials and the median pruner, training seeds 1000+trial, scored on 256 throws at the
# goals of seed 20000; the 3 best rescored with seeds 1100 and 1101
# (td3.study-100k.rescore.csv), chosen by the mean over the three seeds (a rule fixed
# before the rescore):
#   trial 37: 1.31, 1.60, 1.35 mm, mean 1.42  <- chosen
#   trial 31: 1.18, 1.57, 1.87 mm, mean 1.54
#   trial 23: 1.32, 1.60, 2.86 mm, mean 1.93
# The change: exploration noise 0.02 (was 0.1; every trial under 1.6 mm has it), a
# constant learning rate 9.61e-4 (was 2.96e-4) and a policy update every gradient step
# (policy_delay 1, was 2). n_timesteps is the documented budget; results:
# learning_curves.py --agents sb3-td3, sb3_compare.py --algo td3.
throwlab/Throw-v0:
  n_timesteps: 100000.0
  policy: MlpPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.000961
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 2
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  noise_type: normal
  noise_std: 0.02
  policy_delay: 1
