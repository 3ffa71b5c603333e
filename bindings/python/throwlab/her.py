"""Hindsight relabelling for the goal-conditioned form (issue 25), on stable-baselines3's
``HerReplayBuffer`` (needs stable-baselines3).

:class:`RegionHerReplayBuffer` relabels only with goals inside a box of the goal space
(by default G itself, [−1, 1]² in the scaled goal units of ``ThrowGoal-v0``): early throws
land mostly outside G (of uniformly random actions in the ``rl`` box about 2.5 % land in
G and 15 % are not measured), so most of plain HER's relabelled goals are goals no one
asks for. A sampled goal outside the box (the sentinel of a throw without measurement
included) is replaced by the transition's own desired goal: that sample stays a real
transition.

```python
from stable_baselines3 import SAC
from throwlab.her import RegionHerReplayBuffer
from throwlab.sb3_goal import ThrowGoalVecEnv

venv = ThrowGoalVecEnv(8, goals="random", max_throws=1)
model = SAC("MultiInputPolicy", venv, gamma=0.0, replay_buffer_class=RegionHerReplayBuffer,
            replay_buffer_kwargs={"n_sampled_goal": 4, "goal_box": ((-1, 1), (-1, 1))})
```
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3 import HerReplayBuffer

from ._native import InvalidConfigError

__all__ = ["RegionHerReplayBuffer"]


class RegionHerReplayBuffer(HerReplayBuffer):
    """``HerReplayBuffer`` whose relabelled goals lie in ``goal_box`` = ((x_lo, x_hi),
    (y_lo, y_hi)) in the goal's units (default ((−1, 1), (−1, 1)): G, scaled); other
    sampled goals fall back to the transition's own desired goal. Every other argument is
    ``HerReplayBuffer``'s. ``relabelled_share`` is the share of the virtual samples of the
    last ``sample`` that were relabelled."""

    def __init__(
        self,
        *args: Any,
        goal_box: Sequence[Sequence[float]] = ((-1.0, 1.0), (-1.0, 1.0)),
        **kwargs: Any,
    ) -> None:
        box = np.asarray(goal_box, dtype=np.float64)
        if box.shape != (2, 2) or not np.all(np.isfinite(box)) or np.any(box[:, 0] > box[:, 1]):
            raise InvalidConfigError(
                f"goal_box must be ((x_lo, x_hi), (y_lo, y_hi)) with lo <= hi, got {goal_box!r}"
            )
        super().__init__(*args, **kwargs)
        self.goal_low = box[:, 0]
        self.goal_high = box[:, 1]
        self.relabelled_share = float("nan")

    def _sample_goals(self, batch_indices: np.ndarray, env_indices: np.ndarray) -> np.ndarray:
        goals = super()._sample_goals(batch_indices, env_indices)
        inside = np.all((goals >= self.goal_low) & (goals <= self.goal_high), axis=-1)
        if inside.size:
            self.relabelled_share = float(np.mean(inside))
        own = self.observations["desired_goal"][batch_indices, env_indices]
        return np.where(inside[:, None], goals, own)
