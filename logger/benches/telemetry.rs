//! Benchmarks of the sidecar and of telemetry's cost:
//!
//! - `ingest`: one plant (58 channels) and one controller (96 channels) stream of a 6 s run
//!   at 1 ms (6001 frames each, the paper run's real outputs) sent concurrently over
//!   loopback TCP into the sidecar, which records them (to /dev/null: the encoding is done,
//!   the disk is left out);
//! - `paper_run/off`, `paper_run/telemetry`: the paper run (fault case 1, tuned hybrid,
//!   6 s at 1 ms) with both FMU models driven in-process through `fmi2_export::Instance`,
//!   without and with telemetry into an in-process sidecar (run time includes the flush,
//!   bye and ack at fmi2Terminate).
//!
//! After criterion's lines, a summary prints the ingest rate in scalar samples per second,
//! the run times and the ratios the issue asks for.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use puma_logger::inprocess::{closed_loop, paper_params};
use puma_logger::record::{RecordOptions, Recorder, Sinks};
use puma_logger::serve::serve;
use puma_telemetry::fmu::output_channels;
use puma_telemetry::protocol::{self, Hello};

const STEPS: u64 = 6001;

fn recorder() -> Arc<Recorder> {
    let sinks = Sinks {
        save: Some("/dev/null".into()),
        connect: None,
    };
    Arc::new(Recorder::new(&sinks, Some("bench"), RecordOptions::default()).unwrap())
}

/// A sidecar that ends when its producers have closed.
fn sidecar() -> (String, std::thread::JoinHandle<()>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let rec = recorder();
    let t = std::thread::spawn(move || {
        serve(l, rec.clone(), Arc::new(AtomicBool::new(false)), false).unwrap();
        Arc::try_unwrap(rec).ok().unwrap().close().unwrap();
    });
    (addr, t)
}

/// The stream a producer sends for `rows` (one frame per communication point).
fn stream(
    model: &str,
    instance: &str,
    groups: &'static [fmi2_export::Group],
    time: &[f64],
    rows: &[Vec<f64>],
) -> (Vec<u8>, u64) {
    let hello = Hello {
        model: model.into(),
        instance: instance.into(),
        run: "bench".into(),
        channels: output_channels(groups),
        params: vec![],
    };
    let n = hello.channels.len();
    let mut s = protocol::preamble().to_vec();
    s.extend(protocol::encode_hello(&hello));
    let mut buf = vec![0u8; protocol::frame_len(n)];
    for (k, (t, row)) in time.iter().zip(rows).enumerate() {
        assert_eq!(row.len(), n);
        protocol::write_frame(&mut buf, *t, k as u64, row.iter().copied());
        s.extend_from_slice(&buf);
    }
    s.extend_from_slice(&protocol::encode_bye(time.len() as u64));
    (s, (time.len() * n) as u64)
}

fn send(mut s: TcpStream, bytes: &[u8]) {
    s.write_all(bytes).unwrap();
    let mut ack = [0u8; 13];
    s.read_exact(&mut ack).unwrap();
    assert_eq!(protocol::decode_ack(&ack).unwrap(), STEPS);
}

/// One ingest of both streams; returns the time from the first byte to the last ack.
fn ingest_once(streams: &[(Vec<u8>, u64)]) -> Duration {
    let (addr, server) = sidecar();
    // Both connect before either sends: a sidecar without --stay ends when every producer
    // that connected has closed, and the first stream may be done before the second starts.
    let conns: Vec<TcpStream> = streams
        .iter()
        .map(|_| TcpStream::connect(&addr).unwrap())
        .collect();
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for ((bytes, _), c) in streams.iter().zip(conns) {
            s.spawn(move || send(c, bytes));
        }
    });
    let dt = t0.elapsed();
    server.join().unwrap();
    dt
}

/// The streams of the paper run's two FMUs (their real outputs).
fn streams() -> Vec<(Vec<u8>, u64)> {
    let (p, c) = paper_params();
    let run = closed_loop(6.0, 1e-3, &p, &c, None, true).unwrap();
    assert_eq!(run.time.len() as u64, STEPS);
    vec![
        stream(
            "PumaPlant",
            "plant",
            puma_plant::variables::VARIABLES,
            &run.time,
            &run.plant,
        ),
        stream(
            "PumaController",
            "controller",
            puma_controller::variables::VARIABLES,
            &run.time,
            &run.controller,
        ),
    ]
}

/// A receiver that decodes and acknowledges but records nothing: what the FMUs' side of
/// telemetry costs, without the sidecar's recording work competing for the CPU.
fn discard() -> (String, std::thread::JoinHandle<()>) {
    let (addr, receiver) = puma_telemetry::discard::spawn(2).unwrap();
    let t = std::thread::spawn(move || {
        receiver.join().unwrap().unwrap();
    });
    (addr, t)
}

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Off,
    Sidecar,
    Discard,
}

