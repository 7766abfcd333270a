//! Tests of `claims.rs`.

use super::*;

/// The claim whose text holds `what` (the first, whatever its figure).
fn find(c: &[Claim], what: &str) -> Claim {
    c.iter().find(|c| c.claim.contains(what)).unwrap().clone()
}

/// Figure `fig`'s claim whose text holds `what`.
fn find_at(c: &[Claim], fig: FigureId, what: &str) -> Claim {
    c.iter()
        .find(|c| c.figure == fig && c.claim.contains(what))
        .unwrap()
        .clone()
}

use crate::testing::{write_figure as write, write_target_point};

/// fig4a's curves: for each of `algos`, seeds 1-5 of ten points `every` steps apart, the
/// k-th (1-10) returning `level(algo index, seed, k)`.
fn write_curves(dir: &Path, algos: &[Algo], every: u64, level: impl Fn(usize, u64, u64) -> f64) {
    std::fs::create_dir_all(dir.join("fig4a")).unwrap();
    let mut rows = Vec::new();
    for (i, &algo) in algos.iter().enumerate() {
        for seed in 1..=5u64 {
            for k in 1..=10u64 {
                rows.push(CurveRow {
                    figure: "fig4a".into(),
                    series: Series::Algorithm(algo).to_string(),
                    seed,
                    episode: 10 * k,
                    step: every * k,
                    smoothed_return: level(i, seed, k),
                });
            }
        }
    }
    crate::rows::write_rows(&curves_csv(dir, FigureId::Fig4a), &rows).unwrap();
}

#[test]
fn the_target_is_judged_on_fig4a_where_fig6_is_not_built() {
    // The paper budget builds fig4a alone: its searched-phase series and go-to-best are the
    // target's point.
    let dir = crate::testing::scratch("aris-claims-target");
    write_target_point(
        &dir,
        FigureId::Fig4a,
        0.0,
        &[2050.0, 2080.0, 2070.0, 2060.0, 2090.0],
        2000.0,
    );
    let c = claims(&dir);
    let target = find(&c, "0.98×");
    assert_eq!(target.figure, FigureId::Fig4a, "{target:?}");
    assert!(target.measured.contains("1.035"), "{target:?}");
    assert_eq!(target.verdict, Some(Verdict::Holds), "{target:?}");
    // With fig6 built beside it, fig6 judges it.
    write_target_point(&dir, FigureId::Fig6, 40.0, &[930.0, 940.0, 920.0, 935.0, 925.0], 950.0);
    let c = claims(&dir);
    let target = find(&c, "0.98×");
    assert_eq!(target.figure, FigureId::Fig6, "{target:?}");
}

#[test]
fn fig4a_compares_the_evaluated_learners_and_the_recipe_on_feasible_points() {
    let dir = crate::testing::scratch("aris-claims-learners");
    let name = |a: Algo| Series::Algorithm(a).to_string();
    let paper = Series::PaperMdp.to_string();
    let fig = |ppo: f64, paper_feasible: bool| {
        write(
            &dir,
            FigureId::Fig4a,
            &[
                (
                    &name(Algo::SacPer),
                    0.0,
                    &[1340.0, 1350.0, 1345.0, 1335.0, 1342.0],
                    true,
                ),
                (&name(Algo::Sac), 0.0, &[1300.0, 1310.0, 1305.0, 1295.0, 1302.0], true),
                (
                    &name(Algo::Ppo),
                    0.0,
                    &[ppo, ppo + 10.0, ppo + 5.0, ppo - 5.0, ppo + 2.0],
                    true,
                ),
                (&name(Algo::Ddpg), 0.0, &[1200.0, 1210.0, 1205.0, 1195.0, 1202.0], false),
                (&paper, 0.0, &[1100.0, 1120.0, 1110.0, 1090.0, 1130.0], paper_feasible),
            ],
        )
    };
    // SAC-PER above SAC and PPO: holds; DDPG's infeasible point is left out and named.
    fig(1200.0, true);
    let c = claims(&dir);
    let learners = find(&c, "evaluated policy beats");
    assert_eq!(learners.verdict, Some(Verdict::Holds), "{learners:?}");
    assert!(learners.measured.contains("SAC-PER − SAC: 40.0 ["), "{learners:?}");
    assert!(!learners.measured.contains("DDPG"), "{learners:?}");
    assert!(
        learners.reading.contains("infeasible, left out: DDPG at 0"),
        "{learners:?}"
    );
    let recipe = find(&c, "against the paper's MDP");
    assert!(recipe.measured.contains("÷ SAC-PER (paper MDP): 1.21"), "{recipe:?}");
    assert_eq!(recipe.verdict, None, "a ratio of ours, no claim to judge");
    // PPO above SAC-PER: contradicted; an infeasible paper MDP gives no ratio.
    fig(1400.0, false);
    let c = claims(&dir);
    assert_eq!(find(&c, "evaluated policy beats").verdict, Some(Verdict::Contradicted));
    let recipe = find(&c, "against the paper's MDP");
    assert_eq!(recipe.measured, NO_FEASIBLE, "{recipe:?}");
    assert!(recipe.reading.contains("SAC-PER (paper MDP) at 0"), "{recipe:?}");
}

