# PPO on throwlab (rl-baselines3-zoo format), tuned with Optuna (TPE, median pruner) at the
# full budget on 2026-12-17: two processes on one study (the 2-core machine), then the rescore:
#   python bindings/examples/tune_sb3.py --algo ppo --trials 20 --trial-throws 200000 \
#       --budget 200000 --sampler-seed 0 --timeout 1020 --storage sqlite:///ppo.db \
#       --enqueue bindings/hyperparams/ppo.enqueue.jsonl
#   python bindings/examples/tune_sb3.py --algo ppo --trials 20 --trial-throws 200000 \
#       --budget 200000 --sampler-seed 1 --timeout 1005 --storage sqlite:///ppo.db  # 15 s later
#   python bindings/examples/tune_sb3.py --algo ppo --trials 0 --trial-throws 200000 \
#       --budget 200000 --storage sqlite:///ppo.db --rescore 7 --parallel 2
# 40 trials of 200000 throws (trial 0: the hand recipe of issue 13; trials 1-4: the four
# best settings of the tch-PPO proxy study that lie in this search space, docs/sb3/
# tch-ppo-study.csv; then TPE), training seeds 1000+trial, scored on 256 throws at the goals
# of seed 20000 (with two workers the TPE proposals depend on timing: the trials CSV is the
# record). One training seed is noisy (trial 1: 3.03 mm on its seed, 10.56 on seed 1100),
# so the 7 best were trained again with seeds 1100 and 1101 and the best mean chosen
# (ppo.yml.rescore.csv): trial 18, 4.27 / 3.19 / 3.52 mm, mean 3.66 mm (the hand recipe:
# 4.32 mm on its one seed). Before this study the file held the hand recipe (16 trials of
# 30k throws had not beaten it). n_timesteps is the documented budget; results:
# sb3_compare.py --algo ppo.
throwlab/Throw-v0:
  n_timesteps: 200000.0
  policy: MlpPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.00237
  n_envs: 16
  n_steps: 32
  batch_size: 256
  n_epochs: 10
  clip_range: 0.2
  gae_lambda: 1.0
  policy_kwargs: dict(log_std_init=-2.4, net_arch=[64, 64])
