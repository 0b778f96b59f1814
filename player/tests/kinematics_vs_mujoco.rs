//! Our pure-Rust kinematics against MuJoCo's, at 1000 random in-limit configurations with a
//! random base pose: link and site poses, whole-body CoM, link Jacobians, and the momentum
//! matrices of thesis Eq. (1), all within 1e-9.

use mujoco_rs::prelude::MjtObjBase;
use nalgebra::{Matrix3, UnitQuaternion};
use wbc_model::RobotModel;
use wbc_model::assets;
use wbc_model::kinematics::{
    KinematicsData, Matrix6xN, Momentum, forward_kinematics, link_jacobian, momentum_matrices,
    site_pose, skew,
};
use wbc_player::sim::load;

const TOL: f64 = 1e-9;
const CONFIGS: usize = 1000;

use wbc_model::workloads;

fn max_abs_diff(a: impl IntoIterator<Item = f64>, b: impl IntoIterator<Item = f64>) -> f64 {
    a.into_iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn kinematics_and_momentum_match_mujoco() {
    let ours = RobotModel::hrp4();
    let mj = load::load_bundled(assets::HRP4).unwrap();
    let nv = mj.ffi().nv as usize;
    assert_eq!(nv, ours.nv());
    let mut data = mj.make_data();
    let mut kin = KinematicsData::new(&ours);
    let mut mom = Momentum::new(&ours);
    let mut jac = Matrix6xN::zeros(ours.nv());

    // Name maps: our link → MuJoCo body, our site → MuJoCo site, our joint → MuJoCo dof.
    let body = |n: &str| mj.name_to_id(MjtObjBase::mjOBJ_BODY, n).unwrap();
    let bodies: Vec<usize> = ours.links.iter().map(|l| body(&l.name)).collect();
    let sites: Vec<usize> = ours
        .sites
        .iter()
        .map(|s| mj.name_to_id(MjtObjBase::mjOBJ_SITE, &s.name).unwrap())
        .collect();
    let dofs: Vec<usize> = ours
        .joints
        .iter()
        .map(|j| {
            let id = mj.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name).unwrap();
            mj.jnt_dofadr()[id] as usize
        })
        .collect();
    let qadr: Vec<usize> = ours
        .joints
        .iter()
        .map(|j| {
            mj.jnt_qposadr()[mj.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name).unwrap()] as usize
        })
        .collect();
    let waist = bodies[0];
    let mut angmom = vec![0.0; 3 * nv];
    let mut jac_com = vec![0.0; 3 * nv];

    let mut worst = [0.0f64; 6];
    for s in workloads::states(&ours, CONFIGS, 0x5eed_2026) {
        let quat = UnitQuaternion::from_matrix(&s.base_rot);
        {
            let qpos = data.qpos_mut();
            qpos[..3].copy_from_slice(s.base_pos.as_slice());
            qpos[3..7].copy_from_slice(&[quat.w, quat.i, quat.j, quat.k]);
            for (i, &a) in qadr.iter().enumerate() {
                qpos[a] = s.q[i];
            }
        }
        data.kinematics();
        data.com_pos();
        forward_kinematics(&ours, &s, &mut kin);
        momentum_matrices(&ours, &kin, &mut mom);

        // Link poses.
        for (i, &b) in bodies.iter().enumerate() {
            let e_p = max_abs_diff(kin.link_pos[i].iter().copied(), data.xpos()[b]);
            let r = Matrix3::from_row_slice(&data.xmat()[b]);
            let e_r = (kin.link_rot[i] - r).abs().max();
            worst[0] = worst[0].max(e_p).max(e_r);
        }
        // Site poses.
        for (i, &st) in sites.iter().enumerate() {
            let (p, r) = site_pose(&ours, &kin, i);
            let e = max_abs_diff(p.iter().copied(), data.site_xpos()[st]).max(
                (r - Matrix3::from_row_slice(&data.site_xmat()[st]))
                    .abs()
                    .max(),
            );
            worst[1] = worst[1].max(e);
        }
        // Whole-body CoM.
        worst[2] = worst[2].max(max_abs_diff(
            kin.com().iter().copied(),
            data.subtree_com()[waist],
        ));

        // Link Jacobians. MuJoCo's free-joint columns: 3 translations (world), 3 rotations
        // about the base's own axes, so our ω_B columns times R_B.
        for (i, &b) in bodies.iter().enumerate() {
            link_jacobian(&ours, &kin, i, &mut jac);
            let (jp, jr) = data.jac_body(true, true, b);
            let mut e: f64 = 0.0;
            for row in 0..3 {
                for (jm, off) in [(&jp, 0), (&jr, 3)] {
                    let ours_row = jac.row(off + row);
                    for c in 0..3 {
                        e = e.max((ours_row[c] - jm[row * nv + c]).abs());
                    }
                    let rot = ours_row.columns(3, 3) * s.base_rot;
                    for c in 0..3 {
                        e = e.max((rot[c] - jm[row * nv + 3 + c]).abs());
                    }
                    for (j, &d) in dofs.iter().enumerate() {
                        e = e.max((ours_row[6 + j] - jm[row * nv + d]).abs());
                    }
                }
            }
            worst[3] = worst[3].max(e);
        }

        // Linear momentum: P = m (J_com qvel), so [m E, −m [r]× , M_θ] = m J_com.
        data.jac_subtree_com_into(waist, &mut jac_com);
        let m = mom.mass;
        let rot_cols = -m * skew(&mom.r_b_to_c) * s.base_rot;
        let mut e: f64 = 0.0;
        for row in 0..3 {
            for c in 0..3 {
                let lin = if row == c { m } else { 0.0 };
                e = e.max((lin - m * jac_com[row * nv + c]).abs());
                e = e.max((rot_cols[(row, c)] - m * jac_com[row * nv + 3 + c]).abs());
            }
            for (j, &d) in dofs.iter().enumerate() {
                e = e.max((mom.m_theta[(row, j)] - m * jac_com[row * nv + d]).abs());
            }
        }
        worst[4] = worst[4].max(e);

        // Angular momentum about the CoM: [0, Ĩ, H_θ] = MuJoCo's angular momentum matrix.
        data.angmom_mat_into(waist, &mut angmom);
        let rot_cols = mom.inertia * s.base_rot;
        let mut e: f64 = 0.0;
        for row in 0..3 {
            for c in 0..3 {
                e = e.max(angmom[row * nv + c].abs());
                e = e.max((rot_cols[(row, c)] - angmom[row * nv + 3 + c]).abs());
            }
            for (j, &d) in dofs.iter().enumerate() {
                e = e.max((mom.h_theta[(row, j)] - angmom[row * nv + d]).abs());
            }
        }
        worst[5] = worst[5].max(e);
    }
    let names = [
        "link poses",
        "site poses",
        "CoM",
        "link Jacobians",
        "M_θ / P",
        "Ĩ, H_θ / L",
    ];
    for (w, n) in worst.iter().zip(names) {
        println!("{n}: max error {w:.3e}");
        assert!(
            *w < TOL,
            "{n}: max error {w:.3e} over {CONFIGS} configurations"
        );
    }
}

