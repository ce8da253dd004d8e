//! Where every channel goes in a recording (the entity tree), how it is drawn, and the
//! default layout (blueprint).
//!
//! | channel (FMU output) | entity path |
//! | --- | --- |
//! | plant `q[i]` / controller `q_des[i]` | `joints/q{i}/actual` / `joints/q{i}/desired` |
//! | plant `qd[i]` / controller `qd_des[i]` | `velocities/qd{i}/actual` / `velocities/qd{i}/desired` |
//! | plant `qdd[i]` | `accelerations/qdd{i}` |
//! | controller `tau[i]`, plant `tau_applied[i]`, `tau_fault[i]` | `torques/j{i}/commanded`, `torques/j{i}/applied`, `torques/j{i}/fault` |
//! | controller `e[i]` | `residuals/e{i}` |
//! | plant `ee[1..3]` | `end_effector/x`, `end_effector/y`, `end_effector/z` |
//! | plant `fault_active` | `flags/fault_active` |
//! | plant `saturated[i]`, `at_position_limit[i]`, `over_velocity_limit[i]`, `over_acceleration_limit[i]` | `flags/j{i}/saturated`, … |
//! | controller `pole_{open,closed,frozen}_{re,im}[k]` | `poles/{open,closed,frozen}/{re,im}/p{k}` |
//! | anything else | `other/{instance}/{name}` |
//!
//! A second producer of a model already claimed by another instance gets its paths under
//! `instances/{instance}/…`. Derived entities: `arm/…` (3D), `poles/plane/…` (complex
//! plane), `events` (text log), `meta/{instance}` (parameters) and `meta` (all producers'
//! parameters in one document, for the parameters view).

use crate::rr::blueprint::components::{PanelState, PlayState};
use crate::rr::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// The window of the zoomed pole plot: Re in [ZOOM_RE.0, ZOOM_RE.1], |Im| ≤ ZOOM_IM.
pub const ZOOM_RE: (f64, f64) = (-20.0, 5.0);
/// See [`ZOOM_RE`].
pub const ZOOM_IM: f64 = 12.0;

/// A colour as RGBA.
pub type Rgba = [u8; 4];

/// How a scalar channel is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Entity path.
    pub path: String,
    /// Series name in the legend (with the unit).
    pub label: String,
    /// Line colour.
    pub color: Rgba,
    /// Drawn as a step function (flags).
    pub step: bool,
}

/// Line colours.
pub mod colors {
    use super::Rgba;
    /// Measured / actual values.
    pub const ACTUAL: Rgba = [31, 119, 180, 255];
    /// Reference values.
    pub const DESIRED: Rgba = [255, 127, 14, 255];
    /// The controller's command.
    pub const COMMANDED: Rgba = [150, 150, 150, 255];
    /// The torque acting on the joint.
    pub const APPLIED: Rgba = [31, 119, 180, 255];
    /// The fault's torque.
    pub const FAULT: Rgba = [214, 39, 40, 255];
    /// The residual.
    pub const RESIDUAL: Rgba = [148, 103, 189, 255];
    /// Open-loop poles.
    pub const OPEN: Rgba = [214, 39, 40, 255];
    /// Closed-loop poles at the design point.
    pub const CLOSED: Rgba = [44, 160, 44, 255];
    /// Frozen-time poles.
    pub const FROZEN: Rgba = [31, 119, 180, 255];
    /// The ghost of the desired arm.
    pub const GHOST: Rgba = [255, 160, 60, 110];
    /// Per joint (six joints).
    pub const JOINT: [Rgba; 6] = [
        [31, 119, 180, 255],
        [255, 127, 14, 255],
        [44, 160, 44, 255],
        [214, 39, 40, 255],
        [148, 103, 189, 255],
        [140, 86, 75, 255],
    ];
}

/// Splits `name[k]` into (`name`, k).
pub fn split_index(name: &str) -> Option<(&str, usize)> {
    let (base, rest) = name.split_once('[')?;
    let k: usize = rest.strip_suffix(']')?.parse().ok()?;
    Some((base, k))
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" [{unit}]")
    }
}