/// fig6 with an infeasible SAC-PER point at N = 80.
fn fig6_fixture(dir: &Path) {
    let (sac, ppo) = (SAC_PER.to_string(), PPO.to_string());
    let (random, gtb) = (RANDOM_PHASE.to_string(), GO_TO_BEST.to_string());
    write(
        dir,
        FigureId::Fig6,
        &[
            (&sac, 20.0, &[500.0, 510.0, 520.0, 505.0, 515.0], true),
            (&sac, 40.0, &[900.0, 960.0, 930.0, 910.0, 950.0], true),
            (&sac, 80.0, &[100.0, 110.0, 120.0, 105.0, 115.0], false),
            (&ppo, 20.0, &[400.0, 600.0, 450.0, 550.0, 500.0], true),
            (&ppo, 40.0, &[900.0, 950.0, 940.0, 930.0, 920.0], true),
            (&ppo, 80.0, &[900.0, 950.0, 940.0, 930.0, 920.0], true),
            (&random, 20.0, &[300.0, 310.0, 320.0, 305.0, 315.0], true),
            (&random, 40.0, &[600.0, 610.0, 620.0, 605.0, 615.0], true),
            (&gtb, 40.0, &[950.0], true),
        ],
    );
}

/// fig7a with every point infeasible.
fn infeasible_fig7a(dir: &Path) {
    let (sac, random) = (SAC_PER.to_string(), RANDOM_PHASE.to_string());
    write(
        dir,
        FigureId::Fig7a,
        &[
            (&sac, 8.0, &[500.0, 510.0, 520.0, 505.0, 515.0], false),
            (&sac, 16.0, &[900.0, 960.0, 930.0, 910.0, 950.0], false),
            (&random, 8.0, &[300.0, 310.0, 320.0, 305.0, 315.0], false),
        ],
    );
}

#[test]
fn verdicts_come_from_intervals_over_seeds_and_skip_infeasible_points() {
    let dir = crate::testing::scratch("aris-claims");
    fig6_fixture(&dir);
    let c = claims(&dir);
    // 500-520 then 900-960: both steps judged on feasible points only (80 is infeasible).
    let grows = find(&c, "grows with N");
    assert_eq!(grows.verdict, Some(Verdict::Holds), "{grows:?}");
    assert!(grows.reading.contains("infeasible, left out"), "{grows:?}");
    assert!(grows.measured.contains("20 → 40"), "{grows:?}");
    // Against PPO the two feasible points are a tie in probability: not distinguishable.
    let ppo_claim = find(&c, "beats PPO");
    assert_eq!(ppo_claim.verdict, Some(Verdict::NotDistinguishable), "{ppo_claim:?}");
    assert!(
        ppo_claim.reading.contains("80"),
        "the infeasible point is named: {ppo_claim:?}"
    );
    // Random phase is beaten at every seed of every point.
    let random_claim = find_at(&c, FigureId::Fig6, "beats random phase");
    assert_eq!(random_claim.verdict, Some(Verdict::Holds), "{random_claim:?}");
    assert!(
        random_claim.measured.contains("mean over 2 points: 260 [") && random_claim.measured.ends_with("= 1.00"),
        "{random_claim:?}"
    );
    // 930 / 950 = 0.979: the interval straddles 0.98.
    let target = find(&c, "0.98×");
    assert!(target.measured.contains("0.979"), "{target:?}");
    assert_eq!(target.verdict, Some(Verdict::NotDistinguishable), "{target:?}");
    assert_eq!(find(&c, "small K").verdict, None, "fig8 is not built");
    assert_eq!(find(&c, "small K").measured, NOT_BUILT);
    // A built figure whose points are all infeasible judges nothing and says so (it is
    // not "not built"), naming the points.
    infeasible_fig7a(&dir);
    let c = claims(&dir);
    let m = find_at(&c, FigureId::Fig7a, "grows with M");
    assert_eq!((m.measured.as_str(), m.verdict), (NO_FEASIBLE, None), "{m:?}");
    assert!(m.reading.contains("at 8") && m.reading.contains("at 16"), "{m:?}");
    let r = find_at(&c, FigureId::Fig7a, "beats random phase");
    assert_eq!(r.measured, NO_FEASIBLE, "{r:?}");
}

