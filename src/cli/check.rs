//! `wbc check`: the generalized ZMP and its region (Harada et al. 2006) along a compiled plan,
//! from the first contact on, and the plan-to-play contract that `wbc compile` checks: the
//! plan through the player's own controller against an ideal robot (every limb in reach),
//! then, for a planted push, its plays in MuJoCo against the ends of its mass tolerance
//! (`wbc_player::fastest::trial`); for other plans the ZMP inside the feet for any force the
//! hands may really deliver (`wbc_compiler::options::FORCE_FRACTION_RANGE`), and a door's play.
//! The contacts: the support polygon's corners on the floor, and each active hand while it
//! touches the object, with the object's face normal (−x when pushing, +x when pulling).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;
use wbc_compiler::balance::{Contact, GzmpInput, RegionOptions, STANDARD_GRAVITY, analyze};
use wbc_compiler::format::{PlanFile, PlanKind, WbcFile};
use wbc_compiler::task::TaskSpec;
use wbc_model::number::Short;
use wbc_player::contract::{DryRunPlan, dry_run};
use wbc_player::control::ControllerOptions;
use wbc_player::fastest::trial;
use wbc_player::sim::trial::MujocoTrial;

use super::{Outcome, emit, emit_json};

/// `wbc check` arguments.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// A push, pull or walk plan written by `wbc compile`.
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct CheckReport {
    file: String,
    samples: usize,
    /// Whether the GZMP stays inside its region at every sample.
    balanced: bool,
    /// The first time a hand touches the object [s] (`null`: never).
    first_contact_s: Option<f64>,
    /// Smallest signed margin of the GZMP inside the region from the first contact on (the
    /// whole plan without one) [m] and when [s].
    margin_min_m: f64,
    margin_min_at_s: f64,
    /// Whether the plan keeps the contract (the bundled HRP-4's controller and force range;
    /// `null` for a plan made for another model).
    feasible: Option<bool>,
    /// Where a limb cannot, with the joint and the amount.
    infeasible: Option<String>,
    /// What the contract checked, when it was kept.
    #[serde(skip)]
    contract_kept: String,
    /// What the robot will do differently from the plan without breaking the contract.
    warnings: Vec<String>,
    /// The joint nearest its effort limit (static: gravity and the planned hand force).
    torque_max: Option<TorqueMax>,
    /// First time the GZMP leaves the region [s], with the margin then [m].
    first_unbalanced_s: Option<f64>,
    first_unbalanced_margin_m: Option<f64>,
    /// The ZMP of the feet alone (the classic test), its smallest margin [m]: negative where
    /// only the hands' contact keeps the robot up.
    feet_only_margin_min_m: f64,
    /// When [s].
    feet_only_margin_min_at_s: f64,
}

/// The GZMP analysis at every sample of a compiled push or pull plan, and the feet's own
/// support polygon.
pub struct Along {
    /// (trajectory time [s], analysis).
    pub samples: Vec<(f64, wbc_compiler::balance::GzmpAnalysis)>,
    /// The feet's support polygon at the stance.
    pub feet: wbc_compiler::balance::ConvexPolygon,
    /// A plan that walks: the support polygon of the feet it has on the floor, per sample.
    pub feet_by_sample: Vec<wbc_compiler::balance::ConvexPolygon>,
}

impl Along {
    /// The feet's support polygon at sample `k`.
    pub fn feet_at(&self, k: usize) -> &wbc_compiler::balance::ConvexPolygon {
        self.feet_by_sample.get(k).unwrap_or(&self.feet)
    }
}

/// A walking plan's support polygons, one per sample, from the bundled HRP-4's soles (the
/// plan file carries the feet, not the soles' outlines).
fn walking_polygons(
    file: &std::path::Path,
    plan: &PlanFile,
) -> Result<Vec<wbc_compiler::balance::ConvexPolygon>> {
    if plan.feet[0].is_empty() {
        return Ok(Vec::new());
    }
    let meta = &plan.metadata;
    let robot = wbc_compiler::compile::Robot::hrp4();
    if meta.model_sha256 != wbc_compiler::format::sha256_hex(robot.text.as_bytes()) {
        bail!(
            "{}: a plan that walks is checked with the bundled HRP-4's soles; this one was made for model {}",
            file.display(),
            meta.model_name
        );
    }
    let desc = robot.describe(&meta.spec()?.initial_key)?;
    let mut out = Vec::with_capacity(plan.feet[0].len());
    for ((t, r), (_, l)) in plan.feet[0].iter().zip(&plan.feet[1]) {
        let mut poly = wbc_compiler::balance::ConvexPolygon::default();
        wbc_compiler::walk::gait::support_polygon(&desc, &[*r, *l], &mut poly)
            .with_context(|| format!("{}: the feet at t = {t:.3} s", file.display()))?;
        out.push(poly);
    }
    Ok(out)
}

