//! Tests of `generated.rs`.

use super::*;
use crate::rows::{FigureRow, write_rows};

#[test]
fn an_arms_table_renders_the_compare_arms_csv_and_names_a_missing_column() {
    let dir = crate::testing::scratch("aris-arms");
    std::fs::create_dir_all(dir.join("ablation")).unwrap();
    std::fs::write(
        dir.join("ablation/a.csv"),
        "arm,seeds,mean,low,high,worst,infeasible,ratio_to_ref,diff_to_first,diff_low,diff_high,wall_s\n\
         base,15,1187.4,1134.6,1239.7,1032.7,0,0.9410,NaN,NaN,NaN,117\n\
         p20,15,1242.7,1201.5,1279.1,1062.9,0,0.9849,55.3,-10.0,119.4,135\n",
    )
    .unwrap();
    let t = generate("arms-table ablation/a.csv", &dir).unwrap();
    assert!(
        t.contains("| base | 15 | 1187.4 [1134.6, 1239.7] | 1032.7 | 0 | 0.9410 |  | 117 |"),
        "{t}"
    );
    assert!(
        t.contains("| p20 | 15 | 1242.7 [1201.5, 1279.1] | 1062.9 | 0 | 0.9849 | 55.3 [-10.0, 119.4] | 135 |"),
        "{t}"
    );
    std::fs::write(dir.join("ablation/b.csv"), "arm,seeds\nx,1\n").unwrap();
    let e = generate("arms-table ablation/b.csv", &dir).unwrap_err().to_string();
    assert!(e.contains("b.csv") && e.contains("mean"), "{e}");
    // A tuning.csv: the recipe named, the chosen candidate in bold.
    std::fs::write(
        dir.join("ablation/tuning.csv"),
        "candidate,sets,return_0,sum_rate_0,violations_0,mean_return,feasible,wall_s,chosen\n\
         0,\"\",1.0,1.0,0.00,1.00,true,10,false\n1,\"ppo.lr=0.0005 ppo.clip=0.2\",2.0,2.0,0.00,2.00,true,11,true\n",
    )
    .unwrap();
    let t = generate("tuning-table ablation/tuning.csv", &dir).unwrap();
    assert!(t.contains("| c0 | (the recipe) | 1.00 | yes | 10 |"), "{t}");
    assert!(
        t.contains("| **c1** | `ppo.lr=0.0005 ppo.clip=0.2` | **2.00** | yes | 11 |"),
        "{t}"
    );
}

#[test]
fn blocks_are_rewritten_from_the_results_and_the_rest_is_kept() {
    let dir = crate::testing::scratch("aris-generated");
    std::fs::create_dir_all(dir.join("fig6")).unwrap();
    let row = |x: f64, v: f64| FigureRow {
        figure: "fig6".into(),
        series: "hover (reference)".into(),
        x,
        mean_sum_rate: v,
        ci_low: v,
        ci_high: v,
        feasible: true,
        ..Default::default()
    };
    write_rows(&figure_csv(&dir, FigureId::Fig6), &[row(20.0, 500.0), row(40.0, 600.0)]).unwrap();
    let doc = "intro\n<!-- generated: figure-table fig6 x=40 -->\nstale 2286\n<!-- end generated -->\noutro\n";
    let fresh = refresh(doc, &dir).unwrap();
    assert_eq!(
        fresh,
        "intro\n<!-- generated: figure-table fig6 x=40 -->\n| fig6 series | x | sum-rate (mean [95% interval]) | \
         seeds | feasible |\n|---|---|---|---|---|\n| hover (reference) | 40 | 600.0 [600.0, 600.0] | 0 | yes |\n\
         <!-- end generated -->\noutro\n"
    );
    assert_eq!(refresh(&fresh, &dir).unwrap(), fresh, "a fresh text is a fixed point");
    // `budget=paper` reads the figure built under results/paper instead.
    std::fs::create_dir_all(dir.join("paper/fig6")).unwrap();
    write_rows(&figure_csv(&dir.join("paper"), FigureId::Fig6), &[row(40.0, 700.0)]).unwrap();
    let paper = generate("figure-table fig6 x=40 budget=paper", &dir).unwrap();
    assert!(paper.contains("| 40 | 700.0 [700.0, 700.0] |"), "{paper}");
    assert!(!paper.contains("600.0"), "{paper}");
    // `figure-seeds`: each series' seeds in seed order, an infeasible one marked.
    let seed = |seed: u64, v: f64, feasible: bool, wall: f64| SeedRow {
        figure: "fig6".into(),
        series: "SAC-PER".into(),
        x: 40.0,
        seed,
        mean_sum_rate: v,
        feasible,
        wall_time_s: wall,
        ..Default::default()
    };
    // The series come from the figure's rows, in its order; the reference has no seeds.
    let learned = FigureRow {
        series: "SAC-PER".into(),
        ..row(40.0, 700.0)
    };
    write_rows(
        &figure_csv(&dir.join("paper"), FigureId::Fig6),
        &[row(40.0, 700.0), learned],
    )
    .unwrap();
    write_rows(
        &seeds_csv(&dir.join("paper"), FigureId::Fig6),
        &[seed(2, 710.25, false, 1200.0), seed(1, 690.0, true, 1100.4)],
    )
    .unwrap();
    let seeds = generate("figure-seeds fig6 budget=paper", &dir).unwrap();
    assert!(
        seeds.contains("| SAC-PER | 40 | 1: 690.0, 2: 710.2 (infeasible) | 1100–1200 |"),
        "{seeds}"
    );
    assert!(!seeds.contains("hover"), "a reference has no seeds: {seeds}");
    for bad in ["budget=large", "x=forty", "x=40 x=20", "seeds=5"] {
        let doc = format!("<!-- generated: figure-table fig6 {bad} -->\n<!-- end generated -->");
        assert!(refresh(&doc, &dir).is_err(), "{bad} is refused");
    }
    assert!(refresh("<!-- generated: plot fig6 -->\n<!-- end generated -->", &dir).is_err());
    assert!(refresh("<!-- generated: figure-seeds -->\n<!-- end generated -->", &dir).is_err());
    assert!(refresh("<!-- generated: figure-table fig6 -->\nno end", &dir).is_err());
    let prose = "the `<!-- generated: ... -->` blocks";
    assert_eq!(
        refresh(prose, &dir).unwrap(),
        prose,
        "a mention in prose is not a block"
    );
    let with_wall = "Budget: quick (see x). Wall time of the generating call: 12 s on this machine (from scratch). \
                     Rest";
    assert_eq!(without_wall_time(with_wall), "Budget: quick (see x). Rest");
}