#[test]
fn infeasible_points_list_their_seeds_feasible_checkpoints() {
    let dir = crate::testing::scratch("aris-infeasible");
    fig6_fixture(&dir);
    infeasible_fig7a(&dir);
    // Seed 1 at fig6's infeasible N = 80 had one feasible checkpoint of three; seed 2 none.
    let eval = |seed: u64, step: u64, feasible: bool| SeedEvalRow {
        figure: "fig6".into(),
        series: SAC_PER.to_string(),
        x: 80.0,
        seed,
        step,
        feasible,
        ..Default::default()
    };
    let evals = [
        eval(1, 100, false),
        eval(1, 200, true),
        eval(1, 300, false),
        eval(2, 100, false),
        eval(2, 200, false),
    ];
    crate::rows::write_rows(&evals_csv(&dir, FigureId::Fig6), &evals).unwrap();
    let bad = infeasible_points(&dir);
    assert_eq!(bad.len(), 4);
    assert_eq!((bad[0].figure, bad[0].row.x), (FigureId::Fig6, 80.0));
    assert_eq!(&bad[0].seeds[..2], &[(1, 1, 3), (2, 0, 2)], "{:?}", bad[0]);
    assert_eq!(bad[0].seeds[2], (3, 0, 0), "a seed without evaluations");
    let report = crate::report::reproduction(&dir, crate::Budget::Smoke, "../results/", None);
    assert!(report.contains("| 1: 1 / 3, 2: 0 / 2, 3: no evaluations,"), "{report}");
}

#[test]
fn fig4a_is_judged_from_the_committed_curves() {
    let dir = crate::testing::scratch("aris-claims-4a");
    // Five seeds of ten points each, 600 steps apart.
    let levels = [
        (Algo::SacPer, 1000.0),
        (Algo::Sac, 900.0),
        (Algo::Ppo, 500.0),
        (Algo::Ddpg, 700.0),
    ];
    write_curves(&dir, &levels.map(|(a, _)| a), 600, |i, seed, k| {
        levels[i].1 * (k as f64 / 10.0) + seed as f64
    });
    let c = claims(&dir);
    let best = find(&c, "highest return");
    assert_eq!(best.verdict, Some(Verdict::Holds), "{best:?}");
    assert!(best.measured.contains("SAC-PER − SAC: 100 ["), "{best:?}");
    let conv = find(&c, "converges first");
    assert_eq!(conv.verdict, None, "6000-step runs cannot test it: {conv:?}");
    assert!(conv.reading.contains("not testable"), "{conv:?}");
}

