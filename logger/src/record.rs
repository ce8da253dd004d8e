//! Turning producers' hellos and frames into one Rerun recording.
//!
//! A [`Recorder`] owns the recording stream (file, viewer or both); every producer gets a
//! [`Session`] that batches its scalar channels into columns (one row per frame on the
//! `sim_time` timeline, sent with `send_columns`) and derives the rest as frames arrive: the
//! arm in 3D, the poles in the complex plane, the events (fault window, saturation, limits,
//! rollbacks) and the parameters.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::rr::{self, RecordingStream, RecordingStreamBuilder};
use puma_telemetry::protocol::{ChannelType, Hello};
use thiserror::Error;

use crate::layout::{self, APP_ID, EVENTS, PARAMETERS, Rgba, Role, TIMELINE, Target, colors};
use crate::meshes::LinkMesh;
use crate::series::Series;

/// Flag changes logged per flag before the log stays quiet about it.
pub const MAX_FLAG_EVENTS: u32 = 40;

/// Where a recording goes.
#[derive(Debug, Clone, Default)]
pub struct Sinks {
    /// An .rrd file.
    pub save: Option<PathBuf>,
    /// A viewer's gRPC proxy URL (`rerun+http://127.0.0.1:9876/proxy`).
    pub connect: Option<String>,
}

/// Errors of the recorder.
#[derive(Debug, Error)]
pub enum RecordError {
    /// Neither a file nor a viewer.
    #[error("nowhere to record: give --save FILE.rrd, --connect [URL], or both")]
    NoSink,
    /// The file cannot be created.
    #[error("cannot create the recording {path}")]
    File {
        /// The path.
        path: PathBuf,
        /// Why.
        source: rr::sink::FileSinkError,
    },
    /// The viewer URL is not a Rerun proxy URL.
    #[error("{url:?} is not a viewer URL such as rerun+http://127.0.0.1:9876/proxy: {why}")]
    Url {
        /// The URL.
        url: String,
        /// Why.
        why: String,
    },
    /// The Rerun SDK refused.
    #[error("Rerun: {0}")]
    Rerun(#[from] rr::RecordingStreamError),
    /// Flushing the recording failed.
    #[error("writing the recording failed: {0}")]
    Flush(String),
}

/// Tuning of the recorder.
#[derive(Debug, Clone, Copy)]
pub struct RecordOptions {
    /// Simulation time between two poses of the 3D arm, s.
    pub arm_period: f64,
    /// Frames per column batch.
    pub batch: usize,
    /// Longest wall-clock time a frame waits in a batch (live viewing).
    pub flush_every: Duration,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            arm_period: 0.02,
            batch: 4096,
            flush_every: Duration::from_millis(200),
        }
    }
}

/// One recording fed by any number of producers.
pub struct Recorder {
    rec: RecordingStream,
    claims: Mutex<HashMap<String, String>>,
    named: Mutex<bool>,
    axes: Mutex<bool>,
    /// Each producer's parameter document by entity path: plants first, then controllers,
    /// then the others, each in the order they came.
    docs: Mutex<Vec<(Role, String, String)>>,
    opts: RecordOptions,
    meshes: Option<Arc<Vec<LinkMesh>>>,
}

