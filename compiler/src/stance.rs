//! The stance: where the feet stand, their support polygon and the ZMP reference.

use nalgebra::Vector2;

use crate::balance::ConvexPolygon;
use crate::error::PlanError;
use crate::robot::RobotDescription;
use crate::task::TaskSpec;

/// The sole frame origins (x, y) of the stance: the spec's, else the initial posture's [m].
pub fn stance_feet(spec: &TaskSpec, robot: &RobotDescription) -> [Vector2<f64>; 2] {
    [
        spec.stance
            .right_m
            .map_or(robot.initial_feet[0], Vector2::from),
        spec.stance
            .left_m
            .map_or(robot.initial_feet[1], Vector2::from),
    ]
}

/// The support polygon and the ZMP reference of the stance [m].
pub(crate) fn stance(
    spec: &TaskSpec,
    robot: &RobotDescription,
) -> Result<(ConvexPolygon, Vector2<f64>), PlanError> {
    let feet = stance_feet(spec, robot);
    let mut corners = [Vector2::zeros(); 8];
    for (i, (f, sole)) in feet.iter().zip(&robot.soles).enumerate() {
        corners[4 * i..4 * i + 4].copy_from_slice(&sole.corners(f));
    }
    let polygon = ConvexPolygon::hull_of(&corners)?;
    let centre = (feet[0] + robot.soles[0].centre + feet[1] + robot.soles[1].centre) / 2.0;
    Ok((polygon, spec.stance.zmp_m.map_or(centre, Vector2::from)))
}
