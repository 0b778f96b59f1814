//! The plan's balance as `wbc check` judges it (Harada et al. 2006): the generalized ZMP
//! along a planted push or pull, from the plan's CoM and its hands on the object, inside the
//! region its soles and hands give. The timing search never chooses a plan that `wbc check`
//! would refuse: the planned ZMP's margin (the preview's cart-table model) and the GZMP's (the
//! plan's CoM as sampled) differ by a few millimetres at a short approach's start.

use nalgebra::Vector3;
use wbc_compiler::balance::{
    BalanceError, Contact, GzmpInput, MarginScratch, RegionOptions, STANDARD_GRAVITY, gzmp_margin,
};
use wbc_compiler::compile::Compiled;
use wbc_compiler::task::TaskKind;

/// Where a planted plan's GZMP first leaves its region: (time [s], margin [m], negative);
/// `None` when it stays inside, or for a plan that walks (its support changes with the steps)
/// or is no push or pull.
pub fn leaves_region(c: &Compiled) -> Result<Option<(f64, f64)>, BalanceError> {
    let Some(m) = c.motion() else {
        return Ok(None);
    };
    if m.spec.walk.is_some() {
        return Ok(None);
    }
    // The object pushes back on the hands: −x for a push, +x for a pull.
    let normal = match m.spec.kind {
        TaskKind::Push => -Vector3::x(),
        TaskKind::Pull => Vector3::x(),
    };
    let soles: Vec<Contact> = m
        .traj
        .gains
        .support_polygon
        .iter()
        .map(|p| Contact::floor(Vector3::new(p[0], p[1], 0.0)))
        .collect();
    let opts = RegionOptions::default();
    let mut scratch = MarginScratch::default();
    let mut contacts = Vec::with_capacity(soles.len() + 2);
    for s in &m.traj.samples {
        contacts.clear();
        contacts.extend_from_slice(&soles);
        contacts.extend(
            s.hands
                .iter()
                .filter(|h| h.active && h.contact)
                .map(|h| Contact {
                    point: Vector3::from(h.pos),
                    normal,
                }),
        );
        let input = GzmpInput {
            mass: c.robot.mass_kg,
            p_g: Vector3::from(s.com.pos),
            p_g_ddot: Vector3::from(s.com.acc),
            l_dot_g: Vector3::zeros(),
            gravity: STANDARD_GRAVITY,
        };
        let g = gzmp_margin(&contacts, &input, &opts, &mut scratch)?;
        if !g.balanced {
            return Ok(Some((s.t, g.margin)));
        }
    }
    Ok(None)
}
