//! The zero-moment point of a set of contact wrenches on a horizontal plane.

use nalgebra::{Vector2, Vector3};

use super::BalanceError;

/// A contact wrench: force [N] and moment [N m] acting on the robot, both in world
/// coordinates, the moment taken about `point` [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Where the moment is taken (e.g. a force sensor's origin) [m].
    pub point: Vector3<f64>,
    /// Force on the robot [N].
    pub force: Vector3<f64>,
    /// Moment on the robot about `point` [N m].
    pub moment: Vector3<f64>,
}

/// The ZMP of the summed `wrenches` on the horizontal plane z = `plane_z` [m].
///
/// With the total force F and the total moment N about the world origin, the ZMP p on the
/// plane is where the horizontal moment vanishes: N − p × F has no x or y part, so
/// p_x = (p_z F_x − N_y) / F_z and p_y = (N_x + p_z F_y) / F_z.
/// Fails when the vertical force is below `min_fz` [N] (feet in the air) or an input is not
/// finite.
pub fn zmp_on_plane(
    wrenches: &[Wrench],
    plane_z: f64,
    min_fz: f64,
) -> Result<Vector2<f64>, BalanceError> {
    let mut f = Vector3::zeros();
    let mut n = Vector3::zeros();
    for w in wrenches {
        f += w.force;
        n += w.point.cross(&w.force) + w.moment;
    }
    if !(f.iter().chain(n.iter()).all(|x| x.is_finite()) && plane_z.is_finite()) {
        return Err(BalanceError::NonFinite { what: "wrench" });
    }
    if f.z < min_fz {
        return Err(BalanceError::NoVerticalForce {
            fz_n: f.z,
            min_n: min_fz,
        });
    }
    Ok(Vector2::new(
        (plane_z * f.x - n.y) / f.z,
        (n.x + plane_z * f.y) / f.z,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point_force(p: [f64; 3], f: [f64; 3]) -> Wrench {
        Wrench {
            point: Vector3::from(p),
            force: Vector3::from(f),
            moment: Vector3::zeros(),
        }
    }

    #[test]
    fn zmp_of_vertical_point_forces_is_their_centre_of_pressure() {
        let z = zmp_on_plane(
            &[
                point_force([0.1, 0.0, 0.0], [0.0, 0.0, 100.0]),
                point_force([-0.1, 0.2, 0.0], [0.0, 0.0, 300.0]),
            ],
            0.0,
            1.0,
        )
        .unwrap();
        assert!((z - Vector2::new(-0.05, 0.15)).norm() < 1e-15);
    }

    #[test]
    fn moment_taken_elsewhere_moves_the_same_zmp() {
        // One force at (0.03, -0.02, 0) expressed as a wrench about a point 0.1 m above it.
        let p = Vector3::new(0.03, -0.02, 0.0);
        let f = Vector3::new(5.0, -3.0, 200.0);
        let sensor = Vector3::new(0.0, 0.0, 0.1);
        let w = Wrench {
            point: sensor,
            force: f,
            moment: (p - sensor).cross(&f),
        };
        let z = zmp_on_plane(&[w], 0.0, 1.0).unwrap();
        assert!((z - p.xy()).norm() < 1e-12);
    }

    #[test]
    fn no_vertical_force_and_nan_are_errors() {
        assert!(matches!(
            zmp_on_plane(&[point_force([0.0; 3], [1.0, 0.0, 0.5])], 0.0, 1.0),
            Err(BalanceError::NoVerticalForce { .. })
        ));
        assert!(matches!(
            zmp_on_plane(
                &[point_force([f64::NAN, 0.0, 0.0], [0.0, 0.0, 10.0])],
                0.0,
                1.0
            ),
            Err(BalanceError::NonFinite { .. })
        ));
    }
}