#[test]
fn a_budget_compare_takes_a_budget_variant_built_into_its_own_folder() {
    use crate::figures::{SAC_PER, seeds_csv};
    use crate::rows::SeedRow;
    let dir = crate::testing::scratch("aris-budget-variant");
    for (folder, base) in [("long-w128", 1300.0), ("paper", 1340.0)] {
        let at = dir.join(folder);
        std::fs::create_dir_all(at.join("fig4a")).unwrap();
        let seeds: Vec<SeedRow> = (1..=3)
            .map(|seed| SeedRow {
                figure: "fig4a".into(),
                series: SAC_PER.to_string(),
                seed,
                mean_sum_rate: base + seed as f64,
                episodes: 10,
                feasible: true,
                ..Default::default()
            })
            .collect();
        write_rows(&seeds_csv(&at, FigureId::Fig4a), &seeds).unwrap();
        let row = FigureRow {
            figure: "fig4a".into(),
            series: SAC_PER.to_string(),
            mean_sum_rate: base + 2.0,
            seeds: 3,
            feasible: true,
            ..Default::default()
        };
        write_rows(&crate::figures::figure_csv(&at, FigureId::Fig4a), &[row]).unwrap();
    }
    let t = generate("budget-compare fig4a long-w128 paper", &dir).unwrap();
    assert!(
        t.contains("| SAC-PER / proposed + optimized phases | 0 | 1302.0 ["),
        "{t}"
    );
    assert!(t.contains("long-w128: sum-rate"), "{t}");
    // A name that is neither a budget nor a built variant's folder is refused, naming it.
    for bad in ["long-w256", "wide", "long-../x"] {
        let e = generate(&format!("budget-compare fig4a {bad} paper"), &dir)
            .unwrap_err()
            .to_string();
        assert!(e.contains(bad), "{bad}: {e}");
    }
}

#[test]
fn a_budget_compare_keeps_a_claim_one_side_judges_on_another_figure() {
    // The 0.98× target is judged on fig6's N = 40 point where fig6 is built, on fig4a where
    // it is not: the row stays, and says which figure the side judged it on.
    use crate::testing::write_target_point;
    let dir = crate::testing::scratch("aris-budget-moved");
    for folder in ["long", "paper"] {
        let seeds = [2050.0, 2080.0, 2070.0, 2060.0, 2090.0];
        write_target_point(&dir.join(folder), FigureId::Fig4a, 0.0, &seeds, 2000.0);
    }
    let seeds = [2030.0, 2110.0, 2080.0, 2120.0, 2060.0];
    write_target_point(&dir.join("long"), FigureId::Fig6, 40.0, &seeds, 2000.0);
    let t = generate("budget-compare fig4a long paper", &dir).unwrap();
    let row = t.lines().find(|l| l.contains("0.98×")).unwrap_or_else(|| panic!("{t}"));
    assert!(row.contains(", judged on fig6 |"), "{row}");
    assert_eq!(row.matches("judged on").count(), 1, "{row}");
}
