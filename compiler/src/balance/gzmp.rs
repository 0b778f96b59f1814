//! The generalized zero-moment point (GZMP) of Harada et al. 2006, "Dynamics and Balance of a
//! Humanoid Robot During Manipulation Tasks" (IEEE T-RO 22(3)), Sec. III and IV-B.
//!
//! The GZMP is the ZMP of the *whole* reaction wrench — feet and hands — computed from the
//! robot's motion alone (mass, CoG p_G, its acceleration, L̇_G), so it may lie outside the feet
//! when a hand leans on something. World frame: z up, gravity g = [0 0 −g]ᵀ, the floor
//! horizontal.
//!
//! - [`gzmp_on_floor`]: the GZMP on a horizontal plane (Definition 1, Eqs. 6–7).
//! - [`gzmp_on_plane`]: on any virtual plane (Definition 2, Eq. 14), e.g.
//!   [`Plane::through_edge`] of the contact hull.
//! - [`GzmpInput::p_g_tilde`]: the point p̃_G of Eq. 21 every GZMP line passes through.
//!
//! The region the GZMP must stay in is in [`super::gzmp_region`].

use nalgebra::{Vector2, Vector3};

use super::BalanceError;

/// Standard gravity [m/s²]: the planner's, [`wbc_model::G`], so that `wbc check` judges a
/// plan under the gravity it was planned for.
pub const STANDARD_GRAVITY: f64 = wbc_model::G;

/// A frictionless point contact between the robot and its environment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Where the robot touches (a sole corner, a hand contact point) [m], world frame.
    pub point: Vector3<f64>,
    /// Unit normal of the environment's surface at `point`, pointing out of the environment
    /// towards the robot: the direction in which the environment can push (n_j of Eq. 8).
    /// +z for the floor; a wall in front of the robot has −x. Need not be normalized.
    pub normal: Vector3<f64>,
}

impl Contact {
    /// A contact on the floor (normal +z).
    pub fn floor(point: Vector3<f64>) -> Self {
        Self {
            point,
            normal: Vector3::z(),
        }
    }
}

/// The robot's motion, all the GZMP depends on (Eqs. 1 and 3). World frame, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GzmpInput {
    /// Total mass M [kg].
    pub mass: f64,
    /// Centre of gravity p_G [m].
    pub p_g: Vector3<f64>,
    /// Its acceleration p̈_G [m/s²].
    pub p_g_ddot: Vector3<f64>,
    /// Rate of change of the angular momentum about the CoG, L̇_G [N m].
    pub l_dot_g: Vector3<f64>,
    /// Magnitude g of gravity, which points along −z [m/s²].
    pub gravity: f64,
}

