//! Benchmark of the evaluation backends: the iceoryx2 process pool against
//! in-process rayon threads. Driven by scripts/bench_dispatch.sh and
//! scripts/bench_throughput.sh; measures, asserts nothing.
//!
//! `bench_pool dispatch [--evaluators E] [--in-flight K] [--jobs N] [--reps R] [--round-trips M]`
//!   Null task (no work): per-job dispatch cost with many jobs in flight
//!   (batch wall time / jobs, median and p99 over R batches of N jobs), and the
//!   latency of a one-job batch (median and p99 over M round trips).
//!
//! `bench_pool dispatch-zenoh [--evaluators E] [--in-flight K] [--jobs N] [--reps R] [--round-trips M]`
//!   The same over zenoh on loopback: a listening pool with no local
//!   evaluator and E `hoap-evaluator --connect` processes of one slot each,
//!   against the iceoryx2 pool of E evaluators in the same run.
//!
//! `bench_pool throughput [--task kick|sit|null] [--spin-us S] [--task-file FILE] [--jobs-per-evaluator J] [--max-evaluators E]`
//!   A real evaluation: the built-in kick or sit on its seed genome, the null
//!   task busy-waiting S microseconds (default 500000, about one kick), or any
//!   task file written by `hoap_protocol::wire`:
//!   evaluations per second with 1..=E evaluators (and threads), the parallel
//!   efficiency rate(E) / (E x rate(1)), and the dispatch overhead as a
//!   fraction of the evaluation time.
//!
//! `bench_pool scaling [--sleep-us S] [--evaluators 8,32,128] [--jobs-per-evaluator J] [--in-flight K]`
//!   How far one coordinator scales: the null task sleeping S microseconds
//!   (default 20000), so that evaluators cost no CPU, with each count of
//!   evaluators, over the iceoryx2 pool and over zenoh on loopback (E
//!   `hoap-evaluator --connect` processes of one slot). For each: the jobs
//!   per second sustained, against E / S (what the evaluators could take),
//!   and the coordinator's CPU per job (this process's user + system time;
//!   the evaluators are other processes). docs/figures.md derives from these
//!   how many evaluators of a 0.1 s kick one coordinator keeps busy.
//!
//! The baseline is the threads backend (`backend::threads`).

use std::time::Instant;

use hoap_coordinator::backend::Backend;
use hoap_coordinator::backend::ThreadsBackend;
use hoap_coordinator::backend::{PoolConfig, ProcessPool};
use hoap_tasks::KickTask;
use hoap_tasks::NullTask;
use hoap_tasks::SitTask;
use hoap_tasks::TaskSpec;

/// The threads backend with `threads` workers.
fn threads_backend(task: &TaskSpec, threads: usize) -> ThreadsBackend {
    ThreadsBackend::new(task.clone(), threads).expect("rayon pool")
}

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    match args.iter().position(|a| a == name) {
        Some(i) => match args.get(i + 1).and_then(|v| v.parse().ok()) {
            Some(v) => v,
            None => {
                eprintln!("bench_pool: {name} needs a value");
                std::process::exit(2);
            }
        },
        None => default,
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn stats_us(mut samples: Vec<f64>) -> (f64, f64) {
    samples.sort_by(f64::total_cmp);
    (
        percentile(&samples, 0.5) * 1e6,
        percentile(&samples, 0.99) * 1e6,
    )
}

fn genomes(count: usize, genes: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|i| {
            (0..genes)
                .map(|g| ((i * 31 + g * 7) % 101) as f64 / 100.0)
                .collect()
        })
        .collect()
}

fn pool(task: &TaskSpec, evaluators: usize, in_flight: usize) -> ProcessPool {
    let config = PoolConfig {
        evaluators,
        in_flight,
        ..PoolConfig::default()
    };
    match ProcessPool::start(task.clone(), config) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("bench_pool: cannot start the pool: {e}");
            std::process::exit(1);
        }
    }
}