fn color(c: Rgba) -> rr::Color {
    rr::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

impl Recorder {
    /// A recording to `sinks`, with the default layout; `name` (if any) names it, else the
    /// first producer's run name does.
    pub fn new(
        sinks: &Sinks,
        name: Option<&str>,
        opts: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let mut b = RecordingStreamBuilder::new(APP_ID).default_enabled(true);
        if let Some(n) = name {
            b = b.recording_name(n);
        }
        let rec = match (&sinks.save, &sinks.connect) {
            (None, None) => return Err(RecordError::NoSink),
            (Some(p), None) => b.set_sinks((file_sink(p)?,))?,
            (None, Some(u)) => b.set_sinks((grpc_sink(u)?,))?,
            (Some(p), Some(u)) => b.set_sinks((file_sink(p)?, grpc_sink(u)?))?,
        };
        crate::blueprint::send(&rec, &crate::blueprint::default_layout(), TIMELINE)?;
        Ok(Self::with_stream(rec, name.is_some(), opts))
    }

    /// A recorder on an existing stream (tests, benchmarks).
    pub fn with_stream(rec: RecordingStream, named: bool, opts: RecordOptions) -> Recorder {
        let _ = rec.log_static("arm", &rr::ViewCoordinates::RIGHT_HAND_Z_UP());
        // A floor square around the base for scale (1 m × 1 m).
        let floor = [
            [-0.5, -0.5, 0.0],
            [0.5, -0.5, 0.0],
            [0.5, 0.5, 0.0],
            [-0.5, 0.5, 0.0],
            [-0.5, -0.5, 0.0],
        ];
        let _ = rec.log_static(
            "arm/floor",
            &rr::LineStrips3D::new([floor])
                .with_colors([color([120, 120, 120, 255])])
                .with_radii([rr::Radius::new_ui_points(1.0)]),
        );
        Recorder {
            rec,
            claims: Mutex::new(HashMap::new()),
            named: Mutex::new(named),
            axes: Mutex::new(false),
            docs: Mutex::new(Vec::new()),
            opts,
            meshes: None,
        }
    }

    /// Draws the arms with these link meshes ([`crate::meshes`]) instead of a stick figure.
    pub fn with_meshes(mut self, meshes: Vec<LinkMesh>) -> Recorder {
        self.meshes = Some(Arc::new(meshes));
        self
    }

    /// The recording stream.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// A text event, at simulation time `t` (or only on the wall-clock timeline).
    pub fn event(&self, t: Option<f64>, level: &str, text: &str) {
        match t {
            Some(t) => self.rec.set_duration_secs(TIMELINE, t),
            None => self.rec.reset_time(),
        }
        let _ = self.rec.log(
            EVENTS,
            &rr::TextLog::new(text).with_level(rr::TextLogLevel::from(level)),
        );
    }

    /// Starts the session of a producer that said `hello` (from `peer`).
    pub fn session(self: &Arc<Self>, peer: &str, hello: Hello) -> Session {
        let role = Role::of(&hello.model);
        let prefix = {
            let mut claims = self.claims.lock().unwrap_or_else(|p| p.into_inner());
            let owner = claims
                .entry(hello.model.clone())
                .or_insert_with(|| hello.instance.clone());
            if *owner == hello.instance {
                String::new()
            } else {
                format!("instances/{}/", layout::sanitize(&hello.instance))
            }
        };
        {
            let mut named = self.named.lock().unwrap_or_else(|p| p.into_inner());
            if !*named && !hello.run.is_empty() {
                let _ = self.rec.send_recording_name(hello.run.clone());
                *named = true;
            }
        }
        Session::new(self.clone(), peer, hello, role, prefix)
    }

    /// Logs a producer's parameter document at `meta/{instance}` and, with the others', at
    /// [`PARAMETERS`].
    fn parameters(&self, role: Role, path: String, md: String) {
        let mut docs = self.docs.lock().unwrap_or_else(|p| p.into_inner());
        let _ = self
            .rec
            .log_static(path.as_str(), &rr::TextDocument::from_markdown(md.clone()));
        match docs.iter_mut().find(|(_, p, _)| *p == path) {
            Some(d) => d.2 = md,
            None => docs.push((role, path, md)),
        }
        let rank = |r: &Role| match r {
            Role::Plant => 0,
            Role::Controller => 1,
            Role::Other => 2,
        };
        docs.sort_by_key(|(r, _, _)| rank(r));
        let all: Vec<&str> = docs.iter().map(|(_, _, md)| md.as_str()).collect();
        let _ = self
            .rec
            .log_static(PARAMETERS, &rr::TextDocument::from_markdown(all.join("\n")));
    }

    /// Flushes everything to the sinks and closes them (the file gets its footer).
    pub fn close(self) -> Result<(), RecordError> {
        let r = self
            .rec
            .flush_with_timeout(Duration::from_secs(30))
            .map_err(|e| RecordError::Flush(e.to_string()));
        self.rec.disconnect();
        drop(self.rec);
        r
    }
}

fn file_sink(p: &Path) -> Result<rr::sink::FileSink, RecordError> {
    rr::sink::FileSink::new(p).map_err(|source| RecordError::File {
        path: p.to_path_buf(),
        source,
    })
}

fn grpc_sink(url: &str) -> Result<rr::sink::GrpcSink, RecordError> {
    let uri: rr::external::re_uri::ProxyUri = url.parse().map_err(|e| RecordError::Url {
        url: url.to_string(),
        why: format!("{e}"),
    })?;
    Ok(rr::sink::GrpcSink::new(uri))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FlagKind {
    Fault,
    Saturated,
    PositionLimit,
    VelocityLimit,
    AccelerationLimit,
}

#[derive(Debug, Clone)]
struct Flag {
    channel: usize,
    kind: FlagKind,
    joint: usize,
    last: f64,
    events: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PoleSet {
    Open,
    Closed,
    Frozen,
}

#[derive(Debug)]
struct Poles {
    set: PoleSet,
    re: [usize; 12],
    im: [usize; 12],
    last: Option<[f64; 24]>,
    plane: PlanePoints,
}

#[derive(Debug)]
struct Arm {
    path: String,
    q: [usize; 6],
    ghost: bool,
    last_ee: Option<[f32; 3]>,
    next_t: f64,
    /// Poses waiting to be sent as columns: their times, and links 1…6's frames.
    times: Vec<f64>,
    translations: [Vec<[f32; 3]>; 6],
    rotations: [Vec<[f32; 4]>; 6],
    /// End-effector path segments waiting to be sent, with their times.
    segment_times: Vec<f64>,
    segments: Vec<[[f32; 3]; 2]>,
}

impl Arm {
    /// Sends the buffered poses and path segments as columns (one chunk per entity rather
    /// than a row per pose and link, which is what the sidecar's throughput needs).
    fn flush(&mut self, rec: &RecordingStream) {
        if !self.times.is_empty() {
            let time = rr::TimeColumn::new_duration_secs(TIMELINE, self.times.drain(..));
            for j in 0..6 {
                let cols = rr::Transform3D::update_fields()
                    .with_many_translation(self.translations[j].drain(..))
                    .with_many_quaternion(
                        self.rotations[j]
                            .drain(..)
                            .map(re_sdk_types::datatypes::Quaternion::from_xyzw),
                    )
                    .columns_of_unit_batches();
                if let Ok(c) = cols {
                    let _ =
                        rec.send_columns(format!("{}/link{}", self.path, j + 1), [time.clone()], c);
                }
            }
        }
        if !self.segments.is_empty() {
            let time = rr::TimeColumn::new_duration_secs(TIMELINE, self.segment_times.drain(..));
            let cols = rr::LineStrips3D::update_fields()
                .with_strips(self.segments.drain(..).map(|s| s.to_vec()))
                .columns_of_unit_batches();
            if let Ok(c) = cols {
                let _ = rec.send_columns(format!("{}/ee_path", self.path), [time], c);
            }
        }
    }
}

/// The pole sets drawn in the plane, waiting to be sent as columns.
#[derive(Debug, Default)]
struct PlanePoints {
    times: Vec<f64>,
    points: Vec<[f32; 2]>,
    counts: Vec<usize>,
}

impl PlanePoints {
    fn flush(&mut self, rec: &RecordingStream, path: String) {
        if self.times.is_empty() {
            return;
        }
        let time = rr::TimeColumn::new_duration_secs(TIMELINE, self.times.drain(..));
        let counts: Vec<usize> = self.counts.drain(..).collect();
        let cols = rr::Points2D::update_fields()
            .with_positions(self.points.drain(..))
            .columns(counts);
        if let Ok(c) = cols {
            let _ = rec.send_columns(path, [time], c);
        }
    }
}

/// One producer's part of the recording.
pub struct Session {
    recorder: Arc<Recorder>,
    rec: RecordingStream,
    hello: Hello,
    peer: String,
    series: Vec<Series>,
    last_flush: Instant,
    frames: u64,
    last_t: Option<f64>,
    flags: Vec<Flag>,
    poles: Vec<Poles>,
    next_frozen_t: f64,
    arm: Option<Arm>,
    kinematics: puma::Model,
    prefix: String,
    opts: RecordOptions,
}

fn indices<const N: usize>(hello: &Hello, base: &str) -> Option<[usize; N]> {
    let mut out = [0usize; N];
    for (k, o) in out.iter_mut().enumerate() {
        let name = format!("{base}[{}]", k + 1);
        *o = hello.channels.iter().position(|c| c.name == name)?;
    }
    Some(out)
}

fn param<'a>(hello: &'a Hello, name: &str) -> Option<&'a str> {
    hello
        .params
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

fn metadata(hello: &Hello, peer: &str) -> String {
    let mut md = format!(
        "# {} `{}`\n\n- run: `{}`\n- from: {}\n- channels: {}\n\n",
        hello.model,
        hello.instance,
        hello.run,
        peer,
        hello.channels.len()
    );
    if hello.params.is_empty() {
        md += "No parameters were sent.\n";
    } else {
        md += "| parameter | value |\n| --- | --- |\n";
        for (k, v) in &hello.params {
            md += &format!("| `{k}` | `{v}` |\n");
        }
    }
    md
}

fn pole_style(set: PoleSet) -> (&'static str, Rgba, f32) {
    match set {
        PoleSet::Open => ("open", colors::OPEN, 5.0),
        PoleSet::Closed => ("closed", colors::CLOSED, 4.0),
        PoleSet::Frozen => ("frozen", colors::FROZEN, 3.0),
    }
}

/// A tick step of 1, 2 or 5 × 10^n giving four to five ticks over `span`.
fn tick_step(span: f64) -> f64 {
    let raw = span / 4.5;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// `v` with the decimals a tick step `step` needs (no 0.30000000000000004).
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// A DH frame's origin and orientation (a unit quaternion x, y, z, w) in f32.
fn pose_f32(frame: &puma::kinematics::Pose) -> ([f32; 3], [f32; 4]) {
    let r = nalgebra::Rotation3::from_matrix_unchecked(frame.rotation);
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    let p = frame.translation;
    (
        [p.x as f32, p.y as f32, p.z as f32],
        [q.i as f32, q.j as f32, q.k as f32, q.w as f32],
    )
}

/// The pose of a DH frame as a Rerun transform (translation and rotation).
fn transform(frame: &puma::kinematics::Pose) -> rr::Transform3D {
    let (p, q) = pose_f32(frame);
    rr::Transform3D::from_translation(p).with_quaternion(rr::components::RotationQuat(
        re_sdk_types::datatypes::Quaternion::from_xyzw(q),
    ))
}

/// The static parts of an arm: each link's geometry in its DH frame (its mesh, or a stick
/// from the frame's origin to the previous frame's) and, on the actual arm, a marker per
/// joint in the joint's colour (the key to every per-joint plot).
fn log_arm_statics(
    rec: &RecordingStream,
    arm: &Arm,
    meshes: Option<&Vec<LinkMesh>>,
    model: &puma::Model,
) {
    let rest = puma::kinematics::link_frames(model, &puma::Vec6::zeros());
    let _ = rec.log_static(format!("{}/link0", arm.path), &transform(&rest[0]));
    let path_color = if arm.ghost {
        colors::DESIRED_PATH
    } else {
        colors::FAULT
    };
    let _ = rec.log_static(
        format!("{}/ee_path", arm.path),
        &rr::LineStrips3D::update_fields()
            .with_colors([color(path_color)])
            .with_radii([rr::Radius::new_ui_points(1.5)]),
    );
    let tint = if arm.ghost {
        colors::GHOST
    } else {
        colors::ARM
    };
    for j in 0..rest.len() {
        let link = format!("{}/link{j}", arm.path);
        match meshes {
            Some(m) => {
                let m = &m[j];
                let _ = rec.log_static(
                    link.as_str(),
                    &rr::Mesh3D::new(m.positions.iter().copied())
                        .with_vertex_normals(m.normals.iter().copied())
                        .with_triangle_indices(m.triangles.iter().copied())
                        .with_albedo_factor(
                            re_sdk_types::datatypes::Rgba32::from_unmultiplied_rgba(
                                tint[0], tint[1], tint[2], tint[3],
                            ),
                        ),
                );
            }
            None if j > 0 => {
                // Frame j−1's origin in frame j does not depend on q (standard DH).
                let (a, b) = (&rest[j], &rest[j - 1]);
                let d = a.rotation.transpose() * (b.translation - a.translation);
                let _ = rec.log_static(
                    link.as_str(),
                    &rr::LineStrips3D::new([[
                        [0.0, 0.0, 0.0],
                        [d.x as f32, d.y as f32, d.z as f32],
                    ]])
                    .with_colors([color(if arm.ghost {
                        colors::GHOST
                    } else {
                        [90, 90, 100, 255]
                    })])
                    .with_radii([rr::Radius::new_scene_units(if arm.ghost {
                        0.02
                    } else {
                        0.03
                    })]),
                );
            }
            None => {}
        }
        // Joint j+1 turns about the z axis of frame j.
        if !arm.ghost && j < 6 {
            let c = colors::JOINT[j];
            let _ = rec.log_static(
                format!("{link}/joint"),
                &rr::Points3D::new([[0.0, 0.0, 0.0]])
                    .with_colors([color(c)])
                    .with_radii([rr::Radius::new_scene_units(0.035)])
                    .with_labels([format!("q{}", j + 1)])
                    .with_show_labels(true),
            );
        }
    }
}

/// The scalar series of a producer's channels: one entity per quantity, its channels in
/// instance order, styled once (static) with a name, colour and width per series.
fn series_of(
    rec: &RecordingStream,
    role: Role,
    hello: &Hello,
    prefix: &str,
    batch: usize,
) -> Vec<Series> {
    let mut groups: Vec<(String, Vec<(usize, Target)>)> = Vec::new();
    for (i, c) in hello.channels.iter().enumerate() {
        let t = layout::target(role, &hello.instance, prefix, &c.name, &c.unit);
        match groups.iter_mut().find(|(p, _)| *p == t.path) {
            Some((_, members)) => members.push((i, t)),
            None => groups.push((t.path.clone(), vec![(i, t)])),
        }
    }
    groups
        .into_iter()
        .map(|(path, mut members)| {
            members.sort_by_key(|(i, t)| (t.instance, *i));
            let mut style = rr::SeriesLines::new()
                .with_names(members.iter().map(|(_, t)| t.label.clone()))
                .with_colors(members.iter().map(|(_, t)| color(t.color)))
                .with_widths(members.iter().map(|(_, t)| t.width))
                // The viewer's default aggregation merges the points a pixel apart, which
                // misplaces the ends of the runs the series keep of a constant stretch.
                .with_aggregation_policy(rr::components::AggregationPolicy::Off);
            if members.iter().any(|(_, t)| t.step) {
                style = style.with_interpolation_mode(rr::components::InterpolationMode::StepAfter);
            }
            let _ = rec.log_static(path.as_str(), &style);
            Series::new(path, members.into_iter().map(|(i, _)| i).collect(), batch)
        })
        .collect()
}

impl Session {
    fn new(
        recorder: Arc<Recorder>,
        peer: &str,
        hello: Hello,
        role: Role,
        prefix: String,
    ) -> Session {
        let rec = recorder.rec.clone();
        let batch = recorder.opts.batch;
        let series = series_of(&rec, role, &hello, &prefix, batch);
        let mut flags = Vec::new();
        if role == Role::Plant {
            for (i, c) in hello.channels.iter().enumerate() {
                let (kind, joint) = match layout::split_index(&c.name) {
                    Some(("saturated", k)) => (FlagKind::Saturated, k),
                    Some(("at_position_limit", k)) => (FlagKind::PositionLimit, k),
                    Some(("over_velocity_limit", k)) => (FlagKind::VelocityLimit, k),
                    Some(("over_acceleration_limit", k)) => (FlagKind::AccelerationLimit, k),
                    None if c.name == "fault_active" => (FlagKind::Fault, 0),
                    _ => continue,
                };
                if c.ty == ChannelType::Boolean {
                    flags.push(Flag {
                        channel: i,
                        kind,
                        joint,
                        last: 0.0,
                        events: 0,
                    });
                }
            }
        }
        let mut poles = Vec::new();
        if role == Role::Controller {
            for (set, name) in [
                (PoleSet::Open, "open"),
                (PoleSet::Closed, "closed"),
                (PoleSet::Frozen, "frozen"),
            ] {
                if let (Some(re), Some(im)) = (
                    indices::<12>(&hello, &format!("pole_{name}_re")),
                    indices::<12>(&hello, &format!("pole_{name}_im")),
                ) {
                    let (name, c, r) = pole_style(set);
                    let _ = rec.log_static(
                        format!("{prefix}poles/plane/{name}"),
                        &rr::Points2D::update_fields()
                            .with_colors([color(c)])
                            .with_radii([rr::Radius::new_ui_points(r)]),
                    );
                    poles.push(Poles {
                        set,
                        re,
                        im,
                        last: None,
                        plane: PlanePoints::default(),
                    });
                }
            }
        }
        let arm = match role {
            Role::Plant => indices::<6>(&hello, "q").map(|q| (q, "actual", false)),
            Role::Controller => indices::<6>(&hello, "q_des").map(|q| (q, "desired", true)),
            Role::Other => None,
        }
        .map(|(q, name, ghost)| Arm {
            path: format!("{prefix}arm/{name}"),
            q,
            ghost,
            last_ee: None,
            next_t: f64::NEG_INFINITY,
            times: Vec::new(),
            translations: Default::default(),
            rotations: Default::default(),
            segment_times: Vec::new(),
            segments: Vec::new(),
        });
        let kinematics = puma::Model::puma560_with(puma::model::Payload::NONE);
        if let Some(arm) = &arm {
            log_arm_statics(&rec, arm, recorder.meshes.as_deref(), &kinematics);
        }
        recorder.parameters(
            role,
            format!("meta/{}", layout::sanitize(&hello.instance)),
            metadata(&hello, peer),
        );
        Session {
            opts: recorder.opts,
            recorder,
            rec,
            peer: peer.to_string(),
            series,
            last_flush: Instant::now(),
            frames: 0,
            last_t: None,
            flags,
            poles,
            next_frozen_t: f64::NEG_INFINITY,
            arm,
            kinematics,
            prefix,
            hello,
        }
    }

    /// The producer's hello.
    pub fn hello(&self) -> &Hello {
        &self.hello
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// A short name for messages: `PumaPlant 'plant' from 127.0.0.1:40000`.
    pub fn who(&self) -> String {
        format!(
            "{} '{}' from {}",
            self.hello.model, self.hello.instance, self.peer
        )
    }

    /// The scalar entities of this producer, each with its channels in instance order.
    pub fn entities(&self) -> impl Iterator<Item = (&str, &[usize])> {
        self.series
            .iter()
            .map(|s| (s.path.as_str(), s.channels.as_slice()))
    }

    fn event(&self, t: f64, level: &str, text: &str) {
        self.recorder.event(Some(t), level, text);
    }

    /// Records one frame.
    pub fn frame(&mut self, t: f64, values: &[f64]) {
        if self.frames == 0 {
            self.event(
                t,
                "INFO",
                &format!(
                    "{} connected: run '{}', {} channels",
                    self.who(),
                    self.hello.run,
                    self.hello.channels.len()
                ),
            );
        }
        if let Some(last) = self.last_t
            && t < last - 1e-12
        {
            self.event(
                t,
                "WARN",
                &format!(
                    "{}: time went back from {last} s to {t} s (the master restored an earlier FMU state); the frames that follow are recorded at the earlier times",
                    self.hello.instance
                ),
            );
            if let Some(arm) = &mut self.arm {
                arm.next_t = t;
                arm.last_ee = None;
            }
            self.next_frozen_t = t;
        }
        for s in &mut self.series {
            s.push(t, values);
        }
        self.frames += 1;
        self.last_t = Some(t);
        self.flag_events(t, values);
        self.log_poles(t, values);
        self.log_arm(t, values);
        if self.series.iter().any(|s| s.pending() >= self.opts.batch)
            || (self.frames.is_multiple_of(64)
                && self.last_flush.elapsed() >= self.opts.flush_every)
        {
            self.flush();
        }
    }

    /// Flushes the batch if it waited longer than the flush interval (call when idle).
    pub fn tick(&mut self) {
        if self.last_t.is_some() && self.last_flush.elapsed() >= self.opts.flush_every {
            self.flush();
        }
    }

    fn flag_events(&mut self, t: f64, values: &[f64]) {
        let mut texts = Vec::new();
        for f in &mut self.flags {
            let v = values[f.channel];
            if v == f.last {
                continue;
            }
            f.last = v;
            f.events += 1;
            if f.events > MAX_FLAG_EVENTS {
                continue;
            }
            let on = v != 0.0;
            let j = f.joint;
            let mut text = match (f.kind, on) {
                (FlagKind::Fault, true) => format!(
                    "fault starts: {} on joint {}, amplitude {} (window {} s to {} s)",
                    param(&self.hello, "fault.kind").unwrap_or("?"),
                    param(&self.hello, "fault.joint").unwrap_or("?"),
                    param(&self.hello, "fault.amplitude").unwrap_or("?"),
                    param(&self.hello, "fault.t_on").unwrap_or("?"),
                    param(&self.hello, "fault.t_off").unwrap_or("?"),
                ),
                (FlagKind::Fault, false) => "fault ends".to_string(),
                (FlagKind::Saturated, true) => format!(
                    "joint {j} saturates: |tau| > tau_max = {} N.m",
                    param(&self.hello, &format!("tau_max[{j}]")).unwrap_or("?")
                ),
                (FlagKind::Saturated, false) => format!("joint {j} leaves saturation"),
                (FlagKind::PositionLimit, true) => format!("joint {j} hits its position stop"),
                (FlagKind::PositionLimit, false) => format!("joint {j} leaves its position stop"),
                (FlagKind::VelocityLimit, true) => {
                    format!("joint {j} exceeds its velocity limit")
                }
                (FlagKind::VelocityLimit, false) => {
                    format!("joint {j} is back within its velocity limit")
                }
                (FlagKind::AccelerationLimit, true) => {
                    format!("joint {j} exceeds its acceleration limit")
                }
                (FlagKind::AccelerationLimit, false) => {
                    format!("joint {j} is back within its acceleration limit")
                }
            };
            if f.events == MAX_FLAG_EVENTS {
                text += " (further changes of this flag are not logged; see the flags plot)";
            }
            let level = if on { "WARN" } else { "INFO" };
            texts.push((level, text));
        }
        for (level, text) in texts {
            self.event(t, level, &text);
        }
    }

    fn log_poles(&mut self, t: f64, values: &[f64]) {
        // The frozen-time poles move every step: in the plane they are drawn at the arm's
        // rate (their every sample is in the `poles/frozen` series).
        let frozen_due = t >= self.next_frozen_t;
        let mut changed = Vec::new();
        for p in &mut self.poles {
            if p.set == PoleSet::Frozen && !frozen_due {
                continue;
            }
            let mut now = [0.0; 24];
            for k in 0..12 {
                now[k] = values[p.re[k]];
                now[12 + k] = values[p.im[k]];
            }
            if p.last.is_some_and(|l| l == now) {
                continue;
            }
            p.last = Some(now);
            // The 2D view's y axis points down: Im is drawn at −y, so it points up.
            let before = p.plane.points.len();
            p.plane.points.extend(
                (0..12)
                    .filter(|&k| now[k].is_finite() && now[12 + k].is_finite())
                    .map(|k| [now[k] as f32, -now[12 + k] as f32]),
            );
            p.plane.counts.push(p.plane.points.len() - before);
            p.plane.times.push(t);
            changed.push((p.set, now));
        }
        if frozen_due {
            self.next_frozen_t = t + self.opts.arm_period;
        }
        if changed.is_empty() {
            return;
        }
        self.log_axes(&changed);
    }

    fn log_axes(&self, poles: &[(PoleSet, [f64; 24])]) {
        let mut done = self.recorder.axes.lock().unwrap_or_else(|p| p.into_inner());
        if *done {
            return;
        }
        *done = true;
        let (mut re_min, mut re_max, mut im_max) = (-1.0f64, 1.0f64, 1.0f64);
        for (_, p) in poles {
            for k in 0..12 {
                if p[k].is_finite() && p[12 + k].is_finite() {
                    re_min = re_min.min(p[k]);
                    re_max = re_max.max(p[k]);
                    im_max = im_max.max(p[12 + k].abs());
                }
            }
        }
        let x0 = re_min * 1.15;
        let x1 = re_max * 1.15 + 0.1 * (re_max - re_min);
        let y = (im_max * 1.3).max(0.3 * (x1 - x0));
        self.log_plane(&format!("{}poles/plane/full", self.prefix), x0, x1, y);
        let (z0, z1) = layout::ZOOM_RE;
        self.log_plane(
            &format!("{}poles/plane/zoom", self.prefix),
            z0,
            z1,
            layout::ZOOM_IM,
        );
    }

    /// Axes, ticks, the stable half plane and a legend of the pole sets, for a pole plot
    /// that shows [x0, x1] × [−y, y].
    fn log_plane(&self, base: &str, x0: f64, x1: f64, y: f64) {
        let f = |v: f64| v as f32;
        let grey = color([200, 200, 200, 255]);
        let _ = self.rec.log_static(
            format!("{base}/stable_half_plane"),
            &rr::Boxes2D::from_mins_and_sizes([[f(x0), f(-y)]], [[f(-x0), f(2.0 * y)]])
                .with_colors([color(colors::CLOSED)]),
        );
        let _ = self.rec.log_static(
            format!("{base}/axes"),
            &rr::LineStrips2D::new([[[f(x0), 0.0], [f(x1), 0.0]], [[0.0, f(-y)], [0.0, f(y)]]])
                .with_colors([grey])
                .with_radii([rr::Radius::new_ui_points(0.7)]),
        );
        // Four or five ticks per axis, labelled beside the axis (not on it) with as many
        // decimals as the step needs, so that no two labels meet at 1400 × 900.
        let (sx, sy) = (tick_step(x1 - x0), tick_step(2.0 * y));
        let tick = 0.012 * (x1 - x0).max(2.0 * y);
        let mut strips = Vec::new();
        let mut at = Vec::new();
        let mut labels = Vec::new();
        // (None at the very edges, where half a label would be cut off.)
        let margin = 0.05 * (x1 - x0);
        for k in (((x0 + margin) / sx).ceil() as i64)..=(((x1 - margin) / sx).floor() as i64) {
            let x = k as f64 * sx;
            if k != 0 {
                strips.push([[f(x), f(-tick)], [f(x), f(tick)]]);
                at.push([f(x), f(3.0 * tick)]);
                labels.push(tick_label(x, sx));
            }
        }
        let y_in = 0.95 * y;
        for k in ((-y_in / sy).ceil() as i64)..=((y_in / sy).floor() as i64) {
            let v = k as f64 * sy;
            if k != 0 {
                strips.push([[f(-tick), f(-v)], [f(tick), f(-v)]]);
                at.push([f(-3.0 * tick), f(-v)]);
                labels.push(format!("{}j", tick_label(v, sy)));
            }
        }
        let _ = self.rec.log_static(
            format!("{base}/ticks"),
            &rr::LineStrips2D::new(strips)
                .with_colors([grey])
                .with_radii([rr::Radius::new_ui_points(0.7)]),
        );
        let _ = self.rec.log_static(
            format!("{base}/tick_labels"),
            &rr::Points2D::new(at)
                .with_colors([grey])
                .with_radii([rr::Radius::new_ui_points(0.1)])
                .with_labels(labels)
                .with_show_labels(true),
        );
        // The legend: one marker per set, in the top left corner (a label is centred on
        // its marker: far enough from the edge for the whole label to show).
        let row = 0.15 * y;
        let legend: Vec<[f32; 2]> = (0..3)
            .map(|i| [f(x0 + 0.13 * (x1 - x0)), f(-y + row * (0.7 + i as f64))])
            .collect();
        let _ = self.rec.log_static(
            format!("{base}/legend"),
            &rr::Points2D::new(legend)
                .with_colors([colors::OPEN, colors::CLOSED, colors::FROZEN].map(color))
                .with_radii([rr::Radius::new_ui_points(4.0)])
                .with_labels(["open loop", "closed loop", "frozen time"])
                .with_show_labels(true),
        );
    }

    fn log_arm(&mut self, t: f64, values: &[f64]) {
        let Some(arm) = &mut self.arm else { return };
        if t < arm.next_t {
            return;
        }
        arm.next_t = t + self.opts.arm_period;
        let q = puma::Vec6::from_fn(|i, _| values[arm.q[i]]);
        if q.iter().any(|x| !x.is_finite()) {
            return;
        }
        let frames = puma::kinematics::link_frames(&self.kinematics, &q);
        // The links' geometry is static in their frames; only the frames move.
        arm.times.push(t);
        for (j, frame) in frames.iter().enumerate().skip(1) {
            let (p, q) = pose_f32(frame);
            arm.translations[j - 1].push(p);
            arm.rotations[j - 1].push(q);
        }
        // The end-effector path grows by one segment per pose; the 3D view shows every
        // segment up to the time cursor (its visible time range), not one growing strip.
        let (ee, _) = pose_f32(&frames[6]);
        if let Some(prev) = arm.last_ee.replace(ee) {
            arm.segment_times.push(t);
            arm.segments.push([prev, ee]);
        }
    }

    /// Sends the batched columns.
    pub fn flush(&mut self) {
        self.last_flush = Instant::now();
        for s in &mut self.series {
            s.flush(&self.rec, TIMELINE);
        }
        for p in &mut self.poles {
            let (name, _, _) = pole_style(p.set);
            p.plane
                .flush(&self.rec, format!("{}poles/plane/{name}", self.prefix));
        }
        if let Some(arm) = &mut self.arm {
            arm.flush(&self.rec);
        }
    }

    /// The producer said bye (or went away): flushes and logs the end.
    pub fn close(&mut self, error: Option<&str>) {
        self.flush();
        let t = self.last_t.unwrap_or(0.0);
        match error {
            None => self.event(
                t,
                "INFO",
                &format!("{} closed after {} frames", self.who(), self.frames),
            ),
            Some(e) => self.event(
                t,
                "ERROR",
                &format!(
                    "{}: {e}; connection closed after {} frames (they are recorded)",
                    self.who(),
                    self.frames
                ),
            ),
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.flush();
    }
}