/// The push or pull plan in `file` (read from `path`); another kind of file is an error.
pub fn plan_of(file: WbcFile, path: &std::path::Path) -> Result<PlanFile> {
    match file {
        WbcFile::Plan(p) => Ok(*p),
        WbcFile::Kick(k) => bail!(
            "{}: task_kind = \"{}\": the GZMP analysis takes push or pull plans",
            path.display(),
            k.metadata.task_kind.name()
        ),
        WbcFile::Log(_) => bail!(
            "{}: a `wbc play` log: the GZMP analysis takes a plan from wbc compile",
            path.display()
        ),
    }
}

/// Runs the GZMP analysis along `plan` (read from `file`).
pub fn gzmp_along(file: &std::path::Path, plan: &PlanFile) -> Result<Along> {
    let meta = &plan.metadata;
    let normal = match meta.task_kind {
        PlanKind::Push => -Vector3::x(),
        PlanKind::Pull => Vector3::x(),
        k @ (PlanKind::Kick | PlanKind::Walk) => bail!(
            "{}: task_kind = \"{}\": the GZMP analysis takes push or pull plans",
            file.display(),
            k.name()
        ),
    };
    let mass = meta.robot_mass_kg;
    let gains = meta
        .gains
        .as_ref()
        .with_context(|| format!("{}: gains missing", file.display()))?;
    let polygon: Vec<Vector2<f64>> = gains
        .support_polygon
        .iter()
        .map(|p| Vector2::new(p[0], p[1]))
        .collect();
    let feet = wbc_compiler::balance::ConvexPolygon::hull_of(&polygon)?;
    if plan.com.is_empty() {
        bail!("{}: no /com channel", file.display());
    }
    let opts = RegionOptions::default();
    let feet_by_sample = walking_polygons(file, plan)?;
    let mut contacts = Vec::with_capacity(polygon.len() + 2);
    let mut samples = Vec::with_capacity(plan.com.len());
    for (k, (t, com)) in plan.com.iter().enumerate() {
        let t = *t;
        contacts.clear();
        let vertices = feet_by_sample.get(k).map_or(&polygon[..], |p| p.vertices());
        contacts.extend(
            vertices
                .iter()
                .map(|p| Contact::floor(Vector3::new(p.x, p.y, 0.0))),
        );
        for h in &plan.hands {
            if let Some((_, hand)) = h.get(k)
                && hand.active
                && hand.contact
            {
                contacts.push(Contact {
                    point: Vector3::from(hand.pos),
                    normal,
                });
            }
        }
        let input = GzmpInput {
            mass,
            p_g: Vector3::from(com.pos),
            p_g_ddot: Vector3::from(com.acc),
            l_dot_g: Vector3::zeros(),
            gravity: STANDARD_GRAVITY,
        };
        samples.push((
            t,
            analyze(&contacts, &input, &opts).with_context(|| format!("t = {t:.3} s"))?,
        ));
    }
    Ok(Along {
        samples,
        feet,
        feet_by_sample,
    })
}