#[test]
fn trends_references_censoring_and_repeats_are_judged_as_issue_35_asks() {
    let dir = crate::testing::scratch("aris-claims-35");
    let (sac, fixed, from) = (SAC_PER.to_string(), FIXED_RIS.to_string(), FROM_HOVER_POINT.to_string());
    // A trend that flattens: the last step straddles 0, the slope over all runs does not.
    let jitter = [-6.0, -3.0, 0.0, 3.0, 6.0];
    let at = |level: f64| jitter.map(|j| level + j);
    write(
        &dir,
        FigureId::Fig6,
        &[
            (&sac, 20.0, &at(500.0), true),
            (&sac, 80.0, &at(700.0), true),
            (&sac, 200.0, &at(702.0), true),
            // The fixed RIS is one value a point: the interval comes from the flyer's seeds.
            (&fixed, 20.0, &[510.0], true),
            (&fixed, 80.0, &[690.0], true),
            (&fixed, 200.0, &[690.0], true),
            (&from, 20.0, &at(530.0), true),
            (&from, 80.0, &at(720.0), true),
            (&from, 200.0, &at(720.0), true),
        ],
    );
    let c = claims(&dir);
    let grows = find_at(&c, FigureId::Fig6, "grows with N");
    assert_eq!(grows.verdict, Some(Verdict::Holds), "{grows:?}");
    assert!(
        grows.measured.contains("80 → 200: 2 [-"),
        "the last step straddles 0: {grows:?}"
    );
    assert!(grows.measured.contains("Kendall τ"), "{grows:?}");
    let paper = find_at(&c, FigureId::Fig6, "beats the fixed RIS");
    let mean = &paper.comparisons[0].test.effect;
    assert!(
        mean.low < mean.estimate && mean.estimate < mean.high,
        "never zero-width: {paper:?}"
    );
    let same_start = find_at(&c, FigureId::Fig6, "from the same start");
    assert_eq!(same_start.verdict, Some(Verdict::Holds), "{same_start:?}");
    // Every verdict-bearing comparison is in one family, shown raw and adjusted.
    assert_eq!(family_size(&c), c.iter().map(|c| c.comparisons.len()).sum::<usize>());
    assert!(grows.comparisons[0].evidence().contains("(Holm "), "{grows:?}");
}

#[test]
fn a_claim_on_another_figures_runs_is_not_judged_twice() {
    let dir = crate::testing::scratch("aris-claims-repeat");
    let (sac, random) = (SAC_PER.to_string(), RANDOM_PHASE.to_string());
    // fig7a's only point (M = 8) is fig6's N = 200: the same run directories.
    for (id, x) in [(FigureId::Fig6, 200.0), (FigureId::Fig7a, 8.0)] {
        write(
            &dir,
            id,
            &[
                (&sac, x, &[900.0, 910.0, 905.0, 915.0, 920.0], true),
                (&random, x, &[600.0, 610.0, 605.0, 615.0, 620.0], true),
            ],
        );
        let mut seeds: Vec<SeedRow> = read_rows(&seeds_csv(&dir, id)).unwrap();
        for s in &mut seeds {
            s.source = format!("runs/{}", if s.series == sac { "a" } else { "b" });
        }
        crate::rows::write_rows(&seeds_csv(&dir, id), &seeds).unwrap();
    }
    let c = claims(&dir);
    let of = |fig: FigureId| find_at(&c, fig, "beats random phase");
    assert_eq!(of(FigureId::Fig6).verdict, Some(Verdict::Holds));
    let again = of(FigureId::Fig7a);
    assert_eq!((again.verdict, again.repeats.is_some()), (None, true), "{again:?}");
    assert!(again.reading.contains("its runs are those of fig6"), "{again:?}");
}

#[test]
fn a_settling_step_in_the_last_tenth_is_censored() {
    let dir = crate::testing::scratch("aris-claims-censored");
    // SAC-PER flat from the start; PPO climbs to its very last point: censored.
    let algos = [Algo::SacPer, Algo::Sac, Algo::Ppo];
    write_curves(&dir, &algos, PAPER_STEPS / 10, |i, seed, k| {
        (if algos[i] == Algo::Ppo {
            100.0 * k as f64
        } else {
            1000.0
        }) + seed as f64
    });
    let c = claims(&dir);
    let conv = find(&c, "converges first");
    assert!(
        conv.measured.contains("PPO at ≥ 150000 (5 of 5 seeds censored)"),
        "{conv:?}"
    );
    let ppo = conv.comparisons.iter().find(|k| k.label.starts_with("PPO")).unwrap();
    assert!(!ppo.may_contradict && ppo.may_hold, "{conv:?}");
}