fn dispatch(args: &[String]) {
    let evaluators: usize = arg(args, "--evaluators", 2);
    let in_flight: usize = arg(args, "--in-flight", 4);
    let jobs: usize = arg(args, "--jobs", 20_000);
    let reps: usize = arg(args, "--reps", 15);
    let round_trips: usize = arg(args, "--round-trips", 5_000);
    let task = TaskSpec::Null(NullTask {
        genes: 8,
        spin_us: 0,
        sleep_us: 0,
    });
    let batch = genomes(jobs, 8);
    let one = genomes(1, 8);
    println!(
        "dispatch: null task, {jobs} jobs per batch x {reps} batches, {round_trips} single-job round trips"
    );

    let mut p = pool(&task, evaluators, in_flight);
    p.evaluate_batch(&batch[..1000]).unwrap(); // warm-up
    let per_job: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            p.evaluate_batch(&batch).unwrap();
            t.elapsed().as_secs_f64() / jobs as f64
        })
        .collect();
    let rtt: Vec<f64> = (0..round_trips)
        .map(|_| {
            let t = Instant::now();
            p.evaluate_batch(&one).unwrap();
            t.elapsed().as_secs_f64()
        })
        .collect();
    drop(p);
    let (pm, pp) = stats_us(per_job);
    let (rm, rp) = stats_us(rtt);

    let mut threads = threads_backend(&task, evaluators);
    threads.evaluate_batch(&batch[..1000]).unwrap();
    let t_per_job: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            threads.evaluate_batch(&batch).unwrap();
            t.elapsed().as_secs_f64() / jobs as f64
        })
        .collect();
    let t_rtt: Vec<f64> = (0..round_trips)
        .map(|_| {
            let t = Instant::now();
            threads.evaluate_batch(&one).unwrap();
            t.elapsed().as_secs_f64()
        })
        .collect();
    let (tm, tp) = stats_us(t_per_job);
    let (trm, trp) = stats_us(t_rtt);

    println!("{:<44} {:>12} {:>12}", "", "median [us]", "p99 [us]");
    println!(
        "{:<44} {pm:>12.2} {pp:>12.2}",
        format!("pool ({evaluators} evaluators, {in_flight} in flight): per job")
    );
    println!("{:<44} {rm:>12.2} {rp:>12.2}", "pool: one-job round trip");
    println!(
        "{:<44} {tm:>12.2} {tp:>12.2}",
        format!("threads ({evaluators}): per job")
    );
    println!(
        "{:<44} {trm:>12.2} {trp:>12.2}",
        "threads: one-job round trip"
    );
    println!(
        "target: pool per-job dispatch < 50 us median: {} ({pm:.2} us)",
        if pm < 50.0 { "met" } else { "NOT met" }
    );
}

/// Per-job cost with jobs in flight and one-job round trips of `p` (median, p99 in us).
fn measure(
    p: &mut dyn Backend,
    batch: &[Vec<f64>],
    reps: usize,
    round_trips: usize,
) -> [(f64, f64); 2] {
    p.evaluate_batch(&batch[..batch.len().min(1000)]).unwrap(); // warm-up
    let per_job: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            p.evaluate_batch(batch).unwrap();
            t.elapsed().as_secs_f64() / batch.len() as f64
        })
        .collect();
    let one = &batch[..1];
    let rtt: Vec<f64> = (0..round_trips)
        .map(|_| {
            let t = Instant::now();
            p.evaluate_batch(one).unwrap();
            t.elapsed().as_secs_f64()
        })
        .collect();
    [stats_us(per_job), stats_us(rtt)]
}

/// A listening pool with no local evaluator and `evaluators` processes of
/// `hoap-evaluator --connect` (one slot each) joined to it over zenoh on
/// loopback; ready when every one has joined.
fn zenoh_pool(
    task: &TaskSpec,
    evaluators: usize,
    in_flight: usize,
) -> (ProcessPool, Vec<std::process::Child>) {
    use hoap_coordinator::backend::RemoteConfig;
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port");
    let listen = format!("tcp/127.0.0.1:{port}");
    let remote = RemoteConfig {
        listen: listen.clone(),
        auth_dictionary: None,
        token_file: None,
        await_remote: evaluators,
    };
    let config = PoolConfig {
        evaluators: 0,
        in_flight,
        ..PoolConfig::default()
    };
    let mut p = ProcessPool::start_listening(task.clone(), config, &remote).unwrap_or_else(|e| {
        eprintln!("bench_pool: cannot start the listening pool: {e}");
        std::process::exit(1);
    });
    let token = p.remote_token().expect("it listens");
    let bin = std::env::current_exe()
        .unwrap()
        .parent()
        .and_then(|d| d.parent())
        .map(|d| d.join("hoap-evaluator"))
        .expect("target/<profile>/hoap-evaluator");
    let children = (0..evaluators)
        .map(|_| {
            std::process::Command::new(&bin)
                .args(["--connect", &listen, "--token", &token, "--workers", "1"])
                .stderr(std::process::Stdio::null())
                .spawn()
                .expect("hoap-evaluator starts")
        })
        .collect();
    p.await_remote(evaluators).unwrap();
    (p, children)
}

