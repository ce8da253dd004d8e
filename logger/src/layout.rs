//! Where every channel goes in a recording (the entity tree), how it is drawn, and the
//! names a recording is known by (application id, timeline). The one owner of the layout:
//! the recorder (`record`) and the default blueprint (`blueprint`) both read it, and it
//! depends on neither.
//!
//! The channels of one quantity of one producer share an entity, one scalar per joint (pole,
//! axis), so that they share one time column: `joints/actual` holds q1…q6. That is what keeps
//! a recording small (logger/README.md, "Recording size").
//!
//! | channel (FMU output) | entity path | series |
//! | --- | --- | --- |
//! | plant `q[i]` / controller `q_des[i]` | `joints/actual` / `joints/desired` | `q{i}`, `q{i} desired` |
//! | plant `qd[i]` / controller `qd_des[i]` | `velocities/actual` / `velocities/desired` | `qd{i}`, `qd{i} desired` |
//! | plant `qdd[i]` | `accelerations` | `qdd{i}` |
//! | controller `tau[i]`, plant `tau_applied[i]`, `tau_fault[i]`, `tau_stop[i]` | `torques/commanded`, `torques/applied`, `torques/fault`, `torques/stop` | `tau{i} …` |
//! | controller `e[i]` | `residuals` | `e{i}` |
//! | plant `ee[1..3]` | `end_effector` | `x`, `y`, `z` |
//! | plant `fault_active` | `flags/fault_active` | |
//! | plant `saturated[i]`, `at_position_limit[i]`, `over_velocity_limit[i]`, `over_acceleration_limit[i]` | `flags/saturated`, … | `j{i} …` |
//! | controller `pole_{open,closed,frozen}_{re,im}[k]` | `poles/{open,closed,frozen}/{re,im}` | `p{k}` |
//! | anything else `name[k]` / `name` | `other/{instance}/{name}` | |
//!
//! A second producer of a model already claimed by another instance gets its paths under
//! `instances/{instance}/…`. Derived entities: `arm/…` (3D), `poles/plane/…` (complex
//! plane), `events` (text log), `meta/{instance}` (parameters) and `meta` (all producers'
//! parameters in one document, for the parameters view).

/// The application id of every recording.
pub const APP_ID: &str = "puma_ftc";
/// The timeline of the simulation time.
pub const TIMELINE: &str = "sim_time";
/// The text log of events.
pub const EVENTS: &str = "events";
/// The parameters of every producer in one Markdown document (each producer's also at
/// `meta/{instance}`).
pub const PARAMETERS: &str = "meta";

/// The window of the zoomed pole plot: Re in [ZOOM_RE.0, ZOOM_RE.1], |Im| ≤ ZOOM_IM.
pub const ZOOM_RE: (f64, f64) = (-40.0, 8.0);
/// See [`ZOOM_RE`].
pub const ZOOM_IM: f64 = 13.0;

/// A colour as RGBA.
pub type Rgba = [u8; 4];

/// Where a scalar channel goes and how it is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Entity path (shared by the channels of one quantity).
    pub path: String,
    /// The channel's place among the entity's scalars (0-based).
    pub instance: usize,
    /// Series name (hover, legend).
    pub label: String,
    /// Line colour.
    pub color: Rgba,
    /// Line width in UI points.
    pub width: f32,
    /// Drawn as a step function (flags).
    pub step: bool,
}

