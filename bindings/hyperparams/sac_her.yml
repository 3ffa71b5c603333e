# SAC with hindsight experience replay on the goal-conditioned form (rl-baselines3-zoo
# format; issue 25): sac.yml's tuned SAC recipe on throwlab/ThrowGoal-v0 (dict
# observations, MultiInputPolicy) with SB3's HerReplayBuffer, and the update-to-data ratio
# the issue found to work: 16 gradient steps per 8 throws (sac.yml: 2).
#   python bindings/examples/her_compare.py --her future --timesteps 10000 --seeds 0
#
# One throw is a one-step goal-conditioned problem (gamma 0). With max_throws 1 (as in
# sac.yml) every episode is one throw, HerReplayBuffer's episodes end at every step, and
# 'future', 'final' and 'episode' all relabel a throw with its own measured apex (reward 0,
# the best; a throw without measurement keeps the floor). With max_throws > 1 (several
# throws at one goal) 'episode'/'future' relabel with the apexes of the episode's other
# (later) throws, but the observation's last error stays relative to the episode's goal.
# n_sampled_goal 4: 80 % of each batch relabelled. her_compare.py --her none trains the same
# recipe with a plain DictReplayBuffer; --region G uses throwlab.her.RegionHerReplayBuffer
# (relabelled goals restricted to G). Measured (seed 0, 10000 throws, 512 goals of seed
# 30000; her_compare.py's docstring): no HER 4.28 mm (p90 10.60), HER future 3.67 (p90
# 11.64), HER future with goals in G 2.46 (p90 6.55).
throwlab/ThrowGoal-v0:
  n_timesteps: 10000.0
  policy: MultiInputPolicy
  max_throws: 1
  gamma: 0.0
  learning_rate: lin_0.00107
  n_envs: 8
  batch_size: 512
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 16
  tau: 0.01
  policy_kwargs: dict(net_arch=[256, 256])
  ent_coef: auto
  target_entropy: -12.0
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: dict(goal_selection_strategy='future', n_sampled_goal=4)
