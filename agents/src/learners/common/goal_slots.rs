//! Per-goal state ([`GoalSlots`]): one state per goal a learner has seen, resumed when
//! the goal comes back.

/// One state per goal seen (exact match of the goal), most recent first use order kept.
pub struct GoalSlots<T> {
    slots: Vec<([f64; 2], T)>,
}

impl<T> Default for GoalSlots<T> {
    fn default() -> Self {
        GoalSlots { slots: Vec::new() }
    }
}

impl<T> GoalSlots<T> {
    /// Forget every goal.
    pub fn clear(&mut self) {
        self.slots.clear();
    }

    /// The state of `goal`, created by `make` when the goal is new.
    pub fn get_or_insert_with(&mut self, goal: [f64; 2], make: impl FnOnce() -> T) -> &mut T {
        let i = match self.slots.iter().position(|(g, _)| *g == goal) {
            Some(i) => i,
            None => {
                self.slots.push((goal, make()));
                self.slots.len() - 1
            }
        };
        &mut self.slots[i].1
    }

    /// Whether `goal` has a state.
    pub fn contains(&self, goal: [f64; 2]) -> bool {
        self.slots.iter().any(|(g, _)| *g == goal)
    }

    /// Every (goal, state), in order of first appearance.
    pub fn iter(&self) -> impl Iterator<Item = &([f64; 2], T)> {
        self.slots.iter()
    }

    /// The state of `goal`, if seen.
    pub fn get_mut(&mut self, goal: [f64; 2]) -> Option<&mut T> {
        self.slots
            .iter_mut()
            .find(|(g, _)| *g == goal)
            .map(|(_, t)| t)
    }
}
