//! How much rate the per-slot phase search leaves unused, and what it costs: searches of the
//! paper scenario's slot at hover points (go-to-best's two and (20, 20), where every flight
//! starts), each against a much finer one on the same fading draws.
//!
//!     cargo run --release -p aris-env --example phase_search -- [DRAWS] [SEED] [N]
//!
//! For each hover point and search: the mean slot sum-rate over DRAWS fading draws from SEED
//! (30 from 11 by default; issue 21 tuned on seed 11, seed 12 is held out) with N RIS
//! elements (40), its ratio to the finest search's, the candidate evaluations per search and
//! the time per search, with every candidate evaluated from scratch (`full`) and by the
//! rank-2 Gram update (`structured`); the two must agree to rounding.

use aris_dynamics::Vec2;
use aris_env::{ArisEnv, EnvConfig, PhaseEvaluation, PhaseSearch, SearchOrder};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let draws: usize = args.get(1).map_or(30, |n| n.parse().expect("DRAWS is a number"));
    let seed: u64 = args.get(2).map_or(11, |n| n.parse().expect("SEED is a number"));
    let n: usize = args.get(3).map_or(40, |n| n.parse().expect("N is a number"));
    let mut config = EnvConfig::default();
    config.scenario.n_elements = n;
    let mut env = ArisEnv::new(config).expect("the scenario is valid");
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
    // Each coordinate given its grid and refinement in one visit (one structured setup).
    let per = |levels, sweeps, refine, starts| PhaseSearch {
        order: SearchOrder::PerCoordinate,
        ..warm(levels, sweeps, refine, starts)
    };
    // Every start given the grid, only the `m` best of them refined.
    let best = |levels, sweeps, refine, starts, m| PhaseSearch {
        order: SearchOrder::RefineBest(m),
        ..warm(levels, sweeps, refine, starts)
    };
    // Every start given one grid sweep, only the `m` best of them the rest.
    let screen = |levels, sweeps, refine, starts, m| PhaseSearch {
        order: SearchOrder::ScreenBest(m),
        ..warm(levels, sweeps, refine, starts)
    };
    let searches: Vec<(String, PhaseSearch)> = vec![
        ("grid 16x2 (issue 20's default)".into(), g(16, 2)),
        ("6x1 r5, + warm + 2 random (issue 21)".into(), PhaseSearch::issue_21()),
        ("6x1 r5, + warm + 4 random".into(), warm(6, 1, 5, 4)),
        ("per-coord 6x2 r4, + warm + 4 random".into(), per(6, 2, 4, 4)),
        ("6x1, + warm + 8 random, r5 best 2".into(), best(6, 1, 5, 8, 2)),
        ("6x2, + warm + 8 random, r5 best 2".into(), best(6, 2, 5, 8, 2)),
        ("6x2, + warm + 8 random, screen best 3".into(), screen(6, 2, 5, 8, 3)),
        ("6x3 r5, + warm, no random".into(), warm(6, 3, 5, 0)),
        ("6x3, + warm + 2 random, screen best 2".into(), screen(6, 3, 5, 2, 2)),
        ("6x3, + warm + 4 random, screen best 2".into(), screen(6, 3, 5, 4, 2)),
        ("4x3, + warm + 8 random, screen best 3".into(), screen(4, 3, 5, 8, 3)),
        ("6x3, + warm + 8 random, screen best 4".into(), screen(6, 3, 5, 8, 4)),
        ("default (structured)".into(), PhaseSearch::default()),
        ("fine: 64x6, + 7 random".into(), PhaseSearch::fine()),
    ];
    println!("N = {n}, {draws} draws from seed {seed}");
    for point in [Vec2::new(90.0, 80.0), Vec2::new(60.0, 60.0), Vec2::new(20.0, 20.0)] {
        println!("hover point ({}, {})", point.x, point.y);
        let mut rows = Vec::new();
        for (name, search) in &searches {
            let mut run = |evaluation| {
                let search = PhaseSearch { evaluation, ..*search };
                let (t, e0) = (Instant::now(), env.phase_evaluations());
                let rate = env
                    .hover_sum_rate(&[point], draws, search, seed)
                    .expect("the slot evaluates");
                let evals = (env.phase_evaluations() - e0) as f64 / draws as f64;
                (rate, evals, t.elapsed().as_secs_f64() / draws as f64 * 1e6)
            };
            // ARIS_PHASE_SEARCH_ONLY=structured skips the full evaluation (for a profile).
            let full = if std::env::var("ARIS_PHASE_SEARCH_ONLY").as_deref() == Ok("structured") {
                (f64::NAN, f64::NAN, f64::NAN)
            } else {
                run(PhaseEvaluation::Full)
            };
            let structured = run(PhaseEvaluation::Structured);
            rows.push((name, full, structured));
        }
        let finest = rows.last().map_or(1.0, |r| r.2.0);
        println!(
            "  {:<40} {:>9} {:>8} {:>7} {:>10} {:>10} {:>6}",
            "search", "bit/s/Hz", "÷ fine", "evals", "full µs", "struct µs", "×"
        );
        for (name, full, st) in rows {
            let agree = if full.0.is_nan() || (full.0 - st.0).abs() <= 1e-9 * full.0 {
                ""
            } else {
                "  (full and structured differ)"
            };
            println!(
                "  {name:<40} {:9.3} {:8.4} {:7.1} {:10.1} {:10.1} {:6.1}{agree}",
                st.0,
                st.0 / finest,
                st.1,
                full.2,
                st.2,
                full.2 / st.2
            );
        }
    }
}