fn dispatch_zenoh(args: &[String]) {
    let evaluators: usize = arg(args, "--evaluators", 2);
    let in_flight: usize = arg(args, "--in-flight", 4);
    let jobs: usize = arg(args, "--jobs", 5_000);
    let reps: usize = arg(args, "--reps", 7);
    let round_trips: usize = arg(args, "--round-trips", 1_000);
    let task = TaskSpec::Null(NullTask {
        genes: 8,
        spin_us: 0,
        sleep_us: 0,
    });
    let batch = genomes(jobs, 8);
    println!(
        "dispatch over zenoh (loopback): null task, {jobs} jobs per batch x {reps} batches, {round_trips} single-job round trips"
    );
    let (mut p, mut children) = zenoh_pool(&task, evaluators, in_flight);
    let [(zm, zp), (zrm, zrp)] = measure(&mut p, &batch, reps, round_trips);
    drop(p); // the run's end: the evaluators leave
    for c in &mut children {
        let _ = c.wait();
    }
    let mut local = pool(&task, evaluators, in_flight);
    let [(pm, pp), (rm, rp)] = measure(&mut local, &batch, reps, round_trips);
    drop(local);
    println!("{:<48} {:>12} {:>12}", "", "median [us]", "p99 [us]");
    println!(
        "{:<48} {zm:>12.2} {zp:>12.2}",
        format!("zenoh ({evaluators} remote, {in_flight} in flight): per job")
    );
    println!(
        "{:<48} {zrm:>12.2} {zrp:>12.2}",
        "zenoh: one-job round trip"
    );
    println!(
        "{:<48} {pm:>12.2} {pp:>12.2}",
        format!("iceoryx2 pool ({evaluators}, {in_flight} in flight): per job")
    );
    println!(
        "{:<48} {rm:>12.2} {rp:>12.2}",
        "iceoryx2 pool: one-job round trip"
    );
    // docs/figures.md: a kick evaluation takes 0.39 s on one evaluator (2.57 evaluations/s).
    println!(
        "zenoh per-job dispatch as a share of a 0.39 s kick evaluation: {:.3} %",
        zm * 1e-6 / 0.39 * 100.0
    );
}

/// This process's CPU time (user + system) [s].
fn process_cpu_s() -> f64 {
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(usage.ru_utime) + t(usage.ru_stime)
}

/// Jobs per second and the coordinator's CPU per job over `reps` batches
/// (medians), after a warm-up batch.
fn sustained(p: &mut dyn Backend, batch: &[Vec<f64>], reps: usize) -> (f64, f64) {
    p.evaluate_batch(batch).unwrap(); // warm-up
    let mut rates = Vec::new();
    let mut cpus = Vec::new();
    for _ in 0..reps {
        let (t, c) = (Instant::now(), process_cpu_s());
        p.evaluate_batch(batch).unwrap();
        rates.push(batch.len() as f64 / t.elapsed().as_secs_f64());
        cpus.push((process_cpu_s() - c) / batch.len() as f64);
    }
    rates.sort_by(f64::total_cmp);
    cpus.sort_by(f64::total_cmp);
    (percentile(&rates, 0.5), percentile(&cpus, 0.5))
}

fn scaling(args: &[String]) {
    let sleep_us: u64 = arg(args, "--sleep-us", 20_000);
    let per_evaluator: usize = arg(args, "--jobs-per-evaluator", 20);
    let in_flight: usize = arg(args, "--in-flight", 2);
    let reps: usize = arg(args, "--reps", 3);
    let counts: Vec<usize> = arg(args, "--evaluators", String::from("8,32,128"))
        .split(',')
        .map(|c| {
            c.parse().unwrap_or_else(|_| {
                eprintln!("bench_pool: --evaluators: {c:?} is not a count");
                std::process::exit(2);
            })
        })
        .collect();
    let task = TaskSpec::Null(NullTask {
        genes: 41,
        spin_us: 0,
        sleep_us,
    });
    let s = sleep_us as f64 * 1e-6;
    println!(
        "scaling: null task sleeping {sleep_us} us, {per_evaluator} jobs per evaluator per batch, {in_flight} in flight, median of {reps} batches"
    );
    println!(
        "{:<34} {:>10} {:>12} {:>10} {:>16}",
        "", "jobs/s", "E/S jobs/s", "share", "coord. CPU/job"
    );
    let line = |name: String, e: usize, (rate, cpu): (f64, f64)| {
        let ideal = e as f64 / s;
        println!(
            "{name:<34} {rate:>10.0} {ideal:>12.0} {:>9.1}% {:>13.1} us",
            100.0 * rate / ideal,
            cpu * 1e6
        );
    };
    for &e in &counts {
        let batch = genomes(e * per_evaluator, 41);
        let mut p = pool(&task, e, in_flight);
        line(
            format!("iceoryx2 pool, {e} evaluators"),
            e,
            sustained(&mut p, &batch, reps),
        );
        drop(p);

        let (mut z, mut children) = zenoh_pool(&task, e, in_flight);
        line(
            format!("zenoh on loopback, {e} evaluators"),
            e,
            sustained(&mut z, &batch, reps),
        );
        drop(z); // the run's end: the evaluators leave
        for c in &mut children {
            let _ = c.wait();
        }
    }
}

