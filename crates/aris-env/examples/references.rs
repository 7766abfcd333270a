//! The non-learning references on a scenario: hover, hover + phase-optimized, go-to-best and
//! the CEM planner, each evaluated on the same fading seeds, with wall times.
//!
//! ```text
//! cargo run --release -p aris-env --example references [-- SCHEME]
//! ```
use aris_env::references::{CemOptions, GoToBest, GoToBestOptions, Hover, OpenLoop, evaluate, plan_cem};
use aris_env::{ArisEnv, EnvConfig, EnvPhase, PhaseMode, PhaseSearch, Scheme};
use std::time::Instant;

fn main() {
    let scheme: Scheme = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap_or_else(|e| panic!("{e}")))
        .unwrap_or_default();
    let mut config = EnvConfig::default();
    config.scheme.name = scheme;
    let mut env = ArisEnv::with_phase(config, EnvPhase::Evaluate).expect("valid config");
    let seeds: Vec<u64> = (1..=10).collect();
    println!(
        "scheme {scheme}, users {:?}",
        env.users()
            .iter()
            .map(|u| (u.x.round(), u.y.round()))
            .collect::<Vec<_>>()
    );
    println!(
        "{:<34} {:>14} {:>8} {:>10} {:>8}",
        "reference", "sum-rate", "std", "energy J", "time s"
    );
    let row = |name: &str, e: aris_env::references::Evaluation, t: f64| {
        println!(
            "{name:<34} {:>14.1} {:>8.1} {:>10.0} {:>8.2}",
            e.mean_sum_rate, e.std_sum_rate, e.mean_energy_j, t
        );
    };

    let t = Instant::now();
    row(
        "hover (phases a = 0)",
        evaluate(&mut env, &mut Hover, &seeds).unwrap(),
        t.elapsed().as_secs_f64(),
    );
    env.set_phase_mode(PhaseMode::Optimized(PhaseSearch::default()));
    let t = Instant::now();
    row(
        "hover + phase-optimized",
        evaluate(&mut env, &mut Hover, &seeds).unwrap(),
        t.elapsed().as_secs_f64(),
    );

    let t = Instant::now();
    let mut g = GoToBest::search(&mut env, GoToBestOptions::default()).unwrap();
    let search_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let e = evaluate(&mut env, &mut g, &seeds).unwrap();
    row(
        &format!(
            "go-to-best -> {:?}",
            g.targets()
                .iter()
                .map(|p| (p.x.round(), p.y.round()))
                .collect::<Vec<_>>()
        ),
        e,
        search_s + t.elapsed().as_secs_f64(),
    );

    let t = Instant::now();
    let plan = plan_cem(&env, &CemOptions::default()).unwrap();
    let plan_s = t.elapsed().as_secs_f64();
    let mut open = OpenLoop::new("planned", plan.actions.clone());
    let t = Instant::now();
    let e = evaluate(&mut env, &mut open, &seeds).unwrap();
    row(
        &format!("planned (CEM, {} episodes)", plan.evaluations),
        e,
        plan_s + t.elapsed().as_secs_f64(),
    );
}
