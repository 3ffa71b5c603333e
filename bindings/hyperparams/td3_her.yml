# TD3 with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25). NOT TUNED BY A STUDY: td3.yml's recipe (tuned on 10 trials of 20000
# throws before G shrank) moved to throwlab/ThrowGoal-v0 (dict observations,
# MultiInputPolicy) with SB3's HerReplayBuffer as sac_her.yml has it ('future', 4 sampled
# goals) and sac_her.yml's update-to-data ratio, 16 gradient steps per 8 throws (td3.yml:
# 2), and sac_her.yml's budget of 10000 throws. Every other value is td3.yml's. A study
# on the tuning seeds has yet to choose them; tune_sb3.py has td3-her's space (sac-her's,
# with TD3's noise and policy delay in place of SAC's target entropy; this file is its
# first trial):
#   python bindings/examples/tune_sb3.py --algo td3-her --trials 40 --trial-throws 10000 \
#       --budget 10000 --storage sqlite:///td3her.db --rescore 4 --parallel 2
#   python bindings/examples/sb3_compare.py --algo td3-her --seeds 0 --json
# Measured once (2026-12-23, training seed 0, 10000 throws, 652 s on the loaded 2-core
# machine; 512 goals of seed 30000): median 8.41 mm, p90 16.1 mm, no misses, nothing
# outside h_M; zero-shot at the paper's goals 11.6 / 12.1 mm. sac_her.yml's SAC at the same
# budget: 3.67 mm (her_compare.py --her future): as it stands this recipe is far behind.
#
# One throw is a one-step goal-conditioned problem (gamma 0; sac_her.yml explains what
# the goal selection strategies do with one-throw episodes).
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: 0.000296
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 16
  tau: 0.02
  policy_kwargs: dict(net_arch=[256, 256])
  noise_type: normal
  noise_std: 0.1
  policy_delay: 2
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=4)
