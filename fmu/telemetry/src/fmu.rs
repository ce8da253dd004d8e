//! Telemetry for a model of the `fmi2-export` layer: the channels are the model's outputs,
//! the hello carries its parameters, one frame per communication point.
//!
//! A [`Telemetry`] lives inside the model, which is `Clone` (FMU states are clones): it is an
//! `Arc` to one shared link, so a snapshot and the running model talk through the same
//! connection. When the master restores an earlier FMU state (fmi2SetFMUstate), the frames
//! that follow carry the earlier times again: the sidecar records them at those times and
//! logs the rollback as an event. A state rebuilt by fmi2DeSerializeFMUstate holds a new,
//! unstarted link: it connects again at its first step (a new producer for the sidecar).
//! After fmi2Terminate (or fmi2Reset) the link is closed for good; a snapshot restored later
//! sends nothing.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, TryLockError};

use fmi2_export::{Causality, Group, GroupId, Logger, ModelInfo, Store, VarType};

use crate::protocol::{Channel, ChannelType, FrameWriter, Hello};
use crate::sender::{Options, Producer};

/// The outputs of a variable table as channels, in table order (arrays expanded to
/// `name[1]` …; Booleans as [`ChannelType::Boolean`]).
pub fn output_channels(groups: &[Group]) -> Vec<Channel> {
    let mut out = Vec::new();
    for g in groups.iter().filter(|g| g.causality == Causality::Output) {
        let ty = match g.ty {
            VarType::Real => ChannelType::Real,
            VarType::Boolean => ChannelType::Boolean,
            // Integer and String outputs are not sent (these models have none).
            _ => continue,
        };
        for k in 0..g.len {
            out.push(Channel {
                name: g.element_name(k),
                unit: g.unit.unwrap_or("").to_string(),
                ty,
            });
        }
    }
    out
}

/// The parameters of a model as (name, value) text: Reals in shortest round-trip form,
/// enumerations by item name, Booleans as true/false.
pub fn parameters(groups: &[Group], vars: &mut Store) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        if g.causality != Causality::Parameter {
            continue;
        }
        let id = GroupId(i);
        for k in 0..g.len {
            let v = match g.ty {
                VarType::Real => format!("{}", vars.real(id)[k]),
                VarType::Integer => format!("{}", vars.integer_mut(id)[k]),
                VarType::Enumeration(e) => {
                    let v = vars.integer_mut(id)[k];
                    e.name_of(v).map(str::to_string).unwrap_or(v.to_string())
                }
                VarType::Boolean => format!("{}", vars.boolean_mut(id)[k]),
                VarType::String => vars.string(id).to_string(),
            };
            out.push((g.element_name(k), v));
        }
    }
    out
}

/// Splits a `telemetry` value `HOST:PORT[/RUN]` into the address and the run name.
pub fn parse_target(value: &str) -> (String, Option<String>) {
    let value = value.trim();
    match value.split_once('/') {
        Some((addr, run)) if !run.is_empty() => (addr.to_string(), Some(run.to_string())),
        Some((addr, _)) => (addr.to_string(), None),
        None => (value.to_string(), None),
    }
}

/// The run name when the address names none: the same for every FMU of one process.
pub fn default_run() -> String {
    format!("pid{}", std::process::id())
}

#[derive(Debug, Clone, Copy)]
struct Out {
    group: GroupId,
    boolean: bool,
    len: usize,
}

#[derive(Debug, Default)]
enum Link {
    /// Not yet decided: the first step reads the parameter.
    #[default]
    Unstarted,
    /// The parameter is empty.
    Off,
    /// Sending.
    On {
        producer: Box<Producer>,
        outputs: Vec<Out>,
    },
    /// Finished (fmi2Terminate).
    Closed,
}

