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

use crate::layout::{self, Rgba, Role, Target, colors};

/// The application id of every recording.
pub const APP_ID: &str = "puma_ftc";
/// The timeline of the simulation time.
pub const TIMELINE: &str = "sim_time";
/// The text log of events.
pub const EVENTS: &str = "events";
/// The parameters of every producer in one Markdown document (each producer's also at
/// `meta/{instance}`).
pub const PARAMETERS: &str = "meta";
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
        let mut b = RecordingStreamBuilder::new(APP_ID)
            .default_enabled(true)
            .with_blueprint(layout::blueprint());
        if let Some(n) = name {
            b = b.recording_name(n);
        }
        let rec = match (&sinks.save, &sinks.connect) {
            (None, None) => return Err(RecordError::NoSink),
            (Some(p), None) => b.set_sinks((file_sink(p)?,))?,
            (None, Some(u)) => b.set_sinks((grpc_sink(u)?,))?,
            (Some(p), Some(u)) => b.set_sinks((file_sink(p)?, grpc_sink(u)?))?,
        };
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
        }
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
}

#[derive(Debug)]
struct Arm {
    path: String,
    q: [usize; 6],
    ghost: bool,
    trail: Vec<[f32; 3]>,
    next_t: f64,
}

/// One producer's part of the recording.
pub struct Session {
    recorder: Arc<Recorder>,
    rec: RecordingStream,
    hello: Hello,
    peer: String,
    targets: Vec<Target>,
    times: Vec<f64>,
    cols: Vec<Vec<f64>>,
    last_flush: Instant,
    frames: u64,
    last_t: Option<f64>,
    flags: Vec<Flag>,
    poles: Vec<Poles>,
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

impl Session {
    fn new(
        recorder: Arc<Recorder>,
        peer: &str,
        hello: Hello,
        role: Role,
        prefix: String,
    ) -> Session {
        let rec = recorder.rec.clone();
        let targets: Vec<Target> = hello
            .channels
            .iter()
            .map(|c| layout::target(role, &hello.instance, &prefix, &c.name, &c.unit))
            .collect();
        for t in &targets {
            let mut style = rr::SeriesLines::new()
                .with_names([t.label.as_str()])
                .with_colors([color(t.color)]);
            if t.step {
                style = style.with_interpolation_mode(rr::components::InterpolationMode::StepAfter);
            }
            let _ = rec.log_static(t.path.as_str(), &style);
        }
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
                    poles.push(Poles {
                        set,
                        re,
                        im,
                        last: None,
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
            trail: Vec::new(),
            next_t: f64::NEG_INFINITY,
        });
        recorder.parameters(
            role,
            format!("meta/{}", layout::sanitize(&hello.instance)),
            metadata(&hello, peer),
        );
        let n = hello.channels.len();
        let batch = recorder.opts.batch;
        Session {
            opts: recorder.opts,
            recorder,
            rec,
            peer: peer.to_string(),
            targets,
            times: Vec::with_capacity(batch),
            cols: (0..n).map(|_| Vec::with_capacity(batch)).collect(),
            last_flush: Instant::now(),
            frames: 0,
            last_t: None,
            flags,
            poles,
            arm,
            kinematics: puma::Model::puma560_with(puma::model::Payload::NONE),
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

    /// The entity path of each channel, in channel order.
    pub fn paths(&self) -> impl Iterator<Item = &str> {
        self.targets.iter().map(|t| t.path.as_str())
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
            }
        }
        self.times.push(t);
        for (col, &v) in self.cols.iter_mut().zip(values) {
            col.push(v);
        }
        self.frames += 1;
        self.last_t = Some(t);
        self.flag_events(t, values);
        self.log_poles(t, values);
        self.log_arm(t, values);
        if self.times.len() >= self.opts.batch
            || (self.frames.is_multiple_of(64)
                && self.last_flush.elapsed() >= self.opts.flush_every)
        {
            self.flush();
        }
    }