/// The contract's verdict on `plan` (the file `path`), as `wbc compile` gives it: the plan
/// through the player's controller (the dry run), then, for a push (planted or walking), its
/// plays in MuJoCo against the ends of its mass tolerance; otherwise the planner's
/// force-range check (and a pull's play against its own object). `None` for a plan made for another model than the
/// bundled HRP-4. `Ok` carries the verifier's warnings.
fn contract(plan: &PlanFile, polygon: &[Vector2<f64>], path: &Path) -> Result<Option<Contract>> {
    let meta = &plan.metadata;
    let robot = wbc_compiler::compile::Robot::hrp4();
    if meta.model_sha256 != wbc_compiler::format::sha256_hex(robot.text.as_bytes()) {
        return Ok(None);
    }
    let spec = meta.spec()?;
    let samples = plan.samples();
    let feet = wbc_compiler::balance::ConvexPolygon::hull_of(polygon)?;
    let support: Vec<[f64; 2]> = polygon.iter().map(|p| [p.x, p.y]).collect();
    let dry = DryRunPlan::new(spec, &samples, meta.dt_s, &support, meta.hand_goal_x_m);
    let run = dry_run(&robot.model, &dry, ControllerOptions::default())?;
    // A push or a cart's pull, planted or walking, is played against its mass tolerance; the
    // rest (a door's pull, a plan MuJoCo cannot play) is held to the force range. A plan that walks had its force range
    // checked against each sample's support polygon by the planner, if at all; the stance's
    // polygon is not its support once it steps.
    let dry = run.verdict().map(|v| v.warnings).map_err(|e| e.to_string());
    // The plays cost seconds: only for a plan the dry run accepts, as compile plays them.
    let plays = match &dry {
        Ok(_) => Some(trial::verdict(spec, path, &MujocoTrial, trial::GIVEN)),
        _ => None,
    };
    let played_push = spec.mass_sets_force()
        && matches!(plays, Some(Ok(_)) | Some(Err(trial::NotPlayed::Refused(_))));
    let range = if spec.walk.is_some() || played_push || dry.is_err() {
        Ok(())
    } else {
        wbc_compiler::plan::check_force_range(spec, &feet, &samples, meta.robot_mass_kg)
    };
    let verdict = match (range, dry, plays) {
        (Err(e), _, _) => Err(e.to_string()),
        (Ok(()), Err(e), _) => Err(e),
        (Ok(()), Ok(_), Some(Err(trial::NotPlayed::Refused(r)))) => Err(r.to_string()),
        (Ok(()), Ok(warnings), _) => Ok(warnings),
    };
    let torque = run
        .effort
        .iter()
        .max_by(|a, b| a.ratio.total_cmp(&b.ratio))
        .map(|e| TorqueMax {
            joint: e.name.clone(),
            percent_of_limit: 100.0 * e.ratio,
            at_s: e.at_s,
        });
    Ok(Some(Contract { verdict, torque }))
}

/// `wbc check` of a walk: the contract `wbc compile` gives it, its play on the floor in
/// headless MuJoCo (exit 1 when it falls).
fn check_walk(args: &CheckArgs) -> Result<Outcome> {
    use wbc_player::fastest::trial::Trial;
    let w = MujocoTrial
        .play_walk(&args.file)
        .map_err(|e| anyhow::anyhow!("{}: the walk cannot be played: {e}", args.file.display()))?;
    let fell = w.fell.as_ref().map(|(t, why)| (*t, why.clone()));
    let strays = fell
        .is_none()
        .then(|| wbc_player::fastest::walk::strays(&w))
        .flatten();
    if args.json {
        emit_json(&serde_json::json!({
            "file": args.file.display().to_string(),
            "kind": "walk",
            "feasible": fell.is_none(),
            "fell_at_s": fell.as_ref().map(|f| f.0),
            "fall_reason": fell.as_ref().map(|f| f.1.clone()),
            "zmp_margin_min_m": w.zmp_margin_min_m,
            "distance_m": w.distance_m,
            "landing_error_max_m": w.landing_error_max_m,
            "warning": strays,
        }))?;
    } else {
        let mut o = String::new();
        w!(o, "{}: a walk", args.file.display());
        match &fell {
            Some((t, why)) => w!(
                o,
                "contract      REFUSED: it falls in MuJoCo at {t:.2} s: {why}"
            ),
            None => w!(
                o,
                "contract      it walks in MuJoCo without a fall: ZMP margin {:.4} m min, {:.3} m walked",
                w.zmp_margin_min_m,
                w.distance_m
            ),
        }
        if let Some(why) = &strays {
            w!(o, "warning       {why}");
        }
        emit(&o)?;
    }
    Ok(if fell.is_none() {
        Outcome::Success
    } else {
        Outcome::CheckFailed
    })
}

/// What the contract checks of a plan of `spec`, for the verdict's line.
fn kept(spec: &TaskSpec) -> String {
    let limbs = "every limb follows the plan";
    if spec.walk.is_some() {
        return format!("{limbs}; the ZMP stays inside the feet while walking");
    }
    if spec.mass_sets_force() {
        let [low, high] = spec.object.mass_tolerance();
        format!(
            "{limbs}; it stands in MuJoCo against {}–{}× the planned mass",
            Short(low),
            Short(high)
        )
    } else {
        format!(
            "{limbs}; the ZMP stays inside for {:.0}–{:.0} % of the planned force; it stands in MuJoCo against its door",
            wbc_compiler::options::FORCE_FRACTION_RANGE.0 * 100.0,
            wbc_compiler::options::FORCE_FRACTION_RANGE.1 * 100.0
        )
    }
}

