//! The hands' references: blended to the contact points during the approach, then moving
//! with the object or on the door's arc, and withdrawn from the object's face after a push's
//! release.

use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};

use crate::object::ObjectState;
use crate::profile::min_jerk;
use crate::robot::RobotDescription;
use crate::task::{ActiveHands, TaskSpec};
use crate::timeline::Timeline;
use crate::trajectory::{HandRef, Sample};

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn quat_arr(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The hands' plan: where they touch the object, and how they are turned.
pub(crate) struct HandPlan {
    active: [bool; 2],
    contact_points: [Vector3<f64>; 2],
    initial: [crate::robot::HandPose; 2],
    start: [UnitQuaternion<f64>; 2],
    contact: [UnitQuaternion<f64>; 2],
}

impl HandPlan {
    pub(crate) fn new(spec: &TaskSpec, robot: &RobotDescription, zmp_ref: Vector2<f64>) -> Self {
        let active = match spec.hands.active {
            ActiveHands::Both => [true, true],
            ActiveHands::Right => [true, false],
            ActiveHands::Left => [false, true],
        };
        let contact_points = [-1.0, 1.0].map(|side: f64| {
            Vector3::new(
                spec.hands.contact_x_m,
                zmp_ref.y + side * spec.hands.half_width_m,
                spec.hands.height_m,
            )
        });
        // Hand orientations: from the initial posture, turned about the world y axis by
        // `hands.pitch_rad` at the contact (the default −π/2 points the fingers forward).
        let start = robot.initial_hands.map(|h| {
            UnitQuaternion::from_quaternion(Quaternion::new(
                h.quat[0], h.quat[1], h.quat[2], h.quat[3],
            ))
        });
        let pitch = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), spec.hands.pitch_rad);
        Self {
            active,
            contact_points,
            initial: robot.initial_hands,
            start,
            contact: start.map(|q| pitch * q),
        }
    }

    /// The hands at time `t` [s]: blended (`blend` = s, ds/dt, d²s/dt² of the approach) to
    /// the contact points, then moving with the object (acceleration `a` [m/s²]) or on the
    /// door's arc. Also the hinge angle [rad].
    pub(crate) fn at(
        &self,
        spec: &TaskSpec,
        tl: &Timeline,
        t: f64,
        blend: (f64, f64, f64),
        obj: &ObjectState,
        a: f64,
    ) -> ([HandRef; 2], f64) {
        let (b, db, ddb) = blend;
        let in_contact = t >= tl.contact;
        let mut hands = [HandRef {
            pos: [0.0; 3],
            quat: [1.0, 0.0, 0.0, 0.0],
            vel: [0.0; 3],
            acc: [0.0; 3],
            active: false,
            contact: false,
        }; 2];
        let mut hinge_angle = 0.0;
        for (i, h) in hands.iter_mut().enumerate() {
            let init = self.initial[i];
            h.quat = init.quat;
            h.active = self.active[i];
            if !self.active[i] {
                h.pos = arr3(&init.pos);
                continue;
            }
            let p_c = self.contact_points[i];
            if !in_contact {
                let d = p_c - init.pos;
                h.pos = arr3(&(init.pos + d * b));
                h.vel = arr3(&(d * db));
                h.acc = arr3(&(d * ddb));
                h.quat = quat_arr(&self.start[i].slerp(&self.contact[i], b));
                continue;
            }
            h.quat = quat_arr(&self.contact[i]);
            h.contact = true;
            let straight = p_c + Vector3::new(obj.s, 0.0, 0.0);
            match spec.arc.as_ref().filter(|_| t >= tl.move_end) {
                Some(arc) => {
                    let (phi_s, dphi, ddphi) = min_jerk(t - tl.move_end, arc.duration_s);
                    let phi = arc.angle_rad * phi_s;
                    let (w, alpha) = (arc.angle_rad * dphi, arc.angle_rad * ddphi);
                    let hinge = Vector3::new(arc.hinge_m[0], arc.hinge_m[1], straight.z);
                    let r0 = straight - hinge;
                    let (sn, cs) = phi.sin_cos();
                    let r = Vector3::new(cs * r0.x - sn * r0.y, sn * r0.x + cs * r0.y, 0.0);
                    let tangent = Vector3::new(-r.y, r.x, 0.0);
                    h.pos = arr3(&(hinge + r));
                    h.vel = arr3(&(tangent * w));
                    h.acc = arr3(&(tangent * alpha - r * (w * w)));
                    // The hand turns with the door.
                    h.quat = quat_arr(
                        &(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi)
                            * self.contact[i]),
                    );
                    hinge_angle = phi;
                }
                None => {
                    h.pos = arr3(&straight);
                    h.vel = [obj.v, 0.0, 0.0];
                    h.acc = [a, 0.0, 0.0];
                }
            }
        }
        (hands, hinge_angle)
    }
}

/// How far the hands back off the object's face after the release [m].
pub const WITHDRAW_M: f64 = 0.02;
/// How long they take for it and to take up the CoM's return, at most [s] (in 0.3 s the arms'
/// swing back moved push_box_10kg's measured ZMP 12 mm off the plan's; 9 mm in 0.8 s).
pub const WITHDRAW_S: f64 = 0.8;

/// The hold phase of a push: the released hands leave the object's face and go back with the
/// torso (their x takes up the CoM's return from the release's end, plus [`WITHDRAW_M`], both
/// blended in over [`WITHDRAW_S`] from rest), so that the arms stay in reach while the CoM
/// returns over the feet; left on the face, they stretch out of reach by up to 0.07 m
/// (measured on random push tasks).
pub(crate) fn withdraw_hands(samples: &mut [Sample], release_end: f64, hold_s: f64) {
    let Some(k0) = samples.iter().position(|s| s.t > release_end + 1e-9) else {
        return;
    };
    let com0 = samples[k0 - 1].com.pos[0];
    let hands0 = samples[k0 - 1].hands.map(|h| h.pos[0]);
    let duration = WITHDRAW_S.min(hold_s);
    for s in &mut samples[k0..] {
        let (b, db, ddb) = min_jerk(s.t - release_end, duration);
        let (dx, v, a) = (s.com.pos[0] - com0, s.com.vel[0], s.com.acc[0]);
        // The hands take up the CoM's return by the same blend b (product rule): they leave
        // the face at rest, not at the CoM's speed at once (a step in their velocity jolted
        // the arms and set the body swaying, the ZMP ±12 mm for a second on push_box_10kg).
        let follow = (b * dx, db * dx + b * v, ddb * dx + 2.0 * db * v + b * a);
        for (h, x0) in s.hands.iter_mut().zip(hands0) {
            if !(h.active && h.contact) {
                continue;
            }
            h.contact = false;
            h.pos[0] = x0 + follow.0 - WITHDRAW_M * b;
            h.vel[0] = follow.1 - WITHDRAW_M * db;
            h.acc[0] = follow.2 - WITHDRAW_M * ddb;
        }
    }
}