#[test]
fn the_reader_matches_mujoco_on_masses_and_limits() {
    let ours = RobotModel::hrp4();
    let mj = load::load_bundled(assets::HRP4).unwrap();
    assert!((ours.mass - mj.body_subtreemass()[1]).abs() < 1e-9);
    assert_eq!(ours.links.len() + 1, mj.ffi().nbody as usize);
    for j in &ours.joints {
        let id = mj.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name).unwrap();
        assert_eq!([j.lower, j.upper], mj.jnt_range()[id], "{}", j.name);
        assert_eq!(j.velocity_limit, mj.jnt_user()[id], "{}", j.name);
        assert_eq!(j.effort_limit, mj.jnt_actfrcrange()[id][1], "{}", j.name);
        let servo = mj.actuator_trnid().iter().position(|t| t[0] as usize == id);
        let kp = servo.map_or(0.0, |a| mj.actuator_gainprm()[a][0]);
        assert_eq!(j.servo_kp, kp, "{}: servo stiffness", j.name);
    }
    for l in &ours.links {
        let b = mj.name_to_id(MjtObjBase::mjOBJ_BODY, &l.name).unwrap();
        assert!((l.mass - mj.body_mass()[b]).abs() < 1e-12, "{}", l.name);
        let parent = mj.body_parentid()[b] as usize;
        match l.parent {
            None => assert_eq!(parent, 0),
            Some(p) => assert_eq!(
                ours.links[p].name,
                mj.id_to_name(MjtObjBase::mjOBJ_BODY, parent).unwrap()
            ),
        }
    }
}
