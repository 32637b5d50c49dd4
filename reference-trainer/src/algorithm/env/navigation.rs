//! 2D navigation (Finn et al. 2017; pytorch-maml-rl's Navigation2DEnv).
//!
//! State = position, start (0, 0); the action is clipped to [−0.1, 0.1]² and
//! added; reward −‖s − g‖ after the move; done within 0.01 of the goal on both axes.

use super::Env;
use rmrl_gts_core::{Pcg32, Point};

pub struct Navigation {
    goal: Point,
    position: [f64; 2],
}

impl Navigation {
    pub fn new(goal: Point) -> Self {
        Navigation { goal, position: [0.0; 2] }
    }
}

impl Env for Navigation {
    fn reset(&mut self, _rng: &mut Pcg32, obs: &mut [f64]) {
        self.position = [0.0; 2];
        obs.copy_from_slice(&self.position);
    }

    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> (f64, bool) {
        for (p, a) in self.position.iter_mut().zip(action) {
            *p += a.clamp(-0.1, 0.1);
        }
        obs.copy_from_slice(&self.position);
        let (dx, dy) = (self.position[0] - self.goal[0], self.position[1] - self.goal[1]);
        (-(dx * dx + dy * dy).sqrt(), dx.abs() < 0.01 && dy.abs() < 0.01)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_clipped_and_the_reward_is_the_distance_after_the_move() {
        let mut env = Navigation::new([0.3, -0.4, 0.0]);
        let mut obs = [9.0; 2];
        env.reset(&mut Pcg32::new(0, 0), &mut obs);
        assert_eq!(obs, [0.0, 0.0]);
        let (r, done) = env.step(&[5.0, -0.05], &mut obs);
        assert_eq!(obs, [0.1, -0.05]);
        assert!((r + (0.2f64 * 0.2 + 0.35 * 0.35).sqrt()).abs() < 1e-15);
        assert!(!done);
    }

    #[test]
    fn done_within_one_hundredth_on_both_axes() {
        let mut env = Navigation::new([0.095, 0.0, 0.0]);
        let mut obs = [0.0; 2];
        env.reset(&mut Pcg32::new(0, 0), &mut obs);
        assert!(env.step(&[0.1, 0.005], &mut obs).1);
    }
}
