//! The seven judges of [`super::claims`], each a group of the paper's claims over the
//! figures it reads: fig4a's training and its evaluated policies, the trends, the sweeps,
//! tilt, the yardsticks, and the ratios to the references (for reading).

use super::evidence::*;
use super::*;

/// fig4a: SAC-PER's training return and its convergence against the other learners, from the committed learning curves.
pub(super) fn fig4a_training(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    // fig4a: the algorithms' final returns and convergence, from the committed curves.
    let curves: Option<Vec<CurveRow>> = read_rows(&curves_csv(results, FigureId::Fig4a))
        .ok()
        .filter(|c: &Vec<CurveRow>| !c.is_empty());
    c.push(
        FigureId::Fig4a,
        "SAC-PER reaches the highest return of the four algorithms",
        curves.as_ref().and_then(|c| {
            let sac_per = final_returns(c, &Series::Algorithm(Algo::SacPer));
            if sac_per.is_empty() {
                return None;
            }
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for &a in &OTHER_LEARNERS {
                let o = final_returns(c, &Series::Algorithm(a));
                if o.is_empty() {
                    continue;
                }
                let t = void_if(sac_per.len() < 2 || o.len() < 2, stats::difference(&sac_per, &o, 0.0));
                text.push(format!("SAC-PER − {}: {}", a.label(), fmt(&t.effect, 0)));
                comparisons.push(Comparison::new(format!("SAC-PER − {} (return)", a.label()), t, vec![]));
            }
            Some(Judgement::new(
                format!(
                    "final training return (mean of the last 20 episodes), over {} seeds: {}",
                    sac_per.len(),
                    text.join(", ")
                ),
                comparisons,
                "the training return of the recipe's MDP (metrics.csv, with the learner's reward)",
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig4a,
        "SAC-PER converges first (about 150K steps; PPO and SAC about 200K; DDPG does not converge)",
        curves.as_ref().and_then(|c| {
            let length = c.iter().map(|r| r.step).max()?;
            let name = Series::Algorithm;
            let sac_per = settled_steps(c, &name(Algo::SacPer), length);
            if sac_per.is_empty() {
                return None;
            }
            let mut text = vec![format!("SAC-PER settles at {}", settled_text(&sac_per))];
            let mut comparisons = Vec::new();
            for a in [Algo::Sac, Algo::Ppo] {
                let o = settled_steps(c, &name(a), length);
                if o.is_empty() {
                    continue;
                }
                text.push(format!("{} at {}", a.label(), settled_text(&o)));
                let values = |s: &[(f64, bool)]| s.iter().map(|x| x.0).collect::<Vec<f64>>();
                let t = stats::difference(&values(&o), &values(&sac_per), 0.0);
                let mut k = Comparison::new(
                    format!("{} − SAC-PER (settling step)", a.label()),
                    void_if(o.len() < 2 || sac_per.len() < 2, t),
                    vec![],
                );
                // A censored step is a lower bound: on the other learner's side the difference
                // is a lower bound too (it can show SAC-PER first, never the other way), on
                // SAC-PER's an upper bound (it can show SAC-PER later, never first).
                k.may_contradict = !o.iter().any(|s| s.1);
                k.may_hold = !sac_per.iter().any(|s| s.1);
                comparisons.push(k);
            }
            let testable = length >= PAPER_STEPS;
            let reading = if testable {
                "settled: the step from which the smoothed return stays within ±5% of its final value; one in the \
                 run's last tenth is censored (a lower bound: a censored SAC-PER can only be found later, a censored \
                 other learner only earlier)"
                    .to_string()
            } else {
                format!("the runs are {length} steps long, shorter than the paper's convergence points: not testable at this budget")
            };
            Some(Judgement::new(text.join("; "), if testable { comparisons } else { vec![] }, reading))
        }),
        true,
    );
}

/// fig4a's evaluated policies (ours), the recipe against the paper's MDP, and fig6's SAC-PER against PPO.
pub(super) fn fig4a_evaluated(c: &mut Claims, _results: &Path, f6: &Option<Data>, f4a: &Option<Data>) {
    // Ours, beside the paper's training-return claim: the evaluated policies (best.ckpt,
    // deterministic, the evaluation seeds), the number every other figure compares.
    let sac_per_algo = Series::Algorithm(Algo::SacPer);
    c.push(
        FigureId::Fig4a,
        "(ours) SAC-PER's evaluated policy beats those of SAC, PPO and DDPG (best.ckpt, the evaluation seeds)",
        f4a.as_ref().and_then(|d| {
            let p = d.at(&sac_per_algo, 0.0)?;
            let mut left = vec![(sac_per_algo.clone(), p.clone())];
            let mut feasible = Vec::new();
            for o in OTHER_LEARNERS.iter().map(|&a| Series::Algorithm(a)) {
                let Some(q) = d.at(&o, 0.0) else { continue };
                if p.feasible && q.feasible {
                    feasible.push((o.clone(), q.clone()));
                }
                left.push((o, q));
            }
            let left: Vec<(&Series, &Scores)> = left.iter().map(|(s, q)| (s, q)).collect();
            if feasible.is_empty() {
                return Some(Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
            }
            let (text, comparisons) = against_each(&p, &feasible, 1, "SAC-PER");
            Some(Judgement::new(
                format!("evaluated sum-rate, over {} seeds: {text}", p.values.len()),
                comparisons,
                excluded(&left),
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig4a,
        "(ours) the aris recipe against the paper's MDP (SAC-PER, evaluated policies)",
        f4a.as_ref().and_then(|d| {
            let (p, q) = (d.at(&sac_per_algo, 0.0)?, d.at(&Series::PaperMdp, 0.0)?);
            if !(p.feasible && q.feasible) {
                return Some(Judgement::new(
                    NO_FEASIBLE,
                    vec![],
                    excluded(&[(&sac_per_algo, &p), (&Series::PaperMdp, &q)]),
                ));
            }
            Some(Judgement::new(
                format!(
                    "{sac_per_algo} ÷ {}: {}",
                    Series::PaperMdp,
                    fmt(&stats::ratio(&p.values, &q.values, 1.0).effect, 2)
                ),
                vec![],
                "the recipe holds the tilt within 0.33 rad, projects each slot into the safe set and keeps the \
                 phases fixed (configs/aris.toml)",
            ))
        }),
        false,
    );
    c.push(
        FigureId::Fig6,
        "SAC-PER beats PPO in sum-rate (at every N), by up to 14.4%",
        f6.as_ref().and_then(|d| beats(d, &SAC_PER, &PPO)),
        true,
    );
}

/// The trends: sum-rate grows with N, M, P_max and the energy budget.
pub(super) fn trends(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    for (id, what, unit) in [
        (FigureId::Fig6, "N", "element"),
        (FigureId::Fig7a, "M", "antenna"),
        (FigureId::Fig7b, "P_max", "W"),
    ] {
        c.push(
            id,
            &format!("sum-rate grows with {what}"),
            Data::load(results, id).and_then(|d| grows(&d, &SAC_PER, unit)),
            true,
        );
    }
    c.push(
        FigureId::Fig10b,
        "sum-rate grows with the energy budget",
        Data::load(results, FigureId::Fig10b).and_then(|mut d| {
            // One series per point: read them as one line.
            let name = "SAC-PER over E_max".to_string();
            for r in &mut d.rows {
                r.series = name.clone();
            }
            for s in &mut d.seeds {
                s.series = name.clone();
            }
            grows(&d, &Series::Variant(name), "J")
        }),
        true,
    );
}

/// The sweeps' comparisons of schemes within one phase design, and fig8's small-K claim.
pub(super) fn sweeps(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    for id in [FigureId::Fig6, FigureId::Fig7a, FigureId::Fig7b, FigureId::Fig8] {
        let data = Data::load(results, id);
        c.push(
            id,
            "the proposed scheme beats random phase (both with phases designed per slot where they can be)",
            data.as_ref().and_then(|d| beats(d, &SAC_PER, &RANDOM_PHASE)),
            true,
        );
        c.push(
            id,
            "the proposed scheme beats the fixed RIS (the paper's comparison: the fixed RIS hovers at (60, 60) \
             from the first slot, the flyers start at (20, 20))",
            data.as_ref().and_then(|d| beats(d, &SAC_PER, &FIXED_RIS)).map(|j| {
                j.with_note(
                    "every flying scheme spends its first slots in transit from (20, 20); the next row starts \
                     it at the hover point",
                )
            }),
            true,
        );
        if matches!(id, FigureId::Fig6 | FigureId::Fig7b) {
            c.push(
                id,
                "(ours) flying beats hovering from the same start: the proposed scheme from (60, 60) against the \
                 fixed RIS there",
                data.as_ref().and_then(|d| beats(d, &FROM_HOVER_POINT, &FIXED_RIS)),
                true,
            );
        }
    }
    c.push(
        FigureId::Fig8,
        "sum-rate is highest for small K",
        Data::load(results, FigureId::Fig8).and_then(|d| {
            let line: Vec<Scores> = d.line(&SAC_PER).into_iter().filter(|p| p.feasible).collect();
            let first = line.first()?;
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for p in &line[1..] {
                let t = stats::difference(&first.values, &p.values, 0.0);
                text.push(format!("K = {} minus K = {}: {}", first.x, p.x, fmt(&t.effect, 0)));
                comparisons.push(guarded(format!("K = {} − K = {}", first.x, p.x), t, &[first, p]));
            }
            Some(Judgement::new(
                text.join(", "),
                comparisons,
                "with zero forcing each added user (K ≤ M) adds a stream, so the sum-rate need not fall with K",
            ))
        }),
        true,
    );
}

/// fig9: the proposed scheme against no-tilt and ignore-tilt, and its gain by altitude.
pub(super) fn tilt(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    let f9 = Data::load(results, FigureId::Fig9);
    for (baseline, what) in [(&NO_TILT, "no-tilt"), (&IGNORE_TILT, "ignore-tilt")] {
        c.push(
            FigureId::Fig9,
            &format!("the proposed scheme beats {what} (all with phases designed per slot)"),
            f9.as_ref().and_then(|d| {
                beats(d, &SAC_PER, baseline).map(|j| {
                    j.with_note(if baseline == &NO_TILT {
                        "no-tilt is a gimballed RIS (always level), which no attitude can hurt: in physics it bounds \
                         the proposed scheme from above; ignore-tilt is the test of tilt awareness"
                    } else {
                        "ignore-tilt flies a policy trained on a level RIS and designs its phases on the level-RIS \
                         channel: the test of tilt awareness"
                    })
                })
            }),
            true,
        );
    }
    c.push(
        FigureId::Fig9,
        "the proposed scheme's gain over ignore-tilt is largest at low altitude",
        f9.as_ref().and_then(|d| {
            let (p, it) = (d.line(&SAC_PER), d.line(&IGNORE_TILT));
            let both: Vec<(&Scores, &Scores)> = p
                .iter()
                .filter_map(|a| it.iter().find(|b| b.x == a.x).map(|b| (a, b)))
                .filter(|(a, b)| a.feasible && b.feasible)
                .collect();
            if both.len() < 2 {
                // Built, but fewer than two heights where both are feasible: say so.
                let left: Vec<(&Series, &Scores)> = p
                    .iter()
                    .map(|a| (&SAC_PER, a))
                    .chain(it.iter().map(|b| (&IGNORE_TILT, b)))
                    .collect();
                return (!p.is_empty()).then(|| Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
            }
            let ((lp, li), (hp, hi)) = (both.first()?, both.last()?);
            let t = stats::linear(
                &[
                    (&lp.values, 1.0),
                    (&li.values, -1.0),
                    (&hp.values, -1.0),
                    (&hi.values, 1.0),
                ],
                0.0,
            );
            Some(Judgement::new(
                format!(
                    "gain at H = {} m minus gain at H = {} m: {}",
                    lp.x,
                    hp.x,
                    fmt(&t.effect, 0)
                ),
                vec![guarded("difference of the gains", t, &[lp, li, hp, hi])],
                "",
            ))
        }),
        true,
    );
}

/// Ours: the yardsticks, as ratios (issue 21's target, flight against hovering).
pub(super) fn yardsticks(c: &mut Claims, _results: &Path, f6: &Option<Data>, f4a: &Option<Data>) {
    // Ours: the yardsticks, as ratios.
    // Judged on fig6 at N = 40, or where fig6 is not built (the paper budget) on fig4a, whose
    // searched-phase series and references are the same point.
    let (target_figure, target) = match &f6 {
        Some(d) => (FigureId::Fig6, Some((d, DEFAULT_N))),
        None => (FigureId::Fig4a, f4a.as_ref().map(|d| (d, 0.0))),
    };
    c.push(
        target_figure,
        "(ours, a target of issue 21) SAC-PER with phases searched per slot reaches ≥ 0.98× go-to-best at N = 40",
        target.and_then(|(d, x)| {
            let (p, g) = (d.at(&SAC_PER, x)?, d.at(&GO_TO_BEST, x)?);
            if !(p.feasible && g.feasible) {
                return Some(Judgement::new(
                    NO_FEASIBLE,
                    vec![],
                    excluded(&[(&SAC_PER, &p), (&GO_TO_BEST, &g)]),
                ));
            }
            let t = stats::ratio(&p.values, &g.values, 0.98);
            Some(Judgement::new(
                format!("÷ go-to-best: {}", fmt(&t.effect, 3)),
                vec![guarded("÷ go-to-best − 0.98", t, &[&p])],
                "go-to-best flies to the best hover point and searches each slot's phases as the learned flight's \
                 slots do: the attainable yardstick of a scheme that designs its phases from the slot's channel",
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig6,
        "(ours; the quick budget must pass it) the learned policy beats hover by at least 10% at every N",
        f6.as_ref().and_then(|d| {
            let (p, h) = (d.line(&SAC_PER_FIXED), d.line(&HOVER));
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for a in p.iter().filter(|a| a.feasible) {
                let Some(b) = h.iter().find(|b| b.x == a.x) else {
                    continue;
                };
                let t = stats::ratio(&a.values, &b.values, 1.1);
                text.push(format!("{}: {}", a.x, fmt(&t.effect, 2)));
                comparisons.push(guarded(format!("÷ hover at N = {} − 1.1", a.x), t, &[a]));
            }
            (!comparisons.is_empty()).then(|| {
                Judgement::new(
                    format!("{SAC_PER_FIXED} ÷ hover by N: {}", text.join(", ")),
                    comparisons,
                    "hover with phases π against flight with phases π: flight alone",
                )
            })
        }),
        true,
    );
}

/// Ours: the learned flights as ratios of the references (for reading, no verdict).
pub(super) fn ratios(c: &mut Claims, _results: &Path, f6: &Option<Data>, _f4a: &Option<Data>) {
    for (claim, series, reference, note) in [
        (
            "(ours) how much of what flight alone attains the learned flight reaches",
            &SAC_PER_FIXED,
            &GO_TO_BEST_FIXED,
            "both keep every sub-surface at π: flight alone",
        ),
        (
            "(ours) how much of the best open-loop flight without channel state the learned flight reaches",
            &SAC_PER_FIXED,
            &PLANNED_FIXED,
            "the CEM planner over the flight alone",
        ),
        (
            "(ours) how close the learned flight with searched phases comes to the planned reference",
            &SAC_PER,
            &PLANNED,
            "both search each slot's phases; planned is the best open-loop flight the CEM search finds",
        ),
    ] {
        c.push(
            FigureId::Fig6,
            claim,
            f6.as_ref().and_then(|d| {
                let (a, b) = (d.line(series), d.line(reference));
                let text: Vec<String> = a
                    .iter()
                    .filter(|p| p.feasible)
                    .filter_map(|p| {
                        b.iter()
                            .find(|q| q.x == p.x)
                            .map(|q| format!("{}: {}", p.x, fmt(&stats::ratio(&p.values, &q.values, 1.0).effect, 2)))
                    })
                    .collect();
                (!text.is_empty()).then(|| {
                    Judgement::new(
                        format!("{series} ÷ {reference} by N: {}", text.join(", ")),
                        vec![],
                        note,
                    )
                })
            }),
            false,
        );
    }
}
