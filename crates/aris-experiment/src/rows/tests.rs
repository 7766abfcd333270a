//! Tests of `rows.rs`.

use super::*;

/// Writes `text` to `path` and reads it back as rows.
fn read_text<T: DeserializeOwned>(path: &Path, text: &str) -> Result<Vec<T>, ExpError> {
    std::fs::write(path, text).unwrap();
    read_rows(path)
}

fn metrics() -> MetricsRow {
    MetricsRow {
        episode: 3,
        step: 180,
        episode_return: 4.5,
        ep_rew_mean: 4.25,
        sum_rate: 812.0,
        energy_j: 8123.4,
        violations: 2,
        critic_loss: 0.1,
        actor_loss: -3.0,
        ent_coef: 0.5,
        ent_coef_loss: f64::NAN,
        fps: 150.0,
        wall_s: 1.5,
        q_mean: 420.5,
        td_abs_mean: 1.25,
        td_abs_max: 96.0,
        region_multiplier: 37.5,
    }
}

#[test]
fn rows_round_trip_with_their_header_and_stable_number_format() {
    let dir = crate::testing::scratch("aris-rows");
    let p = dir.join("m.csv");
    write_rows(&p, &[metrics()]).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(
        text,
        "episode,step,return,ep_rew_mean,sum_rate,energy_j,violations,critic_loss,actor_loss,ent_coef,\
         ent_coef_loss,fps,wall_s,q_mean,td_abs_mean,td_abs_max,region_multiplier\n3,180,4.5,4.25,812.0,8123.4,2,\
         0.1,-3.0,0.5,NaN,150.0,1.5,420.5,1.25,96.0,37.5\n"
    );
    let back: Vec<MetricsRow> = read_rows(&p).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!((back[0].sum_rate, back[0].violations), (812.0, 2));
    assert!(back[0].ent_coef_loss.is_nan());
    assert_eq!(csv_line(&metrics()).unwrap(), text.lines().nth(1).unwrap());
}

#[test]
fn a_metrics_file_before_the_value_columns_reads_them_as_nan() {
    let dir = crate::testing::scratch("aris-rows-old");
    let back: Vec<MetricsRow> = read_text(
        &dir.join("m.csv"),
        "episode,step,return,ep_rew_mean,sum_rate,energy_j,violations,critic_loss,actor_loss,ent_coef,\
         ent_coef_loss,fps,wall_s\n3,180,4.5,4.25,812.0,8123.4,2,0.1,-3.0,0.5,0.25,150.0,1.5\n",
    )
    .unwrap();
    assert_eq!((back[0].step, back[0].ent_coef_loss), (180, 0.25));
    assert!(back[0].q_mean.is_nan() && back[0].td_abs_mean.is_nan() && back[0].td_abs_max.is_nan());
    assert!(back[0].region_multiplier.is_nan());
}

#[test]
fn an_empty_table_is_its_header() {
    assert_eq!(
        csv_text::<EvalPoint>(&[]).unwrap(),
        "step,episode,mean_return,mean_sum_rate,std_sum_rate,mean_violations,mean_energy_j\n"
    );
}

#[test]
fn columns_are_found_by_name_and_a_missing_one_is_named() {
    let dir = crate::testing::scratch("aris-rows-cols");
    let p = dir.join("e.csv");
    // Reordered columns read the same.
    let e: Vec<EvalPoint> = read_text(
        &p,
        "episode,step,mean_sum_rate,mean_return,std_sum_rate,mean_violations,mean_energy_j\n2,120,800.5,-3.0,1.0,0.0,9000.0\n",
    )
    .unwrap();
    assert_eq!((e[0].step, e[0].mean_sum_rate, e[0].mean_return), (120, 800.5, -3.0));
    // A renamed column is an error naming the file and the field.
    let err = read_text::<EvalPoint>(
        &p,
        "step,episode,mean_return,sum_rate,std_sum_rate,mean_violations,mean_energy_j\n1,1,1,1,1,1,1\n",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("e.csv") && err.contains("mean_sum_rate"), "{err}");
    // A value that does not parse names its column.
    let err = read_text::<EvalPoint>(
        &p,
        "step,episode,mean_return,mean_sum_rate,std_sum_rate,mean_violations,mean_energy_j\n1,1,x,1,1,1,1\n",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("row 1, column `mean_return`"), "{err}");
}