    /// Flushes the batch if it waited longer than the flush interval (call when idle).
    pub fn tick(&mut self) {
        if !self.times.is_empty() && self.last_flush.elapsed() >= self.opts.flush_every {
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
        let mut changed = Vec::new();
        for p in &mut self.poles {
            let mut now = [0.0; 24];
            for k in 0..12 {
                now[k] = values[p.re[k]];
                now[12 + k] = values[p.im[k]];
            }
            if p.last.is_some_and(|l| l == now) {
                continue;
            }
            p.last = Some(now);
            changed.push((p.set, now));
        }
        if changed.is_empty() {
            return;
        }
        self.rec.set_duration_secs(TIMELINE, t);
        for (set, now) in &changed {
            let (name, c, r) = match set {
                PoleSet::Open => ("open", colors::OPEN, 6.0),
                PoleSet::Closed => ("closed", colors::CLOSED, 5.0),
                PoleSet::Frozen => ("frozen", colors::FROZEN, 3.5),
            };
            let pts: Vec<[f32; 2]> = (0..12)
                .filter(|&k| now[k].is_finite() && now[12 + k].is_finite())
                .map(|k| [now[k] as f32, now[12 + k] as f32])
                .collect();
            let (z0, z1) = layout::ZOOM_RE;
            let zoom: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| {
                    (z0..=z1).contains(&(p[0] as f64)) && (p[1] as f64).abs() <= layout::ZOOM_IM
                })
                .copied()
                .collect();
            let _ = self.rec.log(
                format!("{}poles/plane/{name}", self.prefix),
                &rr::Points2D::new(pts)
                    .with_colors([color(c)])
                    .with_radii([rr::Radius::new_ui_points(r)]),
            );
            let _ = self.rec.log(
                format!("{}poles/zoom/{name}", self.prefix),
                &rr::Points2D::new(zoom)
                    .with_colors([color(c)])
                    .with_radii([rr::Radius::new_ui_points(r)]),
            );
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
        self.log_plane(&format!("{}poles/plane", self.prefix), x0, x1, y, 3.0);
        let (z0, z1) = layout::ZOOM_RE;
        self.log_plane(
            &format!("{}poles/zoom", self.prefix),
            z0,
            z1,
            layout::ZOOM_IM,
            1.0,
        );
    }

    /// Axes, ticks and the stable half plane of a pole plot over [x0, x1] × [−y, y].
    fn log_plane(&self, base: &str, x0: f64, x1: f64, y: f64, label_size: f32) {
        let f = |v: f64| v as f32;
        let _ = self.rec.log_static(
            format!("{base}/stable_half_plane"),
            &rr::Boxes2D::from_mins_and_sizes([[f(x0), f(-y)]], [[f(-x0), f(2.0 * y)]])
                .with_colors([color([44, 160, 44, 255])])
                .with_labels(["stable half plane: Re < 0"]),
        );
        let _ = self.rec.log_static(
            format!("{base}/axes"),
            &rr::LineStrips2D::new([[[f(x0), 0.0], [f(x1), 0.0]], [[0.0, f(-y)], [0.0, f(y)]]])
                .with_colors([color([200, 200, 200, 255]), color([230, 60, 60, 255])])
                .with_radii([rr::Radius::new_ui_points(1.0)])
                .with_labels(["Re [1/s]", "Im [1/s]"]),
        );
        // Ticks at a 1-2-5 step, about five per axis.
        let step = |span: f64| {
            let raw = span / 5.0;
            let p = 10f64.powf(raw.log10().floor());
            [1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .map(|m| m * p)
                .find(|s| *s >= raw)
                .unwrap_or(10.0 * p)
        };
        let (sx, sy) = (step(x1 - x0), step(2.0 * y));
        let tick = 0.015 * (x1 - x0).max(2.0 * y);
        let mut strips = Vec::new();
        let mut labels = Vec::new();
        let mut k = (x0 / sx).ceil() as i64;
        while (k as f64) * sx <= x1 {
            let x = k as f64 * sx;
            if k != 0 {
                strips.push([[f(x), f(-tick)], [f(x), f(tick)]]);
                labels.push(format!("{x}"));
            }
            k += 1;
        }
        let mut k = (-y / sy).ceil() as i64;
        while (k as f64) * sy <= y {
            let v = k as f64 * sy;
            if k != 0 {
                strips.push([[f(-tick), f(v)], [f(tick), f(v)]]);
                labels.push(format!("{v}j"));
            }
            k += 1;
        }
        let _ = self.rec.log_static(
            format!("{base}/ticks"),
            &rr::LineStrips2D::new(strips)
                .with_colors([color([200, 200, 200, 255])])
                .with_radii([rr::Radius::new_ui_points(label_size.min(1.0))])
                .with_labels(labels),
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
        let pts: Vec<[f32; 3]> = frames
            .iter()
            .map(|f| {
                let p = f.translation;
                [p.x as f32, p.y as f32, p.z as f32]
            })
            .collect();
        arm.trail.push(pts[6]);
        self.rec.set_duration_secs(TIMELINE, t);
        let (link_color, joint_color, width) = if arm.ghost {
            (colors::GHOST, colors::GHOST, 0.02)
        } else {
            ([90, 90, 100, 255], [31, 119, 180, 255], 0.03)
        };
        let _ = self.rec.log(
            format!("{}/links", arm.path),
            &rr::LineStrips3D::new([pts.clone()])
                .with_colors([color(link_color)])
                .with_radii([rr::Radius::new_scene_units(width)]),
        );
        let labels = ["base", "j2", "j3", "j4", "j5", "j6", "ee"];
        let mut joints = rr::Points3D::new(pts)
            .with_colors([color(joint_color)])
            .with_radii([rr::Radius::new_scene_units(width * 1.4)]);
        if !arm.ghost {
            joints = joints.with_labels(labels);
        }
        let _ = self.rec.log(format!("{}/joints", arm.path), &joints);
        let trail_color = if arm.ghost {
            colors::DESIRED
        } else {
            colors::FAULT
        };
        let _ = self.rec.log(
            format!("{}/ee_path", arm.path),
            &rr::LineStrips3D::new([arm.trail.clone()])
                .with_colors([color(trail_color)])
                .with_radii([rr::Radius::new_ui_points(1.5)]),
        );
    }

    /// Sends the batched columns.
    pub fn flush(&mut self) {
        self.last_flush = Instant::now();
        if self.times.is_empty() {
            return;
        }
        let time = rr::TimeColumn::new_duration_secs(TIMELINE, self.times.drain(..));
        for (t, col) in self.targets.iter().zip(&mut self.cols) {
            match rr::Scalars::new(col.drain(..)).columns_of_unit_batches() {
                Ok(c) => {
                    let _ = self.rec.send_columns(t.path.as_str(), [time.clone()], c);
                }
                Err(e) => eprintln!("puma-logger: cannot encode {}: {e}", t.path),
            }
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
