//! HalfCheetah-Vel and Ant-Vel on real MuJoCo physics (SPEC §7).
//!
//! Models: gymnasium's `half_cheetah.xml` and `ant.xml`, installed by
//! `scripts/setup-mujoco.sh`. Frame skip 5 (dt 0.05); forward velocity
//! v = Δx_torso / dt; policy actions clipped to [−10, 10] and scaled by 1/10
//! into ctrlrange [−1, 1]; reward −|v − v*| + 1.0 + 0.05 − ctrl cost
//! (− contact cost for Ant), with the control cost on the scaled control.
//! Reset: qpos0 + U(±0.1), qvel 0.1·N(0, 1). For Ant, cfrc_ext is computed by
//! mj_rnePostConstraint after every step and after reset, so its contact
//! observations are never stale; HalfCheetah reads no contact force and skips it.

use super::{Env, EnvKind};
use crate::error::{Error, Result, invalid};
use crate::numerics::seeds::standard_normal;
use mujoco_rs::prelude::*;
use rmrl_gts_core::Pcg32;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// The two robots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Robot {
    HalfCheetah,
    Ant,
}

pub const FRAME_SKIP: usize = 5;
const ACTION_LIMIT: f64 = 10.0;
const HEALTHY_REWARD: f64 = 0.05;

impl Robot {
    fn file(self) -> &'static str {
        match self {
            Robot::HalfCheetah => "half_cheetah.xml",
            Robot::Ant => "ant.xml",
        }
    }

    pub fn kind(self) -> EnvKind {
        match self {
            Robot::HalfCheetah => EnvKind::HalfcheetahVel,
            Robot::Ant => EnvKind::AntVel,
        }
    }

    pub fn obs_dim(self) -> usize {
        self.kind().obs_dim()
    }

    pub fn act_dim(self) -> usize {
        self.kind().act_dim()
    }

    fn ctrl_cost_weight(self) -> f64 {
        match self {
            Robot::HalfCheetah => 0.05,
            Robot::Ant => 0.5e-2,
        }
    }

    /// The shared model, loaded once per process.
    pub fn model(self) -> Result<Arc<MjModel>> {
        // Kept as text: the error of a failed load is given to every caller.
        static CHEETAH: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
        static ANT: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
        let cell = match self {
            Robot::HalfCheetah => &CHEETAH,
            Robot::Ant => &ANT,
        };
        cell.get_or_init(|| {
            quiet_mujoco_log();
            let path = models_dir().join(self.file());
            MjModel::from_xml(&path).map(Arc::new).map_err(|e| format!("{}: {e} (run scripts/setup-mujoco.sh)", path.display()))
        })
        .clone()
        .map_err(Error::Unavailable)
    }
}

/// `RMRL_GTS_MUJOCO_MODELS`, else the folder setup-mujoco.sh fills.
pub fn models_dir() -> PathBuf {
    std::env::var_os("RMRL_GTS_MUJOCO_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../third_party/mujoco/models"))
}

/// Routes MuJoCo's warnings and errors to stderr instead of MUJOCO_LOG.TXT,
/// dropping its info messages and the known deprecation warning of
/// half_cheetah.xml's `settotalmass`.
fn quiet_mujoco_log() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    fn handler(message: &MjLogMessage) {
        let text = message.subject().to_string();
        if message.level() as i32 >= MjtLogLevel::mjLOG_WARNING as i32 && !text.contains("settotalmass") {
            eprintln!("mujoco: {text}");
        }
    }
    // SAFETY: runs once, before any model is loaded, so no other MuJoCo call is in flight.
    ONCE.call_once(|| unsafe { set_log_handler(handler) });
}

/// One robot running toward a target velocity.
pub struct Velocity {
    robot: Robot,
    target: f64,
    data: MjData<Arc<MjModel>>,
    torso: usize,
    dt: f64,
}

impl Velocity {
    pub fn new(robot: Robot, target: f64) -> Result<Self> {
        let model = robot.model()?;
        let torso = model.name_to_id(MjtObjBase::mjOBJ_BODY, "torso").ok_or_else(|| invalid!("model has no torso body"))?;
        let dt = model.opt().timestep * FRAME_SKIP as f64;
        Ok(Velocity { robot, target, data: MjData::new(model), torso, dt })
    }

    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    /// Sets the state, recomputes the derived quantities (forward dynamics and contact forces).
    pub fn set_state(&mut self, qpos: &[f64], qvel: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward();
        self.contact_forces();
    }

    /// cfrc_ext for the robots that observe it (Ant).
    fn contact_forces(&mut self) {
        if self.robot == Robot::Ant {
            self.data.rne_post_constraint();
        }
    }

    pub fn observe(&self, obs: &mut [f64]) {
        let (qpos, qvel) = (self.data.qpos(), self.data.qvel());
        match self.robot {
            Robot::HalfCheetah => {
                obs[..8].copy_from_slice(&qpos[1..]);
                obs[8..].copy_from_slice(qvel);
            }
            Robot::Ant => {
                obs[..13].copy_from_slice(&qpos[2..]);
                obs[13..27].copy_from_slice(qvel);
                for (o, f) in obs[27..].iter_mut().zip(self.data.cfrc_ext().iter().flatten()) {
                    *o = f.clamp(-1.0, 1.0);
                }
            }
        }
    }

    fn healthy(&self) -> bool {
        match self.robot {
            Robot::HalfCheetah => true,
            Robot::Ant => {
                let q = self.data.qpos();
                q.iter().chain(self.data.qvel()).all(|x| x.is_finite()) && (0.2..=1.0).contains(&q[2])
            }
        }
    }
}

impl Env for Velocity {
    fn reset(&mut self, rng: &mut Pcg32, obs: &mut [f64]) {
        let qpos: Vec<f64> = self.data.model().qpos0().iter().map(|q| q + 0.2 * rng.next_unit() - 0.1).collect();
        let qvel: Vec<f64> = (0..self.data.qvel().len()).map(|_| 0.1 * standard_normal(rng)).collect();
        self.set_state(&qpos, &qvel);
        self.observe(obs);
    }

    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> (f64, bool) {
        let mut ctrl_cost = 0.0;
        for (c, a) in self.data.ctrl_mut().iter_mut().zip(action) {
            *c = a.clamp(-ACTION_LIMIT, ACTION_LIMIT) / ACTION_LIMIT;
            ctrl_cost += *c * *c;
        }
        ctrl_cost *= self.robot.ctrl_cost_weight();
        let x_before = self.data.xpos()[self.torso][0];
        for _ in 0..FRAME_SKIP {
            self.data.step();
        }
        self.contact_forces();
        let velocity = (self.data.xpos()[self.torso][0] - x_before) / self.dt;
        let contact_cost = match self.robot {
            Robot::HalfCheetah => 0.0,
            Robot::Ant => 0.5e-3 * self.data.cfrc_ext().iter().flatten().map(|f| f.clamp(-1.0, 1.0).powi(2)).sum::<f64>(),
        };
        self.observe(obs);
        let healthy = self.healthy();
        let reward = -(velocity - self.target).abs() + 1.0 + if healthy { HEALTHY_REWARD } else { 0.0 } - ctrl_cost - contact_cost;
        (reward, !healthy)
    }
}