/// Line colours.
pub mod colors {
    use super::Rgba;
    /// The fault's torque, the fault window.
    pub const FAULT: Rgba = [214, 39, 40, 255];
    /// Open-loop poles.
    pub const OPEN: Rgba = [214, 39, 40, 255];
    /// Closed-loop poles at the design point.
    pub const CLOSED: Rgba = [44, 160, 44, 255];
    /// Frozen-time poles.
    pub const FROZEN: Rgba = [31, 119, 180, 255];
    /// The ghost of the desired arm.
    pub const GHOST: Rgba = [255, 160, 60, 90];
    /// The actual arm's links.
    pub const ARM: Rgba = [175, 178, 190, 255];
    /// The end-effector path of the desired arm.
    pub const DESIRED_PATH: Rgba = [255, 127, 14, 255];
    /// Per joint (the same joint has the same colour in every view, and on the arm).
    pub const JOINT: [Rgba; 6] = [
        [31, 119, 180, 255],
        [255, 127, 14, 255],
        [44, 160, 44, 255],
        [214, 39, 40, 255],
        [148, 103, 189, 255],
        [140, 86, 75, 255],
    ];
    /// A joint's colour for a reference (desired) or secondary series: the same hue, lighter.
    pub const fn faint(c: Rgba) -> Rgba {
        [c[0], c[1], c[2], 150]
    }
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

/// Width of a measured (actual) series and of a reference or secondary one.
const THICK: f32 = 1.8;
const THIN: f32 = 1.0;

/// The target of channel `name` (unit `unit`) of a producer with `role`; `prefix` is ""
/// or `instances/{instance}/` for a second producer of the same model.
pub fn target(role: Role, instance: &str, prefix: &str, name: &str, unit: &str) -> Target {
    // A second producer's series carry its instance name.
    let who = if prefix.is_empty() {
        String::new()
    } else {
        format!("{instance} ")
    };
    let mk = |path: String, k: usize, label: String, color: Rgba, width: f32, step: bool| Target {
        path: format!("{prefix}{path}"),
        instance: k.saturating_sub(1),
        label: format!("{who}{label}"),
        color,
        width,
        step,
    };
    let joint = |k: usize| colors::JOINT[(k + 5) % 6];
    let indexed = split_index(name);
    let flag = |k: usize, what: &str, label: &str| {
        mk(
            format!("flags/{what}"),
            k,
            format!("j{k} {label}"),
            joint(k),
            THIN,
            true,
        )
    };
    match (role, indexed) {
        (Role::Plant, Some(("q", k))) => mk(
            "joints/actual".into(),
            k,
            format!("q{k}"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Controller, Some(("q_des", k))) => mk(
            "joints/desired".into(),
            k,
            format!("q{k} desired"),
            colors::faint(joint(k)),
            THIN,
            false,
        ),
        (Role::Plant, Some(("qd", k))) => mk(
            "velocities/actual".into(),
            k,
            format!("qd{k}"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Controller, Some(("qd_des", k))) => mk(
            "velocities/desired".into(),
            k,
            format!("qd{k} desired"),
            colors::faint(joint(k)),
            THIN,
            false,
        ),
        (Role::Plant, Some(("qdd", k))) => mk(
            "accelerations".into(),
            k,
            format!("qdd{k}"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Plant, Some(("tau_applied", k))) => mk(
            "torques/applied".into(),
            k,
            format!("tau{k} applied"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Controller, Some(("tau", k))) => mk(
            "torques/commanded".into(),
            k,
            format!("tau{k} commanded"),
            colors::faint(joint(k)),
            THIN,
            false,
        ),
        (Role::Plant, Some(("tau_fault", k))) => mk(
            "torques/fault".into(),
            k,
            format!("tau{k} fault"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Plant, Some(("tau_stop", k))) => mk(
            "torques/stop".into(),
            k,
            format!("tau{k} stop"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Controller, Some(("e", k))) => mk(
            "residuals".into(),
            k,
            format!("e{k}"),
            joint(k),
            THICK,
            false,
        ),
        (Role::Plant, Some(("ee", k))) if (1..=3).contains(&k) => mk(
            "end_effector".into(),
            k,
            ["x", "y", "z"][k - 1].into(),
            colors::JOINT[k - 1],
            THICK,
            false,
        ),
        (Role::Plant, None) if name == "fault_active" => mk(
            "flags/fault_active".into(),
            1,
            "fault active".into(),
            colors::FAULT,
            THICK,
            true,
        ),
        (Role::Plant, Some(("saturated", k))) => flag(k, "saturated", "saturated"),
        (Role::Plant, Some(("at_position_limit", k))) => {
            flag(k, "at_position_limit", "on position stop")
        }
        (Role::Plant, Some(("over_velocity_limit", k))) => {
            flag(k, "over_velocity_limit", "over velocity limit")
        }
        (Role::Plant, Some(("over_acceleration_limit", k))) => {
            flag(k, "over_acceleration_limit", "over acceleration limit")
        }
        (Role::Controller, Some((base, k))) if base.starts_with("pole_") => {
            let mut parts = base.split('_').skip(1);
            let (which, part) = (parts.next().unwrap_or("x"), parts.next().unwrap_or("x"));
            let color = match which {
                "open" => colors::OPEN,
                "closed" => colors::CLOSED,
                _ => colors::JOINT[(k - 1) % 6],
            };
            mk(
                format!("poles/{which}/{part}"),
                k,
                format!("p{k}"),
                color,
                THIN,
                which != "frozen",
            )
        }
        (_, Some((base, k))) => mk(
            format!("other/{}/{}", sanitize(instance), sanitize(base)),
            k,
            format!("{name}{}", unit_suffix(unit)),
            joint(k),
            THIN,
            false,
        ),
        (_, None) => mk(
            format!("other/{}/{}", sanitize(instance), sanitize(name)),
            1,
            format!("{name}{}", unit_suffix(unit)),
            colors::JOINT[0],
            THIN,
            false,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_read_like_a_tree() {
        let t = |r, n| {
            let t = target(r, "x", "", n, "rad");
            (t.path, t.instance)
        };
        assert_eq!(t(Role::Plant, "q[2]"), ("joints/actual".into(), 1));
        assert_eq!(
            t(Role::Controller, "q_des[2]"),
            ("joints/desired".into(), 1)
        );
        assert_eq!(
            t(Role::Controller, "tau[6]"),
            ("torques/commanded".into(), 5)
        );
        assert_eq!(t(Role::Plant, "tau_fault[1]"), ("torques/fault".into(), 0));
        assert_eq!(t(Role::Plant, "tau_stop[3]"), ("torques/stop".into(), 2));
        assert_eq!(t(Role::Plant, "ee[3]"), ("end_effector".into(), 2));
        assert_eq!(
            t(Role::Plant, "fault_active"),
            ("flags/fault_active".into(), 0)
        );
        assert_eq!(
            t(Role::Plant, "saturated[4]"),
            ("flags/saturated".into(), 3)
        );
        assert_eq!(
            t(Role::Controller, "pole_frozen_im[12]"),
            ("poles/frozen/im".into(), 11)
        );
        assert_eq!(t(Role::Other, "a b[1]"), ("other/x/a_b".into(), 0));
        assert_eq!(t(Role::Other, "speed"), ("other/x/speed".into(), 0));
        assert_eq!(
            target(Role::Plant, "p", "instances/p/", "q[1]", "rad").path,
            "instances/p/joints/actual"
        );
        // A joint has one colour everywhere; a reference is the same colour, fainter.
        let q = target(Role::Plant, "p", "", "q[3]", "rad");
        let d = target(Role::Controller, "c", "", "q_des[3]", "rad");
        assert_eq!((q.label.as_str(), d.label.as_str()), ("q3", "q3 desired"));
        assert_eq!(q.color[..3], d.color[..3]);
        assert!(d.width < q.width && d.color[3] < q.color[3]);
        assert_eq!(
            target(Role::Controller, "c2", "instances/c2/", "tau[3]", "N.m").label,
            "c2 tau3 commanded"
        );
    }
}