fn paper_run(mode: Mode) -> Duration {
    let (p, c) = paper_params();
    if mode != Mode::Off {
        let (addr, server) = if mode == Mode::Sidecar {
            sidecar()
        } else {
            discard()
        };
        let t0 = Instant::now();
        closed_loop(6.0, 1e-3, &p, &c, Some(&addr), false).unwrap();
        let dt = t0.elapsed();
        server.join().unwrap();
        dt
    } else {
        let t0 = Instant::now();
        closed_loop(6.0, 1e-3, &p, &c, None, false).unwrap();
        t0.elapsed()
    }
}

fn benches(c: &mut Criterion) {
    let s = streams();
    let mut g = c.benchmark_group("sidecar");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("ingest_2x6001_frames", |b| {
        b.iter_custom(|n| (0..n).map(|_| ingest_once(&s)).sum())
    });
    g.finish();
    let mut g = c.benchmark_group("paper_run");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("off", |b| {
        b.iter_custom(|n| (0..n).map(|_| paper_run(Mode::Off)).sum())
    });
    g.bench_function("telemetry", |b| {
        b.iter_custom(|n| (0..n).map(|_| paper_run(Mode::Sidecar)).sum())
    });
    g.bench_function("telemetry_discard", |b| {
        b.iter_custom(|n| (0..n).map(|_| paper_run(Mode::Discard)).sum())
    });
    g.finish();
}

/// CPU time of the calling thread (the FMU thread of an in-process run).
fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// The FMU thread's CPU time for one paper run.
fn paper_run_cpu(mode: Mode) -> Duration {
    let (p, c) = paper_params();
    let (addr, server) = match mode {
        Mode::Off => (None, None),
        Mode::Sidecar => {
            let (a, s) = sidecar();
            (Some(a), Some(s))
        }
        Mode::Discard => {
            let (a, s) = discard();
            (Some(a), Some(s))
        }
    };
    let t0 = thread_cpu();
    closed_loop(6.0, 1e-3, &p, &c, addr.as_deref(), false).unwrap();
    let dt = thread_cpu() - t0;
    if let Some(s) = server {
        s.join().unwrap();
    }
    dt
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Rounds of the paired summary.
const ROUNDS: usize = 31;

fn summary() {
    let s = streams();
    let samples: u64 = s.iter().map(|x| x.1).sum();
    let ingest = median((0..7).map(|_| ingest_once(&s).as_secs_f64()).collect());
    // Each round runs the three modes back to back, in an order that rotates: the ratios
    // compare runs made under the same conditions (this shared VM's speed drifts by ±20 %
    // within minutes); round 0 only warms up.
    let modes = [Mode::Off, Mode::Discard, Mode::Sidecar];
    let (mut wall, mut cpu) = (vec![Vec::new(); 3], vec![Vec::new(); 3]);
    let (mut on_ratio, mut bare_ratio, mut cpu_ratio) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..=ROUNDS {
        let mut w = [0.0; 3];
        let mut c = [0.0; 3];
        for k in 0..3 {
            let m = (round + k) % 3;
            w[m] = paper_run(modes[m]).as_secs_f64();
            c[m] = paper_run_cpu(modes[m]).as_secs_f64();
        }
        if round == 0 {
            continue;
        }
        for m in 0..3 {
            wall[m].push(w[m]);
            cpu[m].push(c[m]);
        }
        bare_ratio.push(w[1] / w[0]);
        on_ratio.push(w[2] / w[0]);
        cpu_ratio.push(c[1] / c[0]);
    }
    let ms = |v: &Vec<f64>| median(v.clone()) * 1e3;
    let pct = |v: Vec<f64>| (median(v) - 1.0) * 100.0;
    let off = median(wall[0].clone());
    let rate = samples as f64 / ingest;
    let produced = samples as f64 / off;
    println!();
    println!(
        "summary (ingest: median of 7; paper runs: {ROUNDS} rounds of the three modes, ratios within a round):"
    );
    println!(
        "  sidecar ingest: {samples} scalar samples in {:.1} ms = {:.3e} samples/s",
        ingest * 1e3,
        rate
    );
    println!(
        "  paper run (6 s at 1 ms, in-process): {:.1} ms without telemetry; {:.1} ms with the sidecar recording ({:+.1} %); {:.1} ms into a receiver that only decodes ({:+.1} %)",
        ms(&wall[0]),
        ms(&wall[2]),
        pct(on_ratio),
        ms(&wall[1]),
        pct(bare_ratio)
    );
    println!(
        "  CPU time of the simulation thread: {:.1} ms without telemetry, {:.1} ms into the receiver that only decodes ({:+.1} %)",
        ms(&cpu[0]),
        ms(&cpu[1]),
        pct(cpu_ratio)
    );
    println!(
        "  the in-process run produces {:.3e} samples/s; the sidecar ingests {:.2}x that, {:.0}x a real-time run ({:.3e} samples/s)",
        produced,
        rate / produced,
        rate / (samples as f64 / 6.0),
        samples as f64 / 6.0
    );
}

criterion_group!(group, benches);

fn main() {
    group();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
