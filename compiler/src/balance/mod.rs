//! Balance geometry: support polygons, the zero-moment point, and the generalized ZMP of a
//! robot whose hands touch its environment (Harada et al. 2006).
//!
//! - [`polygon`], [`zmp`]: the support polygon of the feet and the ZMP of contact wrenches.
//! - [`hull3d`]: the 3-D convex hull of the contact points.
//! - [`gzmp`]: the GZMP on the floor and on a virtual plane (Eqs. 6–7, Definition 2, Eq. 14).
//! - [`gzmp_edge`]: rotation about a hull edge (Propositions 1–2, Eqs. 11–15).
//! - [`gzmp_region`]: the region of the GZMP on the floor and the margin to it (Proposition 3,
//!   Theorem 1).

pub mod gzmp;
pub mod gzmp_edge;
pub mod gzmp_region;
pub mod hull3d;
pub mod polygon;
pub mod zmp;

pub use gzmp::{Contact, GzmpInput, Plane, STANDARD_GRAVITY, gzmp_on_floor, gzmp_on_plane};
pub use gzmp_edge::{EdgeAnalysis, EdgeMoment, Mobility, Sense, analyze_edge, edge_moment};
pub use gzmp_region::{
    BoundaryLine, GzmpAnalysis, GzmpMargin, GzmpRegion, MarginScratch, RegionOptions, Side,
    analyze, gzmp_margin,
};
pub use hull3d::{ConvexHull3, HullFace};
pub use polygon::ConvexPolygon;
pub use zmp::{Wrench, zmp_on_plane};

/// Why a balance quantity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BalanceError {
    /// The contacts carry (almost) no vertical force, so the ZMP is undefined.
    #[error("vertical contact force {fz_n:.3} N is below {min_n:.3} N: the ZMP is undefined")]
    NoVerticalForce {
        /// Total vertical force [N].
        fz_n: f64,
        /// Smallest vertical force accepted [N].
        min_n: f64,
    },
    /// An input value is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// Fewer than three non-collinear points: no polygon with an inside.
    #[error("the support points span no area ({n} points, all collinear or coincident)")]
    DegeneratePolygon {
        /// Number of points given.
        n: usize,
    },
    /// Fewer than three distinct contact points, or all on one line: no hull to rotate about.
    #[error("the {n} contact points are coincident or collinear: their convex hull has no area")]
    DegenerateHull {
        /// Number of points given.
        n: usize,
    },
    /// A quantity that must be positive is not.
    #[error("{what} = {} must be positive", wbc_model::number::Short(*.value))]
    NotPositive {
        /// Which quantity, with its unit.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A contact normal has (almost) no length, so it gives no direction.
    #[error("the normal of contact {index} has length {norm:e}: no direction")]
    ZeroNormal {
        /// Index of the contact.
        index: usize,
        /// Its length.
        norm: f64,
    },
    /// The CoG is not above the floor, so nothing projects from it onto the floor.
    #[error("the CoG is {height_m:.4} m above the floor: it must be above it")]
    CogNotAboveFloor {
        /// Height of the CoG above the floor [m].
        height_m: f64,
    },
    /// The reaction force (almost) runs along a virtual plane: no GZMP on it.
    #[error(
        "the reaction force across the plane, {force_n:.3} N, is below {min_n:.3} N: no GZMP on it"
    )]
    NoNormalForce {
        /// Reaction force along the plane's normal [N].
        force_n: f64,
        /// Smallest accepted [N].
        min_n: f64,
    },
    /// No virtual plane can be put through an edge.
    #[error("no virtual plane through the edge: {why}")]
    NoVirtualPlane {
        /// Why not.
        why: &'static str,
    },
}