/// The contract's verdict on a plan: `Ok` with the verifier's warnings, or why not.
struct Contract {
    verdict: Result<Vec<String>, String>,
    torque: Option<TorqueMax>,
}

/// The joint nearest its effort limit in the dry run.
#[derive(Serialize, Clone)]
struct TorqueMax {
    joint: String,
    /// Its largest static torque, in per cent of its effort limit.
    percent_of_limit: f64,
    /// When [s].
    at_s: f64,
}

pub fn run(args: CheckArgs) -> Result<Outcome> {
    let file = WbcFile::read(&args.file)?;
    if let WbcFile::Kick(k) = &file
        && k.metadata.task_kind == PlanKind::Walk
    {
        return check_walk(&args);
    }
    let plan = plan_of(file, &args.file)?;
    let along = gzmp_along(&args.file, &plan)?;
    let first_contact = plan.hands[0]
        .iter()
        .chain(&plan.hands[1])
        .filter(|(_, h)| h.active && h.contact)
        .map(|(t, _)| *t)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
    let contract = contract(&plan, along.feet.vertices(), &args.file)?;
    let contract_kept = kept(plan.metadata.spec()?);
    let torque = contract.as_ref().and_then(|c| c.torque.clone());
    let verdict = contract.map(|c| c.verdict);
    let mut report = CheckReport {
        file: args.file.display().to_string(),
        samples: along.samples.len(),
        balanced: true,
        first_contact_s: first_contact,
        margin_min_m: f64::INFINITY,
        margin_min_at_s: 0.0,
        feasible: verdict.as_ref().map(Result::is_ok),
        contract_kept,
        infeasible: verdict.clone().and_then(Result::err),
        warnings: verdict.and_then(Result::ok).unwrap_or_default(),
        torque_max: torque,
        first_unbalanced_s: None,
        first_unbalanced_margin_m: None,
        feet_only_margin_min_m: f64::INFINITY,
        feet_only_margin_min_at_s: 0.0,
    };
    for (k, (t, a)) in along.samples.iter().enumerate() {
        if a.margin < report.margin_min_m && first_contact.is_none_or(|c| *t >= c) {
            report.margin_min_m = a.margin;
            report.margin_min_at_s = *t;
        }
        let feet_only = along.feet_at(k).signed_distance(&a.gzmp);
        if feet_only < report.feet_only_margin_min_m {
            report.feet_only_margin_min_m = feet_only;
            report.feet_only_margin_min_at_s = *t;
        }
        if !a.balanced && report.first_unbalanced_s.is_none() {
            report.balanced = false;
            report.first_unbalanced_s = Some(*t);
            report.first_unbalanced_margin_m = Some(a.margin);
        }
    }
    if args.json {
        emit_json(&report)?;
    } else {
        let mut o = String::new();
        w!(o, "{}: {} samples", report.file, report.samples);
        w!(
            o,
            "GZMP margin   {:.4} m min, at {:.3} s (inside the GZMP region{})",
            report.margin_min_m,
            report.margin_min_at_s,
            report.first_contact_s.map_or(String::new(), |t| format!(
                ", from the first contact at {t:.3} s"
            ))
        );
        w!(
            o,
            "feet alone    {:.4} m min, at {:.3} s (the classic ZMP test; < 0 where the hands hold the robot)",
            report.feet_only_margin_min_m,
            report.feet_only_margin_min_at_s
        );
        match (report.first_unbalanced_s, report.first_unbalanced_margin_m) {
            (Some(t), Some(m)) => w!(
                o,
                "verdict       LEAVES the region at {t:.3} s (margin {m:.4} m)"
            ),
            _ => w!(o, "verdict       balanced throughout"),
        }
        match (&report.feasible, &report.infeasible) {
            (Some(false), Some(why)) => w!(o, "contract      REFUSED: {why}"),
            (Some(_), _) => w!(o, "contract      {}", report.contract_kept),
            _ => w!(
                o,
                "contract      not checked (a plan for another robot model)"
            ),
        }
        if let Some(t) = &report.torque_max {
            w!(
                o,
                "torque        {} at {:.0} % of its effort limit at {:.3} s (static: gravity and the planned hand force)",
                t.joint,
                t.percent_of_limit,
                t.at_s
            );
        }
        for warning in &report.warnings {
            w!(o, "warning       {warning}");
        }
        emit(&o)?;
    }
    Ok(if report.balanced && report.feasible != Some(false) {
        Outcome::Success
    } else {
        Outcome::CheckFailed
    })
}
