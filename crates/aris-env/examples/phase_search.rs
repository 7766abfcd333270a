//! How much rate the per-slot phase search leaves unused: searches of the paper scenario's
//! slot at go-to-best's hover points, each against a much finer one on the same fading draws.
//!
//!     cargo run --release -p aris-env --example phase_search -- [DRAWS] [SEED]
//!
//! For each hover point and search: the mean slot sum-rate over DRAWS fading draws from SEED
//! (30 from 11 by default; issue 21 tuned on seed 11 and checked on 12), its ratio to the
//! finest search's, the slot evaluations per search (and their ratio to the first row's) and
//! the time per search.

use aris_dynamics::Vec2;
use aris_env::{ArisEnv, EnvConfig, PhaseSearch};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let draws: usize = args.get(1).map_or(30, |n| n.parse().expect("DRAWS is a number"));
    let seed: u64 = args.get(2).map_or(11, |n| n.parse().expect("SEED is a number"));
    let mut env = ArisEnv::new(EnvConfig::default()).expect("the paper scenario is valid");
    let g = PhaseSearch::grid;
    let refined = |levels, sweeps, refine| PhaseSearch {
        refine,
        ..g(levels, sweeps)
    };
    // Refined, warm-started from the last slot's phases, and with `starts` random starts.
    let warm = |levels, sweeps, refine, starts| PhaseSearch {
        warm: true,
        starts,
        ..refined(levels, sweeps, refine)
    };
    let searches: Vec<(&str, PhaseSearch)> = vec![
        ("grid 16x2 (the former default)", g(16, 2)),
        ("grid 16x3", g(16, 3)),
        ("grid 32x2", g(32, 2)),
        ("grid 64x6", g(64, 6)),
        ("16x2 + refine 4", refined(16, 2, 4)),
        ("8x2 + refine 6", refined(8, 2, 6)),
        ("16x2, + 1 random start", PhaseSearch { starts: 1, ..g(16, 2) }),
        ("16x2, + warm start", PhaseSearch { warm: true, ..g(16, 2) }),
        ("8x1 r4, + warm + 1 random", warm(8, 1, 4, 1)),
        ("8x2 r3, + warm + 1 random", warm(8, 2, 3, 1)),
        ("6x2 r4, + warm + 1 random", warm(6, 2, 4, 1)),
        ("4x2 r5, + warm + 2 random", warm(4, 2, 5, 2)),
        ("default: 6x1 r5, + warm + 2 random", PhaseSearch::default()),
        ("fine: 64x6, + 7 random", PhaseSearch::fine()),
    ];
    for point in [Vec2::new(90.0, 80.0), Vec2::new(60.0, 60.0)] {
        println!("hover point ({}, {}), {draws} draws from seed {seed}", point.x, point.y);
        let mut rows = Vec::new();
        for (name, search) in &searches {
            let (t, e0) = (Instant::now(), env.phase_evaluations());
            let rate = env
                .hover_sum_rate(&[point], draws, *search, seed)
                .expect("the slot evaluates");
            let evals = (env.phase_evaluations() - e0) as f64 / draws as f64;
            rows.push((name, rate, evals, t.elapsed().as_secs_f64() / draws as f64 * 1e6));
        }
        let finest = rows.last().map_or(1.0, |r| r.1);
        let base = rows.first().map_or(1.0, |r| r.2);
        for (name, rate, evals, us) in rows {
            println!(
                "  {name:<36} {rate:8.3} bit/s/Hz {:7.4}x  {evals:7.1} evaluations ({:5.2}x) {us:8.1} us",
                rate / finest,
                evals / base
            );
        }
    }
}
