# SAC on throwlab (rl-baselines3-zoo format; issue 25), tuned with Optuna at its full
# budget, 100,000 throws per trial, on today's simulator and G (2026-12-24, the 2-core
# machine, a TD3 study beside it):
#   python bindings/examples/tune_sb3.py --algo sac --trials 40 --trial-throws 100000 \
#       --budget 100000 --storage sqlite:///sac-100k.db --no-hand-recipe \
#       --enqueue bindings/hyperparams/sac.enqueue.jsonl
#   python bindings/examples/tune_sb3.py --algo sac --trials 0 --trial-throws 100000 \
#       --budget 100000 --storage sqlite:///sac-100k.db --rescore 3 --parallel 1
# 17 trials (sac.study-100k.trials.csv; 16 ran to the end or were pruned, the 17th was
# stopped to leave the machine to the rescore; trial 0 the recipe this file held before,
# from a 9-trial study of 20,000 throws before issue #10), TPE with 8 start-up trials and
# the median pruner, training seeds 1000+trial, scored on 256 throws at the goals of seed
# 20000; the 3 best rescored with seeds 1100 and 1101 (sac.study-100k.rescore.csv), chosen
# by the mean over the three seeds (a rule fixed before the rescore):
#   trial 14: 1.12, 1.14, 1.06 mm, mean 1.11  <- chosen
#   trial 15: 1.12, 1.19, 1.07 mm, mean 1.13
#   trial 0:  1.19, 1.23, 1.21 mm, mean 1.21  (the recipe before: learning rate lin_0.00107, tau 0.01)
# The change: a linear learning rate from 2.86e-3 (was 1.07e-3) and tau 0.005 (was 0.01);
# better on each of the three seeds. The random start-up trials 1-7 (16-32 envs, small or
# mid nets, or one gradient step per 8 throws) scored 2.4-20 mm. n_timesteps is the documented budget;
# results: learning_curves.py --agents sb3-sac, sb3_compare.py --algo sac.
throwlab/Throw-v0:
  n_timesteps: 100000.0
  policy: MlpPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.00286
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 2
  tau: 0.005
  policy_kwargs: dict(net_arch=[256, 256])
  ent_coef: auto
  target_entropy: -12.0