/// Replaces characters that are not safe in an entity path part.
pub fn sanitize(part: &str) -> String {
    part.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Which model a channel set belongs to (by its model name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// PumaPlant.
    Plant,
    /// PumaController.
    Controller,
    /// Anything else.
    Other,
}

impl Role {
    /// The role of a model name.
    pub fn of(model: &str) -> Role {
        match model {
            "PumaPlant" => Role::Plant,
            "PumaController" => Role::Controller,
            _ => Role::Other,
        }
    }
}

/// The target of channel `name` (unit `unit`) of a producer with `role`; `prefix` is ""
/// or `instances/{instance}/` for a second producer of the same model.
pub fn target(role: Role, instance: &str, prefix: &str, name: &str, unit: &str) -> Target {
    let u = unit_suffix(unit);
    let mk = |path: String, label: String, color: Rgba, step: bool| Target {
        path: format!("{prefix}{path}"),
        label,
        color,
        step,
    };
    // Series of the per-joint views are named by their role only (the view names the joint
    // and the unit), which keeps the legends small; a second producer's by its instance too.
    let who = if prefix.is_empty() {
        String::new()
    } else {
        format!("{instance} ")
    };
    let indexed = split_index(name);
    let flag = |k: usize, what: &str, label: &str, base: usize| {
        let c = colors::JOINT[(k + base) % 6];
        mk(
            format!("flags/j{k}/{what}"),
            format!("j{k} {label}"),
            c,
            true,
        )
    };
    match (role, indexed) {
        (Role::Plant, Some(("q", k))) => mk(
            format!("joints/q{k}/actual"),
            format!("{who}actual"),
            colors::ACTUAL,
            false,
        ),
        (Role::Plant, Some(("qd", k))) => mk(
            format!("velocities/qd{k}/actual"),
            format!("{who}actual"),
            colors::ACTUAL,
            false,
        ),
        (Role::Plant, Some(("qdd", k))) => mk(
            format!("accelerations/qdd{k}"),
            format!("qdd{k}{u}"),
            colors::JOINT[(k + 5) % 6],
            false,
        ),
        (Role::Plant, Some(("tau_applied", k))) => mk(
            format!("torques/j{k}/applied"),
            format!("{who}applied"),
            colors::APPLIED,
            false,
        ),
        (Role::Plant, Some(("tau_fault", k))) => mk(
            format!("torques/j{k}/fault"),
            format!("{who}fault"),
            colors::FAULT,
            false,
        ),
        (Role::Plant, Some(("ee", k))) if (1..=3).contains(&k) => {
            let axis = ["x", "y", "z"][k - 1];
            mk(
                format!("end_effector/{axis}"),
                format!("ee {axis}{u}"),
                colors::JOINT[k - 1],
                false,
            )
        }
        (Role::Plant, None) if name == "fault_active" => mk(
            "flags/fault_active".into(),
            "fault active".into(),
            colors::FAULT,
            true,
        ),
        (Role::Plant, Some(("saturated", k))) => flag(k, "saturated", "saturated", 0),
        (Role::Plant, Some(("at_position_limit", k))) => {
            flag(k, "at_position_limit", "on position stop", 1)
        }
        (Role::Plant, Some(("over_velocity_limit", k))) => {
            flag(k, "over_velocity_limit", "over velocity limit", 2)
        }
        (Role::Plant, Some(("over_acceleration_limit", k))) => {
            flag(k, "over_acceleration_limit", "over acceleration limit", 3)
        }
        (Role::Controller, Some(("tau", k))) => mk(
            format!("torques/j{k}/commanded"),
            format!("{who}commanded"),
            colors::COMMANDED,
            false,
        ),
        (Role::Controller, Some(("q_des", k))) => mk(
            format!("joints/q{k}/desired"),
            format!("{who}desired"),
            colors::DESIRED,
            false,
        ),
        (Role::Controller, Some(("qd_des", k))) => mk(
            format!("velocities/qd{k}/desired"),
            format!("{who}desired"),
            colors::DESIRED,
            false,
        ),
        (Role::Controller, Some(("e", k))) => mk(
            format!("residuals/e{k}"),
            format!("e{k}{u}"),
            colors::JOINT[(k + 5) % 6],
            false,
        ),
        (Role::Controller, Some((base, k))) if base.starts_with("pole_") => {
            let mut parts = base.split('_').skip(1);
            let (which, part) = (parts.next().unwrap_or("x"), parts.next().unwrap_or("x"));
            let color = match which {
                "open" => colors::OPEN,
                "closed" => colors::CLOSED,
                _ => colors::JOINT[(k - 1) % 6],
            };
            // The frozen-time poles' views name the part and the unit.
            let label = if which == "frozen" {
                format!("{who}p{k}")
            } else {
                format!("{who}{which} pole {k} {part}{u}")
            };
            mk(
                format!("poles/{which}/{part}/p{k}"),
                label,
                color,
                which != "frozen",
            )
        }
        _ => mk(
            format!("other/{}/{}", sanitize(instance), sanitize(name)),
            format!("{name}{u}"),
            colors::COMMANDED,
            false,
        ),
    }
}

fn joint_grid(
    title: &str,
    origin: impl Fn(usize) -> String,
    name: impl Fn(usize) -> String,
) -> Grid {
    Grid::new(
        (1..=6).map(|k| ContainerLike::from(TimeSeriesView::new(name(k)).with_origin(origin(k)))),
    )
    .with_grid_columns(2)
    .with_name(title)
}

/// The default layout, four columns side by side with nothing of the run's story in a
/// background tab: the arm in 3D, the poles in the complex plane and the events; the six
/// joint angles (actual and desired); the torques (commanded, applied, fault) above the
/// velocities; the parameters, the residual, the flags, and in tabs the frozen-time poles
/// over time, the accelerations and the end effector.
///
/// The parameters take the top right corner, where the viewer shows its notifications for
/// the first seconds (the software-rasterizer warning of a headless screenshot among them):
/// what they cover there is the least needed at a glance.
pub fn blueprint() -> Blueprint {
    let left = Vertical::new([
        Spatial3DView::new("arm (actual, desired ghost, end-effector path)")
            .with_origin("arm")
            .into(),
        Horizontal::new([
            Spatial2DView::new("poles: open (red), closed (green), frozen (blue)")
                .with_origin("poles/plane")
                .into(),
            Spatial2DView::new("poles near the imaginary axis (zoom)")
                .with_origin("poles/zoom")
                .into(),
        ])
        .into(),
        TextLogView::new("events").with_origin("events").into(),
    ])
    .with_row_shares([4.0, 3.0, 3.0]);
    let angles = joint_grid(
        "joint angles",
        |k| format!("joints/q{k}"),
        |k| format!("q{k} [rad]"),
    );
    let drive = Vertical::new([
        joint_grid(
            "torques",
            |k| format!("torques/j{k}"),
            |k| format!("tau{k} [N.m]"),
        )
        .into(),
        joint_grid(
            "velocities",
            |k| format!("velocities/qd{k}"),
            |k| format!("qd{k} [rad/s]"),
        )
        .into(),
    ]);
    let more = Tabs::new([
        Vertical::new([
            TimeSeriesView::new("frozen-time poles: real parts [1/s]")
                .with_origin("poles/frozen/re")
                .into(),
            TimeSeriesView::new("frozen-time poles: imaginary parts [1/s]")
                .with_origin("poles/frozen/im")
                .into(),
        ])
        .with_name("frozen poles")
        .into(),
        TimeSeriesView::new("accelerations")
            .with_origin("accelerations")
            .into(),
        TimeSeriesView::new("end effector")
            .with_origin("end_effector")
            .into(),
    ]);
    let right = Vertical::new([
        // The parameters of every producer in one document (a view shows one document).
        TextDocumentView::new("parameters")
            .with_origin(crate::record::PARAMETERS)
            .with_contents(["$origin"])
            .into(),
        TimeSeriesView::new("residual e = q_des - q")
            .with_origin("residuals")
            .into(),
        TimeSeriesView::new("flags: saturation, limits, fault window")
            .with_origin("flags")
            .into(),
        more.into(),
    ])
    // The parameters reach down as far as five notifications do at 1400 × 900.
    .with_row_shares([4.2, 2.1, 2.1, 2.0]);
    Blueprint::new(
        Horizontal::new([left.into(), angles.into(), drive.into(), right.into()])
            .with_column_shares([2.9, 3.2, 3.5, 3.4]),
    )
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(crate::record::TIMELINE)
            .with_play_state(PlayState::Following),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_read_like_a_tree() {
        let t = |r, n| target(r, "x", "", n, "rad").path;
        assert_eq!(t(Role::Plant, "q[2]"), "joints/q2/actual");
        assert_eq!(t(Role::Controller, "q_des[2]"), "joints/q2/desired");
        assert_eq!(t(Role::Controller, "tau[6]"), "torques/j6/commanded");
        assert_eq!(t(Role::Plant, "tau_fault[1]"), "torques/j1/fault");
        assert_eq!(t(Role::Plant, "ee[3]"), "end_effector/z");
        assert_eq!(t(Role::Plant, "fault_active"), "flags/fault_active");
        assert_eq!(t(Role::Plant, "saturated[4]"), "flags/j4/saturated");
        assert_eq!(
            t(Role::Controller, "pole_frozen_im[12]"),
            "poles/frozen/im/p12"
        );
        assert_eq!(t(Role::Other, "a b[1]"), "other/x/a_b_1_");
        assert_eq!(
            target(Role::Plant, "p", "instances/p/", "q[1]", "rad").path,
            "instances/p/joints/q1/actual"
        );
        // Per-joint series by their role (the view names joint and unit), a second
        // producer's by its instance too; the others with their unit.
        assert_eq!(target(Role::Plant, "p", "", "q[1]", "rad").label, "actual");
        assert_eq!(
            target(Role::Controller, "c2", "instances/c2/", "tau[3]", "N.m").label,
            "c2 commanded"
        );
        assert_eq!(
            target(Role::Controller, "c", "", "e[2]", "rad").label,
            "e2 [rad]"
        );
    }
}
