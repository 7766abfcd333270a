//! How a claim is judged: the comparisons that bear its verdict, adjusted together.
//!
//! A claim's effect is one or more [`Comparison`]s, each a [`Test`] of an effect against a
//! line, oriented so that the paper's side is above it (`stats::linear` and its kin: Welch's t
//! hulled with the smoothed studentized bootstrap). The report's verdict-bearing
//! comparisons form one family, adjusted by Holm's method ([`finish`]): a comparison is on a
//! side when its adjusted p-value is below 0.05. A claim holds when every comparison holds, is
//! contradicted when one is, and is not distinguishable otherwise; a claim whose runs another
//! figure's claim already judged says so and stays out of the family.

use crate::stats::{Test, Verdict, holm};

/// The level of every verdict (on the Holm-adjusted p-values).
pub const LEVEL: f64 = 0.05;

/// One verdict-bearing comparison of a claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// What is compared ("SAC-PER − PPO, mean over 6 points").
    pub label: String,
    /// The effect with its raw 95% interval and p-value against the line.
    pub test: Test,
    /// The p-value after Holm's adjustment over the report's family (the raw one until then).
    pub p_adjusted: f64,
    /// The run directories behind it (`{id}_seeds.csv`'s `source`; none for a reference).
    pub runs: Vec<String>,
    /// False where the effect is a lower bound (a censored convergence step on the side
    /// subtracted from): it can show the claim holds, never that it is contradicted.
    pub may_contradict: bool,
    /// False where the effect is an upper bound (a censored step on the side it adds): it can
    /// show the claim contradicted, never that it holds.
    pub may_hold: bool,
}

impl Comparison {
    /// A comparison not adjusted yet. A p-value that is not a number (NaN data) counts as 1.
    pub fn new(label: impl Into<String>, mut test: Test, runs: Vec<String>) -> Self {
        if test.p.is_nan() {
            test.p = 1.0;
        }
        Self {
            label: label.into(),
            test,
            p_adjusted: test.p,
            runs,
            may_contradict: true,
            may_hold: true,
        }
    }

    /// Its verdict on the adjusted evidence.
    pub fn verdict(&self) -> Verdict {
        if self.p_adjusted >= LEVEL {
            return Verdict::NotDistinguishable;
        }
        match self.test.effect.estimate > self.test.line {
            true if self.may_hold => Verdict::Holds,
            false if self.may_contradict => Verdict::Contradicted,
            _ => Verdict::NotDistinguishable,
        }
    }

    /// "p = 0.003 (Holm 0.041)", as the report prints the evidence.
    pub fn evidence(&self) -> String {
        format!(
            "{}: p = {} (Holm {})",
            self.label,
            p_text(self.test.p),
            p_text(self.p_adjusted)
        )
    }
}

/// A p-value to two significant digits ("< 1e-4" at the studentized bootstrap's resolution).
pub fn p_text(p: f64) -> String {
    if p < 1e-4 {
        "< 1e-4".into()
    } else if p < 0.01 {
        format!("{p:.1e}")
    } else {
        format!("{p:.2}")
    }
}

/// The verdict of a claim made of `comparisons` (all on the paper's side for it to hold).
pub fn combined(comparisons: &[Comparison]) -> Option<Verdict> {
    if comparisons.is_empty() {
        return None;
    }
    let v: Vec<Verdict> = comparisons.iter().map(Comparison::verdict).collect();
    Some(if v.contains(&Verdict::Contradicted) {
        Verdict::Contradicted
    } else if v.iter().all(|&x| x == Verdict::Holds) {
        Verdict::Holds
    } else {
        Verdict::NotDistinguishable
    })
}

/// What [`finish`] needs of a claim.
pub trait Judged {
    /// Its figure's name.
    fn figure_name(&self) -> &str;
    /// Its verdict-bearing comparisons.
    fn comparisons_mut(&mut self) -> &mut Vec<Comparison>;
    /// Records that its runs are those of `earlier` (another figure's claim).
    fn set_repeats(&mut self, earlier: String);
    /// Whether it repeats another claim.
    fn repeats(&self) -> bool;
    /// Its text, to name it.
    fn claim_text(&self) -> &str;
}