impl GzmpInput {
    /// The robot at rest with its CoG at `p_g` [m], under standard gravity.
    pub fn at_rest(mass: f64, p_g: Vector3<f64>) -> Self {
        Self {
            mass,
            p_g,
            p_g_ddot: Vector3::zeros(),
            l_dot_g: Vector3::zeros(),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// Checks that every value is finite, mass and gravity are positive, and the vertical
    /// reaction force M (z̈_G + g) is at least `min_vertical_force` [N].
    pub fn validate(&self, min_vertical_force: f64) -> Result<(), BalanceError> {
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        for (ok, what) in [
            (self.mass.is_finite(), "GZMP input: mass"),
            (finite(&self.p_g), "GZMP input: p_G"),
            (finite(&self.p_g_ddot), "GZMP input: p̈_G"),
            (finite(&self.l_dot_g), "GZMP input: L̇_G"),
            (self.gravity.is_finite(), "GZMP input: gravity"),
            (min_vertical_force.is_finite(), "minimum vertical force"),
        ] {
            if !ok {
                return Err(BalanceError::NonFinite { what });
            }
        }
        for (value, what) in [(self.mass, "mass [kg]"), (self.gravity, "gravity [m/s²]")] {
            if value <= 0.0 {
                return Err(BalanceError::NotPositive { what, value });
            }
        }
        let fz = self.reaction_force().z;
        if fz < min_vertical_force {
            return Err(BalanceError::NoVerticalForce {
                fz_n: fz,
                min_n: min_vertical_force,
            });
        }
        Ok(())
    }

    /// p̈_G − g [m/s²].
    fn accel_minus_gravity(&self) -> Vector3<f64> {
        self.p_g_ddot + Vector3::new(0.0, 0.0, self.gravity)
    }

    /// Eq. (1): the reaction force on the robot, f_E = M (p̈_G − g) [N] (the sum of all
    /// contact forces, Eq. 2).
    pub fn reaction_force(&self) -> Vector3<f64> {
        self.mass * self.accel_minus_gravity()
    }

    /// Eq. (3): the reaction moment on the robot about `p` [m],
    /// τ_E = L̇_G + M (p_G − p) × (p̈_G − g) [N m] (the contacts' moment about p, Eq. 4).
    pub fn moment_about(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.l_dot_g + self.mass * (self.p_g - p).cross(&self.accel_minus_gravity())
    }

    /// Eq. (21): p̃_G, the CoG shifted by the horizontal part of L̇_G, the point at CoG height
    /// through which the GZMP lines of every horizontal plane pass (Proposition 3) [m].
    ///
    /// Fails as [`GzmpInput::validate`] does when the vertical reaction force is not positive.
    pub fn p_g_tilde(&self) -> Result<Vector3<f64>, BalanceError> {
        self.validate(f64::MIN_POSITIVE)?;
        let mf = self.reaction_force().z; // M (z̈_G + g)
        Ok(Vector3::new(
            self.p_g.x - self.l_dot_g.y / mf,
            self.p_g.y + self.l_dot_g.x / mf,
            self.p_g.z,
        ))
    }
}

/// Eqs. (6)–(7): the GZMP on the horizontal plane z = `floor_z` [m] (Definition 1),
///
/// x_E = (−L̇_Gy + M x_G (z̈_G + g) − M (z_G − z_E) ẍ_G) / (M (z̈_G + g)),
/// y_E = ( L̇_Gx + M y_G (z̈_G + g) − M (z_G − z_E) ÿ_G) / (M (z̈_G + g)).
///
/// Without hand contact this is the classic (cart-table) ZMP. Fails when an input is not
/// finite, M or g is not positive, or M (z̈_G + g) < `min_vertical_force` [N].
pub fn gzmp_on_floor(
    input: &GzmpInput,
    floor_z: f64,
    min_vertical_force: f64,
) -> Result<Vector2<f64>, BalanceError> {
    input.validate(min_vertical_force)?;
    if !floor_z.is_finite() {
        return Err(BalanceError::NonFinite {
            what: "floor height",
        });
    }
    let m = input.mass;
    let (p, a, l) = (input.p_g, input.p_g_ddot, input.l_dot_g);
    let fz = m * (a.z + input.gravity);
    let h = p.z - floor_z;
    Ok(Vector2::new(
        (-l.y + p.x * fz - m * h * a.x) / fz,
        (l.x + p.y * fz - m * h * a.y) / fz,
    ))
}

/// A plane through `point` [m] with unit `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point of the plane [m].
    pub point: Vector3<f64>,
    /// Unit normal.
    pub normal: Vector3<f64>,
}

impl Plane {
    /// The horizontal plane z = `z` [m], normal +z.
    pub fn horizontal(z: f64) -> Self {
        Self {
            point: Vector3::new(0.0, 0.0, z),
            normal: Vector3::z(),
        }
    }

