//! The base's attitude as HRP-4 estimates it: its IMU's gyro integrated from the attitude at
//! the start (the robot starts standing still, where the accelerometer gives the tilt).
//!
//! MuJoCo's gyro is noiseless, so the integration drifts only by its own error (first order,
//! at the physics rate: below 1e-5 rad over a minute of the probe). A real robot would fuse
//! the accelerometer to bound the drift.

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::SimError;

/// The integrated attitude of the base (the body that carries the IMU).
#[derive(Debug, Clone, Copy)]
pub struct Attitude {
    gyro_adr: usize,
    /// The IMU site's orientation in the world, as estimated (a unit quaternion, renormalised
    /// at each step: rounding does not accumulate).
    q_site: UnitQuaternion<f64>,
    /// The site's orientation in the base frame (fixed: the IMU is bolted to the base).
    site_in_base: Matrix3<f64>,
}

impl Attitude {
    /// The gyro `imu_gyro` on the site `imu` of body `base`, starting from the attitude in
    /// `data` (after a forward pass).
    pub fn new<M: ModelType>(
        model: &MjModel,
        data: &MjData<M>,
        base: usize,
    ) -> Result<Self, SimError> {
        let sensor = model
            .name_to_id(MjtObjBase::mjOBJ_SENSOR, "imu_gyro")
            .ok_or_else(|| SimError::Missing {
                kind: "sensor",
                name: "imu_gyro".into(),
                why: "the base's attitude estimate",
            })?;
        let site = model.sensor_objid()[sensor] as usize;
        let r_site = Matrix3::from_row_slice(&data.site_xmat()[site]);
        let r_base = Matrix3::from_row_slice(&data.xmat()[base]);
        Ok(Self {
            gyro_adr: model.sensor_adr()[sensor] as usize,
            q_site: UnitQuaternion::from_matrix(&r_site),
            site_in_base: r_base.transpose() * r_site,
        })
    }

    /// Integrates the gyro's reading in `data` over `dt` [s].
    pub fn update<M: ModelType>(&mut self, data: &MjData<M>, dt: f64) {
        let s = data.sensordata();
        let w = Vector3::new(s[self.gyro_adr], s[self.gyro_adr + 1], s[self.gyro_adr + 2]);
        if w.iter().all(|x| x.is_finite()) {
            // The gyro reads in the site frame: R ← R exp([ω]× dt).
            self.q_site *= UnitQuaternion::from_scaled_axis(w * dt);
            self.q_site.renormalize_fast();
        }
    }

    /// The base's estimated orientation in the world.
    pub fn base_rot(&self) -> Matrix3<f64> {
        self.q_site.to_rotation_matrix().into_inner() * self.site_in_base.transpose()
    }
}