fn throughput(args: &[String]) {
    let task = match args.iter().position(|a| a == "--task-file") {
        Some(i) => {
            let path = std::path::PathBuf::from(args.get(i + 1).cloned().unwrap_or_default());
            match hoap_protocol::wire::read_task_file(&path, hoap_tasks::TaskSpec::decode) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("bench_pool: {e}");
                    std::process::exit(2);
                }
            }
        }
        None => match arg(args, "--task", String::from("null")).as_str() {
            "kick" => TaskSpec::Kick(KickTask::builtin()),
            "sit" => TaskSpec::Sit(SitTask::builtin()),
            "null" => TaskSpec::Null(NullTask {
                genes: 8,
                spin_us: arg(args, "--spin-us", 500_000),
                sleep_us: 0,
            }),
            other => {
                eprintln!("bench_pool: unknown --task {other} (kick, sit, null)");
                std::process::exit(2);
            }
        },
    };
    let per_evaluator: usize = arg(args, "--jobs-per-evaluator", 6);
    let max_evaluators: usize = arg(args, "--max-evaluators", 2);
    let in_flight: usize = arg(args, "--in-flight", 2);
    let genes = task.gene_count();
    println!(
        "throughput: task {} ({genes} genes), {per_evaluator} jobs per evaluator",
        task.name()
    );

    // The genomes: the task's seed genome (its base motion) when it has one,
    // so that every evaluation simulates the full motion; else spread genes.
    let make = |n: usize| match task.seed_genome() {
        Some(seed) => vec![seed; n],
        None => genomes(n, genes),
    };
    // One evaluation, in process, for the reference time.
    let sample = make(1);
    let t = Instant::now();
    let first = task.evaluate(&sample[0]);
    let eval_s = t.elapsed().as_secs_f64();
    println!("one evaluation in process: {eval_s:.4} s");
    println!(
        "reference evaluation: {:?}, {} simulation steps",
        first.status, first.sim_steps
    );

    let mut pool_rate = Vec::new();
    let mut thread_rate = Vec::new();
    let mut overheads = Vec::new();
    println!(
        "{:<12} {:>14} {:>14} {:>14} {:>14} {:>14}",
        "evaluators",
        "pool [eval/s]",
        "pool eff.",
        "threads [e/s]",
        "threads eff.",
        "pool overhead"
    );
    for e in 1..=max_evaluators {
        let batch = make(per_evaluator * e);
        let mut p = pool(&task, e, in_flight);
        p.evaluate_batch(&batch[..e]).unwrap(); // warm-up
        let t = Instant::now();
        let results = p.evaluate_batch(&batch).unwrap();
        let wall = t.elapsed().as_secs_f64();
        let pr = batch.len() as f64 / wall;
        drop(p);
        // Evaluator time not spent evaluating, over the time spent evaluating
        // (each evaluation's own CPU time, cpu_s; a task that measures none,
        // such as null, spends its reference time on each).
        let measured: f64 = results.iter().map(|r| r.cpu_s).sum();
        let busy = if measured > 0.0 {
            measured
        } else {
            eval_s * batch.len() as f64
        };
        overheads.push((e as f64 * wall - busy) / busy);
        let mut threads = threads_backend(&task, e);
        threads.evaluate_batch(&batch[..e]).unwrap();
        let t = Instant::now();
        threads.evaluate_batch(&batch).unwrap();
        let tr = batch.len() as f64 / t.elapsed().as_secs_f64();
        pool_rate.push(pr);
        thread_rate.push(tr);
        let pe = pr / (e as f64 * pool_rate[0]);
        let te = tr / (e as f64 * thread_rate[0]);
        println!(
            "{e:<12} {pr:>14.3} {:>13.1}% {tr:>14.3} {:>13.1}% {:>13.3}%",
            pe * 100.0,
            te * 100.0,
            overheads[e - 1] * 100.0
        );
    }
    let e = max_evaluators as f64;
    let eff = pool_rate[max_evaluators - 1] / (e * pool_rate[0]);
    println!(
        "pool dispatch overhead with 1 evaluator: {:.3}% of the evaluation time (target < 0.5%)",
        overheads[0] * 100.0
    );
    println!(
        "target: parallel efficiency with {max_evaluators} evaluators >= 95%: {} ({:.1}%)",
        if eff >= 0.95 { "met" } else { "NOT met" },
        eff * 100.0
    );
}

fn main() {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("dispatch") => dispatch(&args[1..]),
        Some("dispatch-zenoh") => dispatch_zenoh(&args[1..]),
        Some("throughput") => throughput(&args[1..]),
        Some("scaling") => scaling(&args[1..]),
        _ => {
            eprintln!(
                "usage: bench_pool dispatch|dispatch-zenoh|throughput|scaling [options] (see the source's header)"
            );
            std::process::exit(2);
        }
    }
}