    /// The virtual plane through the edge X–Y (Definition 2) that is tilted least from the
    /// horizontal: its normal is the part of +z perpendicular to the edge. A horizontal edge
    /// gives the horizontal plane at its height (z_E = z_Ed of Eq. 14).
    ///
    /// Fails with [`BalanceError::NoVirtualPlane`] when the edge is shorter than 1e-9 m or
    /// vertical (every plane through it is vertical).
    pub fn through_edge(p_x: &Vector3<f64>, p_y: &Vector3<f64>) -> Result<Self, BalanceError> {
        let edge = p_x - p_y;
        if !(edge.iter().all(|x| x.is_finite()) && p_y.iter().all(|x| x.is_finite())) {
            return Err(BalanceError::NonFinite { what: "edge" });
        }
        let len = edge.norm();
        if len <= 1e-9 {
            return Err(BalanceError::NoVirtualPlane {
                why: "the edge has no length",
            });
        }
        let u = edge / len;
        let n = Vector3::z() - u * u.z;
        if n.norm() <= 1e-9 {
            return Err(BalanceError::NoVirtualPlane {
                why: "the edge is vertical",
            });
        }
        Ok(Self {
            point: *p_y,
            normal: n.normalize(),
        })
    }
}

/// Definition 2 / Eq. (14): the GZMP on a virtual `plane`, the point p_E of the plane at
/// which the reaction moment τ_E (Eq. 3) has no component tangential to the plane [m].
///
/// With e_z the plane's normal and o its point, τ_E(p) = τ_E(o) − (p − o) × f_E, so
/// p_E = o + e_z × τ_E(o) / (e_z · f_E); on a horizontal plane this is Eq. (14) with
/// E = Dᵀ, i.e. Eqs. (6)–(7). Fails when the input is invalid (see [`GzmpInput::validate`])
/// or the reaction force has less than `min_normal_force` [N] across the plane.
pub fn gzmp_on_plane(
    input: &GzmpInput,
    plane: &Plane,
    min_normal_force: f64,
) -> Result<Vector3<f64>, BalanceError> {
    input.validate(f64::MIN)?;
    let (o, n) = (plane.point, plane.normal);
    if !(o.iter().chain(n.iter()).all(|x| x.is_finite()) && min_normal_force.is_finite()) {
        return Err(BalanceError::NonFinite {
            what: "virtual plane",
        });
    }
    let len = n.norm();
    if len <= 1e-9 {
        return Err(BalanceError::NoVirtualPlane {
            why: "the plane's normal has no length",
        });
    }
    let n = n / len;
    let f_n = n.dot(&input.reaction_force());
    if f_n.abs() < min_normal_force {
        return Err(BalanceError::NoNormalForce {
            force_n: f_n,
            min_n: min_normal_force,
        });
    }
    Ok(o + n.cross(&input.moment_about(&o)) / f_n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn input(p: [f64; 3], a: [f64; 3], l: [f64; 3]) -> GzmpInput {
        GzmpInput {
            mass: 38.0,
            p_g: Vector3::from(p),
            p_g_ddot: Vector3::from(a),
            l_dot_g: Vector3::from(l),
            gravity: STANDARD_GRAVITY,
        }
    }

    #[test]
    fn at_rest_the_gzmp_is_below_the_cog() {
        let i = GzmpInput::at_rest(38.0, Vector3::new(0.03, -0.02, 0.76));
        let z = gzmp_on_floor(&i, 0.0, 1.0).unwrap();
        assert!((z - Vector2::new(0.03, -0.02)).norm() < 1e-15);
        assert_eq!(i.p_g_tilde(), Ok(i.p_g));
    }

    #[test]
    fn eqs_6_7_match_the_cart_table_with_angular_momentum() {
        let i = input([0.1, 0.05, 0.8], [1.2, -0.7, 0.5], [3.0, -2.0, 1.0]);
        let z = gzmp_on_floor(&i, 0.02, 1.0).unwrap();
        let w = i.p_g_ddot.z + i.gravity;
        let h = i.p_g.z - 0.02;
        let x = i.p_g.x - h * i.p_g_ddot.x / w - i.l_dot_g.y / (i.mass * w);
        let y = i.p_g.y - h * i.p_g_ddot.y / w + i.l_dot_g.x / (i.mass * w);
        assert!((z - Vector2::new(x, y)).norm() < 1e-14, "{z:?}");
        // Definition 1: no horizontal moment there.
        let t = i.moment_about(&Vector3::new(z.x, z.y, 0.02));
        assert!(t.x.abs() < 1e-10 && t.y.abs() < 1e-10, "{t:?}");
    }

    #[test]
    fn invalid_inputs_are_typed_errors() {
        let ok = input([0.0, 0.0, 0.8], [0.0; 3], [0.0; 3]);
        let falling = GzmpInput {
            p_g_ddot: Vector3::new(0.0, 0.0, -9.81),
            ..ok
        };
        assert!(matches!(
            gzmp_on_floor(&falling, 0.0, 1.0),
            Err(BalanceError::NoVerticalForce { .. })
        ));
        let nan = GzmpInput {
            l_dot_g: Vector3::new(0.0, f64::NAN, 0.0),
            ..ok
        };
        assert_eq!(
            gzmp_on_floor(&nan, 0.0, 1.0),
            Err(BalanceError::NonFinite {
                what: "GZMP input: L̇_G"
            })
        );
        let massless = GzmpInput { mass: 0.0, ..ok };
        assert!(matches!(
            gzmp_on_floor(&massless, 0.0, 1.0),
            Err(BalanceError::NotPositive { value, .. }) if value == 0.0
        ));
        assert!(matches!(
            gzmp_on_floor(&ok, f64::INFINITY, 1.0),
            Err(BalanceError::NonFinite { .. })
        ));
        let vertical = Plane::through_edge(&Vector3::new(0.0, 0.0, 1.0), &Vector3::zeros());
        assert!(matches!(vertical, Err(BalanceError::NoVirtualPlane { .. })));
        // A plane the reaction force runs along.
        let wall = Plane {
            point: Vector3::new(0.5, 0.0, 0.0),
            normal: Vector3::x(),
        };
        assert!(matches!(
            gzmp_on_plane(&ok, &wall, 1.0),
            Err(BalanceError::NoNormalForce { .. })
        ));
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        #[test]
        fn gzmp_on_a_plane_has_no_tangential_moment_and_reduces_to_eqs_6_7(
            p in (-0.3f64..0.3, -0.3f64..0.3, 0.5f64..1.0),
            a in (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0),
            l in (-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0),
            x in (-0.5f64..0.5, -0.5f64..0.5, 0.0f64..1.2),
            y in (-0.5f64..0.5, -0.5f64..0.5, 0.0f64..1.2),
        ) {
            let i = input([p.0, p.1, p.2], [a.0, a.1, a.2], [l.0, l.1, l.2]);
            let (px, py) = (Vector3::new(x.0, x.1, x.2), Vector3::new(y.0, y.1, y.2));
            let Ok(plane) = Plane::through_edge(&px, &py) else { return Ok(()) };
            prop_assume!(plane.normal.z > 0.3); // the force crosses the plane well
            // The force may run almost along the plane: then there is no GZMP on it, and the
            // typed error says so.
            let e = match gzmp_on_plane(&i, &plane, 1.0) {
                Ok(e) => e,
                Err(BalanceError::NoNormalForce { .. }) => return Ok(()),
                Err(other) => return Err(TestCaseError::fail(format!("{other}"))),
            };
            // On the plane, and the moment there is along its normal (Definition 2).
            prop_assert!(plane.normal.dot(&(e - py)).abs() < 1e-9);
            let t = i.moment_about(&e);
            prop_assert!(t.cross(&plane.normal).norm() < 1e-9 * (1.0 + t.norm()));
            // The plane contains the edge, so Eq. (13)'s τ_E term drops out: the moment about
            // the edge is that of f_E at the GZMP, the same as Eq. (3) taken on the edge.
            let u = (px - py).normalize();
            let m13 = u.dot(&(e - py).cross(&i.reaction_force()));
            let m3 = u.dot(&i.moment_about(&py));
            prop_assert!((m13 - m3).abs() < 1e-9 * (1.0 + m3.abs()), "{} vs {}", m13, m3);
            // A horizontal virtual plane gives Eqs. (6)–(7) at its height.
            let flat = gzmp_on_plane(&i, &Plane::horizontal(x.2), 1.0).unwrap();
            let eq67 = gzmp_on_floor(&i, x.2, 1.0).unwrap();
            prop_assert!((flat.xy() - eq67).norm() < 1e-12 && (flat.z - x.2).abs() < 1e-15);
            // Proposition 3: the GZMPs of all horizontal planes lie on one line through p̃_G
            // along the reaction force.
            let g = i.p_g_tilde().unwrap();
            let f = i.reaction_force();
            prop_assert!((flat - g).cross(&f).norm() < 1e-9 * f.norm());
        }
    }
}
