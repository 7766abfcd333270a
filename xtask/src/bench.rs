//! `cargo xtask bench`: the env-step, beamforming, sum-tree and SAC-update benchmarks in one
//! process, as a table of medians with the ratio to the previous saved result.
//!
//! Each benchmark runs a warm-up, then `samples` timed batches of iterations sized to about
//! 50 ms each; the median over batches of the time per iteration is reported. The criterion
//! suites (`cargo xtask bench --criterion`) measure the same code with confidence intervals.

use crate::{Failure, TaskResult};
use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_env::{ArisEnv, EnvConfig};
use aris_rl::{
    ArisTask, Backend, Batch, ContinuousEnv, PerConfig, Population, Replay, Sac, SacConfig, Transition, UpdateMetrics,
};
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Median seconds per call of `f`.
fn measure(samples: usize, mut f: impl FnMut()) -> f64 {
    // Warm-up, and the batch size that takes about 50 ms.
    let t = Instant::now();
    let mut n = 0u64;
    while t.elapsed() < Duration::from_millis(300) {
        f();
        n += 1;
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    let batch = ((0.05 / per).ceil() as u64).max(1);
    let mut times: Vec<f64> = (0..samples)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn filled_sac(cfg: SacConfig) -> (Sac, ArisTask) {
    let mut agent = Sac::new(11, 7, cfg, Backend::default_cpu()).expect("valid config");
    let mut env = ArisTask::new(ArisEnv::new(EnvConfig::default()).expect("paper config"));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut obs, mut next) = (vec![0.0f32; 11], vec![0.0f32; 11]);
    env.reset(Some(1), &mut obs);
    for _ in 0..5_000 {
        let a: Vec<f32> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
        let s = env.step(&a, &mut next).expect("valid action");
        agent.observe(Transition::new(&obs, &a, &s, &next)).expect("lengths");
        std::mem::swap(&mut obs, &mut next);
        if s.truncated {
            env.reset(None, &mut obs);
        }
    }
    (agent, env)
}

/// One training step of a SAC-PER population of `members` seeds on the environment `env`, its
/// buffers first filled with 5000 random transitions each: every call acts for all members,
/// steps each member's environment, stores each transition and runs the batched update.
fn population_step(cfg: SacConfig, env: &EnvConfig, members: usize) -> impl FnMut() {
    let seeds: Vec<u64> = (1..=members as u64).collect();
    let mut tasks: Vec<ArisTask> = (0..members)
        .map(|_| ArisTask::new(ArisEnv::new(env.clone()).expect("recipe config")))
        .collect();
    let (o, a) = (tasks[0].observation_dim(), tasks[0].action_dim());
    let mut agent = Sac::population(o, a, cfg, &seeds, Backend::default_cpu()).expect("valid config");
    let (mut obs, mut next, mut act) = (
        vec![0.0f32; members * o],
        vec![0.0f32; members * o],
        vec![0.0f32; members * a],
    );
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (i, t) in tasks.iter_mut().enumerate() {
        t.reset(Some(seeds[i]), &mut obs[i * o..(i + 1) * o]);
    }
    let mut step = move |random: bool| {
        if random {
            act.iter_mut().for_each(|x| *x = rng.random_range(-1.0..1.0));
        } else {
            agent.act_all(&obs, false, &mut act).expect("lengths");
        }
        for (i, t) in tasks.iter_mut().enumerate() {
            let (ob, nx, ac) = (
                &obs[i * o..(i + 1) * o],
                &mut next[i * o..(i + 1) * o],
                &act[i * a..(i + 1) * a],
            );
            let s = t.step(ac, nx).expect("valid action");
            agent
                .observe_member(i, Transition::new(ob, ac, &s, nx))
                .expect("lengths");
            if s.truncated {
                t.reset(None, nx);
            }
        }
        if !random {
            let mut m = [UpdateMetrics::default(); 16];
            black_box(agent.update_all(&mut m[..members]).expect("finite losses"));
        }
        std::mem::swap(&mut obs, &mut next);
    };
    for _ in 0..5_000 {
        step(true);
    }
    move || step(false)
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// 9 samples per benchmark instead of 30 (with --criterion: 1 s warm-up, 2 s measurement)
    #[arg(long)]
    quick: bool,
    /// also write the medians to FILE
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// run the criterion suites of every crate instead, and tabulate their medians
    #[arg(long)]
    criterion: bool,
}

pub fn bench_task(args: BenchArgs) -> TaskResult {
    if args.criterion {
        return criterion_bench(args.quick);
    }
    let samples = if args.quick { 9 } else { 30 };
    aris_rl::set_flush_denormal(true);
    let mut rows: Vec<(&str, f64)> = Vec::new();
    let mut run = |name: &'static str, f: &mut dyn FnMut()| {
        eprintln!("  {name} ...");
        rows.push((name, measure(samples, f)));
    };
    eprintln!("benchmarks ({samples} samples each; subnormals flushed to zero, as in training):");

    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // The env step of the paper's MDP and with each lever of the MDP (docs/rl.md): the
    // difference to env/step/paper is the lever's added cost per step.
    let paper = EnvConfig::default();
    let with = |f: &dyn Fn(&mut aris_env::MdpConfig)| {
        let mut c = EnvConfig::default();
        f(&mut c.mdp);
        c
    };
    let hybrid = with(&|m| m.phases = aris_env::PhaseDesign::Optimized);
    let at_n200 = |mut c: EnvConfig| {
        c.scenario.n_elements = 200;
        c
    };
    // fig7a's largest point: M = 16 antennas (K = 8 users).
    let at_m16 = |mut c: EnvConfig| {
        c.scenario.m_antennas = 16;
        c
    };
    let search = |search: aris_env::PhaseSearch, mut c: EnvConfig| {
        c.mdp.phase_search = search;
        c
    };
    let issue_21 = |c| search(aris_env::PhaseSearch::issue_21(), c);
    let variants: [(&'static str, EnvConfig); 12] = [
        ("env/step/paper", paper.clone()),
        ("env/step/paper/N200", at_n200(paper.clone())),
        ("env/step/paper/N200/M16", at_m16(at_n200(paper))),
        (
            "env/step/safe-layer",
            with(&|m| m.action_layer = aris_env::ActionLayer::Safe),
        ),
        (
            "env/step/energy-margin",
            with(&|m| m.energy_observation = aris_env::EnergyObservation::Margin),
        ),
        ("env/step/shaping", with(&|m| m.shaping_slots = 10.0)),
        ("env/step/hybrid-phase-search", hybrid.clone()),
        ("env/step/hybrid-phase-search/N200", at_n200(hybrid.clone())),
        ("env/step/hybrid-phase-search/N200/M16", at_m16(at_n200(hybrid.clone()))),
        // Issue 21's search, every candidate from scratch (`mdp.phase_search = "issue-21"`).
        ("env/step/hybrid-phase-search/issue-21", issue_21(hybrid.clone())),
        (
            "env/step/hybrid-phase-search/issue-21/N200",
            issue_21(at_n200(hybrid.clone())),
        ),
        // The search before issue 21 (16 levels × 2 sweeps from π), beside today's.
        (
            "env/step/hybrid-phase-search/grid16x2",
            search(aris_env::PhaseSearch::grid(16, 2), hybrid),
        ),
    ];
    // Counted, not timed: the phase search's slot evaluations (one zero forcing and
    // water-filling each) per step.
    let mut counts: Vec<(String, f64)> = Vec::new();
    let actions: Vec<f64> = (0..64 * 7).map(|_| rng.random_range(-1.0..1.0)).collect();
    for (name, cfg) in variants {
        let mut env = ArisEnv::new(cfg).expect("valid config");
        env.reset(Some(1));
        let d = env.action_dim();
        // 64 actions of d entries: those of the N = 40 rows, and for the N = 200 paper row's
        // 23 entries the same numbers taken cyclically.
        let acts: Vec<f64> = (0..64 * d)
            .map(|i| actions[((i / d) * 7 + i % d) % actions.len()])
            .collect();
        let mut k = 0;
        let before = env.phase_evaluations();
        run(name, &mut || {
            let a = &acts[(k % 64) * d..(k % 64 + 1) * d];
            k += 1;
            let s = env.step(a).expect("valid action");
            if s.truncated {
                env.reset(None);
            }
        });
        if let Some(variant) = name.strip_prefix("env/step/hybrid-phase-search") {
            let per_step = (env.phase_evaluations() - before) as f64 / k.max(1) as f64;
            counts.push((format!("env/phase_search/evaluations{variant}"), per_step));
        }
    }

    let v = DMatrix::from_fn(8, 8, |_, _| {
        C::new(
            aris_channel::sample_standard_normal(&mut rng),
            aris_channel::sample_standard_normal(&mut rng),
        ) * 1e-5
    });
    let mut ws = ZfWorkspace::new(ZfOptions::default());
    run("beamforming/zf_wf/K8_M8", &mut || {
        black_box(ws.solve(&v, &[true; 8], 1e-12, 20.0).expect("solvable").sum_rate);
    });

    let mut replay = Replay::prioritized(500_000, 11, 7, PerConfig::default());
    let (o, a) = ([0.1f32; 11], [0.2f32; 7]);
    for i in 0..500_000 {
        replay.push(&o, &a, i as f32, &o, false);
    }
    let mut batch = Batch::default();
    let td: Vec<f32> = (0..256).map(|i| (i as f32 * 0.1).sin().abs()).collect();
    let mut prng = ChaCha8Rng::seed_from_u64(2);
    run("per/sample_and_update/256_of_500k", &mut || {
        replay.sample(256, &mut prng, &mut batch);
        let idx = std::mem::take(&mut batch.indices);
        replay.update_priorities(&idx, &td);
        batch.indices = idx;
    });

    // The FLOP floor's yardstick: one core's f32 matrix-product rate through the networks'
    // own kernels (burn-flex's gemm), measured in this run.
    let mut probe = aris_rl::kernels::matmul_probe(Backend::default_cpu(), 256);
    run("floor/matmul/256x256x256", &mut || {
        black_box(probe());
    });
    // The arithmetic of each training row: S members' updates of (obs, act, hidden, batch).
    let mut floors: Vec<(&'static str, f64)> = Vec::new();
    let update_flop = |o: usize, a: usize, h: usize, b: usize, members: usize| {
        2.0 * (aris_rl::kernels::sac_update_macs_per_row(o, a, h) * b * members) as f64
    };
    floors.push(("rl/sac_per_update/256x256_b256", update_flop(11, 7, 256, 256, 1)));
    floors.push(("rl/train_loop_step/256x256_b256", update_flop(11, 7, 256, 256, 1)));
    let cfg = SacConfig {
        learning_starts: 0,
        buffer_size: 50_000,
        ..SacConfig::default()
    };
    let (mut agent, mut task) = filled_sac(cfg);
    run("rl/sac_per_update/256x256_b256", &mut || {
        black_box(agent.train_step().expect("finite losses")[0].critic_loss);
    });
    let (mut obs, mut next, mut act) = (vec![0.0f32; 11], vec![0.0f32; 11], vec![0.0f32; 7]);
    task.reset(Some(2), &mut obs);
    run("rl/train_loop_step/256x256_b256", &mut || {
        agent.act(&obs, false, &mut act).expect("lengths");
        let s = task.step(&act, &mut next).expect("valid action");
        agent.observe(Transition::new(&obs, &act, &s, &next)).expect("lengths");
        black_box(agent.update().expect("finite losses"));
        std::mem::swap(&mut obs, &mut next);
        if s.truncated {
            task.reset(None, &mut obs);
        }
    });

    // The whole training step of a population of S seeds (S env steps of the recipe, S PER
    // samples, one batched update), at the quick budget's networks and the paper's: seed-steps
    // per second are S / median.
    let recipe = aris_experiment::RunConfig::recipe(aris_experiment::Budget::Quick);
    // The rows without a suffix train on the default update path (fused); `/autodiff` is burn's
    // backward pass, the path of every run before it, measured in the same run.
    use aris_rl::UpdatePath::{Autodiff, Fused};
    for (name, hidden, batch, members, update) in [
        ("rl/population_step/64x64_b64/S1", 64, 64, 1, Fused),
        ("rl/population_step/64x64_b64/S5", 64, 64, 5, Fused),
        ("rl/population_step/64x64_b64/S16", 64, 64, 16, Fused),
        ("rl/population_step/64x64_b64/S1/autodiff", 64, 64, 1, Autodiff),
        ("rl/population_step/64x64_b64/S16/autodiff", 64, 64, 16, Autodiff),
        ("rl/population_step/256x256_b256/S1", 256, 256, 1, Fused),
        ("rl/population_step/256x256_b256/S5", 256, 256, 5, Fused),
        ("rl/population_step/256x256_b256/S1/autodiff", 256, 256, 1, Autodiff),
    ] {
        let cfg = SacConfig {
            hidden: vec![hidden, hidden],
            batch_size: batch,
            learning_starts: 0,
            buffer_size: 50_000,
            update,
            ..recipe.sac_config()
        };
        let probe_env = ArisTask::new(ArisEnv::new(recipe.env.clone()).expect("recipe config"));
        let (o, a) = (probe_env.observation_dim(), probe_env.action_dim());
        floors.push((name, update_flop(o, a, hidden, batch, members)));
        let mut step = population_step(cfg, &recipe.env, members);
        run(name, &mut || step());
    }
    let matmul_s = rows
        .iter()
        .find(|(n, _)| *n == "floor/matmul/256x256x256")
        .map(|(_, s)| *s)
        .expect("measured above");
    let gflops = 2.0 * 256f64.powi(3) / matmul_s / 1e9;

    let saved = crate::root().join("target").join("xtask-bench.json");
    let previous: Option<serde_json::Value> = std::fs::read_to_string(&saved)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let path = aris_rl::kernel_path();
    let cpu = aris_rl::kernels::cpu_model();
    println!("\nkernel path {path} ({cpu})");
    if let Some(before) = previous
        .as_ref()
        .and_then(|p| p.get("kernel_path")?.as_str())
        .filter(|b| *b != path)
    {
        println!("the previous run took kernel path {before}: its ratios compare two paths");
    }
    println!("one core's f32 matrix products: {gflops:.1} GFLOP/s (256x256x256, this run)");
    println!(
        "{:<40} {:>12} {:>22} {:>16}",
        "benchmark", "median", "ratio to previous run", "÷ FLOP floor"
    );
    let mut out = serde_json::Map::new();
    let mut floor_ratios = serde_json::Map::new();
    for (name, secs) in &rows {
        let prev = previous.as_ref().and_then(|p| p.get("medians_s")?.get(*name)?.as_f64());
        let ratio = prev.map_or("-".to_string(), |p| format!("{:.2}x", secs / p));
        let floor = floors
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, flop)| flop / (gflops * 1e9));
        let over = floor.map_or("-".to_string(), |f| format!("{:.2}x", secs / f));
        println!("{name:<40} {:>12} {ratio:>22} {over:>16}", crate::human(secs * 1e9));
        out.insert(name.to_string(), serde_json::json!(secs));
        if let Some(f) = floor {
            floor_ratios.insert(name.to_string(), serde_json::json!(secs / f));
        }
    }
    let mut count_map = serde_json::Map::new();
    for (name, per_step) in &counts {
        println!("{name:<40} {per_step:>12.1} per step");
        count_map.insert(name.clone(), serde_json::json!(per_step));
    }
    // The phase search's price: each hybrid step against the plain step at its N, measured in
    // this run (issue 33's targets: ≤ 5× at N = 40, ≤ 8× at N = 200).
    let median = |name: &str| rows.iter().find(|(n, _)| *n == name).map(|(_, s)| *s);
    let mut step_ratios = serde_json::Map::new();
    for (hybrid, plain) in [
        ("env/step/hybrid-phase-search", "env/step/paper"),
        ("env/step/hybrid-phase-search/N200", "env/step/paper/N200"),
        ("env/step/hybrid-phase-search/N200/M16", "env/step/paper/N200/M16"),
        ("env/step/hybrid-phase-search/issue-21", "env/step/paper"),
        ("env/step/hybrid-phase-search/issue-21/N200", "env/step/paper/N200"),
        ("env/step/hybrid-phase-search/grid16x2", "env/step/paper"),
    ] {
        if let (Some(h), Some(p)) = (median(hybrid), median(plain)) {
            println!("{:<40} {:>12}", format!("{hybrid} ÷ {plain}"), format!("{:.1}x", h / p));
            step_ratios.insert(hybrid.to_string(), serde_json::json!(h / p));
        }
    }
    let doc = serde_json::json!({
        "samples": samples,
        "step_ratios": step_ratios,
        "flush_denormals": true,
        "kernel_path": path,
        "cpu": cpu,
        "matmul_gflops": gflops,
        "medians_s": out,
        "floor_ratios": floor_ratios,
        "counts": count_map,
    });
    let text = serde_json::to_string_pretty(&doc).expect("plain data");
    if let Some(dir) = saved.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    if let Err(e) = aris_experiment::write_atomic(&saved, text.as_bytes()) {
        eprintln!("warning: could not save the results for the next comparison: {e}");
    }
    if let Some(f) = args.json {
        aris_experiment::write_atomic(&f, text.as_bytes()).map_err(Failure::runtime)?;
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

/// The criterion suites of every crate, then a table of their medians read back from
/// criterion's `estimates.json` files.
fn criterion_bench(quick: bool) -> TaskResult {
    let mut cmd = vec![
        "bench",
        "-p",
        "aris-channel",
        "-p",
        "aris-beamforming",
        "-p",
        "aris-env",
        "-p",
        "aris-rl",
        // Only the criterion targets (`--benches` would include the libs, whose libtest harness
        // rejects criterion's options).
        "--bench",
        "*",
        "--",
    ];
    if quick {
        cmd.extend(["--warm-up-time", "1", "--measurement-time", "2"]);
    }
    let started = std::time::SystemTime::now();
    if !crate::cargo(&cmd) {
        return Err(Failure::runtime("cargo bench failed (its output is above)"));
    }
    let dir = crate::root().join("target").join("criterion");
    let mut rows = Vec::new();
    collect_medians(&dir, started, &mut rows);
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    println!("\n{:<45} {:>12}", "benchmark", "median");
    for (name, ns) in rows {
        println!("{name:<45} {:>12}", crate::human(ns));
    }
    Ok(())
}

/// Medians of the benchmarks that ran since `since` (criterion keeps results of older runs).
fn collect_medians(dir: &Path, since: std::time::SystemTime, rows: &mut Vec<(String, f64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if !p.is_dir() {
            continue;
        }
        let est = p.join("new").join("estimates.json");
        let fresh = std::fs::metadata(&est)
            .and_then(|m| m.modified())
            .is_ok_and(|t| t >= since);
        if !fresh && est.exists() {
            continue;
        }
        if let (Ok(estimates), Ok(benchmark)) = (
            std::fs::read_to_string(&est),
            std::fs::read_to_string(p.join("new").join("benchmark.json")),
        ) {
            if let Some(row) = criterion_median(&estimates, &benchmark) {
                rows.push(row);
            }
        } else if p.file_name().is_some_and(|n| n != "report") {
            collect_medians(&p, since, rows);
        }
    }
}

/// A benchmark's full id and median (ns) from criterion's `benchmark.json` and
/// `estimates.json`.
fn criterion_median(estimates: &str, benchmark: &str) -> Option<(String, f64)> {
    let estimates: serde_json::Value = serde_json::from_str(estimates).ok()?;
    let benchmark: serde_json::Value = serde_json::from_str(benchmark).ok()?;
    let ns = estimates.get("median")?.get("point_estimate")?.as_f64()?;
    let id = benchmark.get("full_id")?.as_str()?;
    Some((id.to_string(), ns))
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_criterion_estimates() {
        let est = r#"{"mean":{"point_estimate":10.0},"median":{"confidence_interval":{"lower_bound":1.0},"point_estimate":12345.5,"standard_error":3.0}}"#;
        assert_eq!(
            super::criterion_median(est, r#"{"group_id":"g","full_id":"slot/x/N40"}"#),
            Some(("slot/x/N40".to_string(), 12345.5))
        );
        assert_eq!(super::criterion_median(est, "{}"), None);
    }
}