#[derive(Debug, Default)]
struct Shared {
    link: Mutex<Link>,
    /// The first step happened (the link is decided): `begin` returns at once.
    started: AtomicBool,
    /// The link is on (a producer sends the frames), until `finish`: the steps ask this,
    /// lock-free, before they take the link or compute what only the frame needs.
    sending: AtomicBool,
    /// Frames not sent because the link was in use by another thread at that moment.
    busy: AtomicU64,
}

/// A model's telemetry handle; cheap to clone (see the module documentation).
#[derive(Debug, Clone, Default)]
pub struct Telemetry {
    shared: Arc<Shared>,
}

fn fill(outputs: &[Out], vars: &mut Store, w: &mut FrameWriter<'_>) {
    for o in outputs {
        if o.boolean {
            // Store::boolean reads the first element only; the writable view is only read.
            w.push_bools(&vars.boolean_mut(o.group)[..o.len]);
        } else {
            w.push_all(&vars.real(o.group)[..o.len]);
        }
    }
}

impl Telemetry {
    fn lock(&self) -> std::sync::MutexGuard<'_, Link> {
        self.shared.link.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Whether frames go out at each step (the link is on): lock-free, for the step's hot
    /// path.
    #[inline]
    pub fn sending(&self) -> bool {
        self.shared.sending.load(Ordering::Acquire)
    }

    /// Whether frames are being sent.
    pub fn is_on(&self) -> bool {
        matches!(*self.lock(), Link::On { .. })
    }

    /// At the start of a step at `t`: on the first call, reads the String parameter
    /// `param` (`HOST:PORT[/RUN]`, empty: off), starts the producer (hello with the
    /// model's outputs and parameters) and sends the frame of the current outputs at `t`.
    /// Later calls do nothing.
    #[inline]
    pub fn begin(
        &self,
        log: &Logger,
        vars: &mut Store,
        info: &ModelInfo,
        groups: &'static [Group],
        param: GroupId,
        t: f64,
    ) {
        if !self.shared.started.load(Ordering::Acquire) {
            self.start(log, vars, info, groups, param, t);
        }
    }

    #[cold]
    fn start(
        &self,
        log: &Logger,
        vars: &mut Store,
        info: &ModelInfo,
        groups: &'static [Group],
        param: GroupId,
        t: f64,
    ) {
        let mut link = self.lock();
        if !matches!(*link, Link::Unstarted) {
            return;
        }
        self.shared.started.store(true, Ordering::Release);
        // Off: decided without allocating (doStep stays allocation-free).
        if vars.string(param).trim().is_empty() {
            *link = Link::Off;
            return;
        }
        let value = vars.string(param).to_string();
        let (addr, run) = parse_target(&value);
        let hello = Hello {
            model: info.name.to_string(),
            instance: log.instance_name().to_string(),
            run: run.unwrap_or_else(default_run),
            channels: output_channels(groups),
            params: parameters(groups, vars),
        };
        let outputs = groups
            .iter()
            .enumerate()
            .filter(|(_, g)| {
                g.causality == Causality::Output && matches!(g.ty, VarType::Real | VarType::Boolean)
            })
            .map(|(i, g)| Out {
                group: GroupId(i),
                boolean: g.ty == VarType::Boolean,
                len: g.len,
            })
            .collect();
        let producer = Box::new(Producer::start(&addr, &hello, Options::default()));
        *link = Link::On { producer, outputs };
        self.shared.sending.store(true, Ordering::Release);
        drop(link);
        self.send(log, vars, t);
    }

    /// Sends the frame of the current outputs stamped `t` (the end of the step just done).
    /// Allocation-free; warns once through the logger if the link fails.
    #[inline]
    pub fn send(&self, log: &Logger, vars: &mut Store, t: f64) {
        if self.sending() {
            self.send_frame(log, vars, t);
        }
    }

