//! 2D navigation (Finn et al. 2017; pytorch-maml-rl's Navigation2DEnv), and
//! the same dynamics in three axes (issue 31's 3D navigation).
//!
//! State = position, start at the origin; the action is clipped to
//! [−0.1, 0.1]^D and added; reward −‖s − g‖ after the move; done within 0.01
//! of the goal on every axis.

use super::Env;
use rmrl_gts_core::{Pcg32, Point};

/// A point moving to a goal in `D` axes (2: the paper's benchmark).
pub struct Navigation<const D: usize = 2> {
    goal: Point,
    position: [f64; D],
}

/// The 3D benchmark.
pub type Navigation3d = Navigation<3>;

impl<const D: usize> Navigation<D> {
    pub fn new(goal: Point) -> Self {
        Navigation { goal, position: [0.0; D] }
    }
}

impl<const D: usize> Env for Navigation<D> {
    fn reset(&mut self, _rng: &mut Pcg32, obs: &mut [f64]) {
        self.position = [0.0; D];
        obs.copy_from_slice(&self.position);
    }

    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> (f64, bool) {
        for (p, a) in self.position.iter_mut().zip(action) {
            *p += a.clamp(-0.1, 0.1);
        }
        obs.copy_from_slice(&self.position);
        // dx² + dy² (+ dz²), summed from the first axis: the 2D sum's bits exactly.
        let d: [f64; D] = core::array::from_fn(|i| self.position[i] - self.goal[i]);
        let squared = d[1..].iter().fold(d[0] * d[0], |s, x| s + x * x);
        (-squared.sqrt(), d.iter().all(|x| x.abs() < 0.01))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_clipped_and_the_reward_is_the_distance_after_the_move() {
        let mut env = Navigation::<2>::new([0.3, -0.4, 0.0]);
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
        let mut env = Navigation::<2>::new([0.095, 0.0, 0.0]);
        let mut obs = [0.0; 2];
        env.reset(&mut Pcg32::new(0, 0), &mut obs);
        assert!(env.step(&[0.1, 0.005], &mut obs).1);
    }

    #[test]
    fn three_axes_move_and_reward_as_two_do_worked_by_hand() {
        // Goal (0.3, -0.4, 0.12); the action (0.5, -0.05, 0.1) is clipped to (0.1, -0.05, 0.1):
        // position (0.1, -0.05, 0.1), distance √(0.2² + 0.35² + 0.02²) = √0.1629.
        let mut env = Navigation3d::new([0.3, -0.4, 0.12]);
        let mut obs = [9.0; 3];
        env.reset(&mut Pcg32::from_seed_u64(0), &mut obs);
        assert_eq!(obs, [0.0; 3]);
        let (reward, done) = env.step(&[0.5, -0.05, 0.1], &mut obs);
        assert_eq!(obs, [0.1, -0.05, 0.1]);
        assert!((reward + 0.1629f64.sqrt()).abs() < 1e-12 && !done);
        // Within 0.01 on every axis is done; on two of three is not.
        let mut near = Navigation3d::new([0.095, 0.0, 0.02]);
        near.reset(&mut Pcg32::from_seed_u64(0), &mut obs);
        assert!(!near.step(&[0.1, 0.0, 0.0], &mut obs).1, "z is 0.02 away");
        assert!(near.step(&[0.0, 0.0, 0.02], &mut obs).1);
    }
}