/// Marks the claims whose runs an earlier claim of another figure with the same text already
/// judged (fig7a's "beats random phase" at M = 8 is fig6's at N = 200), then adjusts
/// every other claim's comparisons as one family (Holm). Returns the family's size.
pub fn finish<C: Judged>(claims: &mut [C]) -> usize {
    let mut seen: Vec<(String, String, Vec<String>)> = Vec::new();
    for c in claims.iter_mut() {
        let runs: Vec<String> = c
            .comparisons_mut()
            .iter()
            .flat_map(|k| k.runs.iter().cloned())
            .collect();
        if !runs.is_empty() {
            let earlier = seen.iter().find(|(fig, text, r)| {
                fig != c.figure_name() && text == c.claim_text() && runs.iter().all(|x| r.contains(x))
            });
            if let Some((fig, text, _)) = earlier {
                let e = format!("{fig}: \"{text}\"");
                c.set_repeats(e);
                continue;
            }
            seen.push((c.figure_name().to_string(), c.claim_text().to_string(), runs));
        }
    }
    let mut family: Vec<(usize, usize)> = Vec::new();
    for (i, c) in claims.iter_mut().enumerate() {
        if c.repeats() {
            continue;
        }
        for j in 0..c.comparisons_mut().len() {
            family.push((i, j));
        }
    }
    let p: Vec<f64> = family
        .iter()
        .map(|&(i, j)| claims[i].comparisons_mut()[j].test.p)
        .collect();
    for (&(i, j), a) in family.iter().zip(holm(&p)) {
        claims[i].comparisons_mut()[j].p_adjusted = a;
    }
    family.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Interval;

    fn test(estimate: f64, p: f64) -> Test {
        Test {
            effect: Interval {
                estimate,
                low: estimate - 1.0,
                high: estimate + 1.0,
            },
            p,
            line: 0.0,
        }
    }

    #[derive(Debug)]
    struct C(&'static str, Vec<Comparison>, Option<String>);
    impl Judged for C {
        fn figure_name(&self) -> &str {
            self.0
        }
        fn comparisons_mut(&mut self) -> &mut Vec<Comparison> {
            &mut self.1
        }
        fn set_repeats(&mut self, earlier: String) {
            self.2 = Some(earlier);
        }
        fn repeats(&self) -> bool {
            self.2.is_some()
        }
        fn claim_text(&self) -> &str {
            "a claim"
        }
    }

    #[test]
    fn holm_decides_and_a_repeated_claim_stays_out_of_the_family() {
        let runs = |r: &[&str]| r.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let mut claims = vec![
            // Raw 0.01 and 0.02 below 0.05, but over a family of 4 only the first survives.
            C(
                "fig6",
                vec![Comparison::new("a", test(2.0, 0.01), runs(&["r1", "r2"]))],
                None,
            ),
            C(
                "fig6",
                vec![
                    Comparison::new("b", test(-2.0, 0.02), vec![]),
                    Comparison::new("c", test(1.0, 0.5), vec![]),
                ],
                None,
            ),
            C("fig6", vec![Comparison::new("d", test(3.0, 0.001), vec![])], None),
            // fig7a's runs are a subset of fig6's first claim's: a repeat.
            C(
                "fig7a",
                vec![Comparison::new("e", test(2.0, 0.01), runs(&["r2"]))],
                None,
            ),
        ];
        assert_eq!(finish(&mut claims), 4);
        let v: Vec<Option<Verdict>> = claims.iter().map(|c| combined(&c.1)).collect();
        // 0.001·4 = 0.004; 0.01·3 = 0.03; 0.02·2 = 0.04; 0.5.
        assert_eq!(v[0], Some(Verdict::Holds));
        assert_eq!(v[1], Some(Verdict::Contradicted), "{:?}", claims[1]);
        assert_eq!(v[2], Some(Verdict::Holds));
        assert!(claims[3].2.as_deref().unwrap().starts_with("fig6"), "{:?}", claims[3]);
        assert_eq!(claims[3].1[0].p_adjusted, 0.01, "not adjusted: out of the family");
        assert!(
            claims[1].1[0].evidence().contains("p = 0.02 (Holm 0.04)"),
            "{}",
            claims[1].1[0].evidence()
        );
        // A lower bound shows a claim holds, never that it is contradicted.
        let mut low = Comparison::new("censored", test(-3.0, 0.001), vec![]);
        low.may_contradict = false;
        assert_eq!(low.verdict(), Verdict::NotDistinguishable);
        // An upper bound shows a claim contradicted, never that it holds.
        let mut high = Comparison::new("censored", test(3.0, 0.001), vec![]);
        high.may_hold = false;
        assert_eq!(high.verdict(), Verdict::NotDistinguishable);
        high.test.effect.estimate = -3.0;
        assert_eq!(high.verdict(), Verdict::Contradicted);
    }
}