    fn send_frame(&self, log: &Logger, vars: &mut Store, t: f64) {
        // Never waits: the FMI rules let one thread at a time call an instance (and so use
        // its states' shared link), so the link is free. A master that steps an instance
        // from two threads at once gets the frame counted as not sent, not a blocked step.
        let mut link = match self.shared.link.try_lock() {
            Ok(l) => l,
            Err(TryLockError::Poisoned(p)) => p.into_inner(),
            Err(TryLockError::WouldBlock) => {
                self.shared.busy.fetch_add(1, Ordering::Relaxed);
                return;
            }
        };
        if let Link::On { producer, outputs } = &mut *link
            && let Some(w) = producer.frame(t, |w| fill(outputs, vars, w))
        {
            log.warning(&w);
        }
    }

    /// fmi2Terminate / fmi2FreeInstance: flushes everything, says bye, waits for the ack and
    /// warns how many frames were not delivered (if any).
    pub fn finish(&self, log: &Logger) {
        let mut link = self.lock();
        let old = std::mem::replace(&mut *link, Link::Closed);
        self.shared.sending.store(false, Ordering::Release);
        let Link::On { mut producer, .. } = old else {
            if matches!(old, Link::Off) {
                *link = Link::Off;
            }
            return;
        };
        let r = producer.finish();
        let busy = self.shared.busy.load(Ordering::Relaxed);
        if busy > 0 {
            log.warning(&format!(
                "telemetry to {}: {busy} frames were not sent: another thread was using the instance (the FMI rules allow one thread at a time per instance)",
                producer.addr()
            ));
        }
        if r.not_delivered() > 0 {
            let why = r.error.as_deref().unwrap_or("no acknowledgement");
            let mut text = format!(
                "telemetry to {}: {} of {} frames were not delivered",
                producer.addr(),
                r.not_delivered(),
                r.produced
            );
            if r.stalled > 0 {
                text += &format!(" ({} dropped: no free buffer)", r.stalled);
            }
            if r.unconfirmed > 0 {
                text += &format!(
                    " ({} written before the failure were not acknowledged and may have arrived)",
                    r.unconfirmed
                );
            }
            text += &format!("; cause: {why}");
            log.warning(&text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::{Layout, Variability};

    /// A port nobody listens on: the link starts (and fails in the sender thread).
    static GROUPS: &[Group] = &[
        Group::string_parameter("telemetry", "127.0.0.1:9"),
        Group::real_output("x", 2, Variability::Continuous),
    ];
    const INFO: ModelInfo = ModelInfo {
        name: "Test",
        guid: "{0}",
        description: "",
        version: "0",
        default_experiment: None,
        log_categories: &[],
        model_exchange: None,
        directional_derivatives: false,
    };

    fn produced(t: &Telemetry) -> u64 {
        match &*t.shared.link.lock().unwrap() {
            Link::On { producer, .. } => producer.produced(),
            _ => panic!("the link is not on"),
        }
    }

    #[test]
    fn a_step_never_waits_for_the_link_and_a_frame_it_skips_is_counted() {
        let log = Logger::new(None, std::ptr::null_mut(), "t", false, &[]);
        let mut vars = Store::new(&Layout::new(GROUPS));
        let t = Telemetry::default();
        t.begin(&log, &mut vars, &INFO, GROUPS, GroupId(0), 0.0);
        assert_eq!(produced(&t), 1, "the frame at t0");
        t.send(&log, &mut vars, 0.001);
        assert_eq!(produced(&t), 2);
        // Another thread (a master breaking the FMI rules, here the test) holds the link.
        let held = t.shared.link.lock().unwrap();
        let other = t.clone();
        let (log2, mut vars2) = (log.clone(), Store::new(&Layout::new(GROUPS)));
        std::thread::spawn(move || other.send(&log2, &mut vars2, 0.002))
            .join()
            .unwrap();
        drop(held);
        assert_eq!(t.shared.busy.load(Ordering::Relaxed), 1);
        assert_eq!(produced(&t), 2, "the skipped frame was not queued");
        t.finish(&log);
        assert!(!t.is_on());
    }
}
