//! Channel statistics, structure, determinism and bad input.

use approx::assert_relative_eq;
use aris_channel::*;
use aris_dynamics::{EulerAngles, Vec3};
use nalgebra::DMatrix;

fn users() -> Vec<Vec3> {
    vec![
        Vec3::new(10.0, 20.0, 0.0),
        Vec3::new(140.0, 30.0, 0.0),
        Vec3::new(75.0, 75.0, 0.0),
        Vec3::new(20.0, 130.0, 0.0),
    ]
}

fn pose(x: f64, y: f64, att: EulerAngles) -> ArisPose {
    ArisPose {
        position_m: Vec3::new(x, y, 100.0),
        attitude: att,
    }
}

#[test]
fn complex_normal_has_unit_variance_and_zero_mean() {
    let mut rng = channel_rng(2019);
    let mut z = vec![Complex64::default(); 200_000];
    fill_complex_normal(&mut rng, &mut z);
    let n = z.len() as f64;
    let mean: Complex64 = z.iter().sum::<Complex64>() / n;
    let power: f64 = z.iter().map(|x| x.norm_sqr()).sum::<f64>() / n;
    let pseudo: Complex64 = z.iter().map(|x| x * x).sum::<Complex64>() / n;
    let re_var: f64 = z.iter().map(|x| x.re * x.re).sum::<f64>() / n;
    assert!(mean.norm() < 0.01, "mean {mean}");
    assert_relative_eq!(power, 1.0, epsilon = 0.01);
    assert_relative_eq!(re_var, 0.5, epsilon = 0.01); // circular: power split evenly
    assert!(pseudo.norm() < 0.01, "pseudo-covariance {pseudo}");
}

/// The default channel with Rician factor `k` on both hops.
fn rician_model(k: f64) -> ChannelModel {
    let params = ChannelParams {
        rician_bs_ris: k,
        rician_ris_gu: k,
        ..Default::default()
    };
    ChannelModel::new(params).unwrap()
}

#[test]
fn los_entries_have_unit_modulus() {
    // A huge Rician factor leaves only the LoS part: |G| = |h| = path-loss amplitude.
    let model = rician_model(1e14);
    let mut ws = ChannelWorkspace::new(&model, 4, 1);
    let p = pose(60.0, 40.0, EulerAngles::new(0.1, -0.2, 1.0));
    ws.realize(&model, &[p], &users(), RisMount::Tilted, &mut channel_rng(1))
        .unwrap();
    let ch = ws.channel().clone();
    let amp_b = (model.rho0() / ch.distance_bs_m[0].powi(2)).sqrt();
    for z in ws.bs_ris(0).unwrap().iter() {
        assert_relative_eq!(z.norm() / amp_b, 1.0, epsilon = 1e-6);
    }
    let h = ws.ris_gu(0).unwrap();
    for (k, col) in h.column_iter().enumerate() {
        let amp = (model.rho0() / ch.distance_gu_m[k].powi(2)).sqrt();
        for z in col.iter() {
            assert_relative_eq!(z.norm() / amp, 1.0, epsilon = 1e-6);
        }
    }
}

#[test]
fn path_loss_scales_with_distance() {
    // Pure Rayleigh (K = 0): E|G_nm|² = ρ0 d^-α1. Compare two ARIS heights.
    let model = rician_model(0.0);
    let mut ws = ChannelWorkspace::new(&model, 1, 1);
    let mut rng = channel_rng(7);
    let user = [Vec3::new(100.0, 100.0, 0.0)];
    let mut mean_power = |height: f64| -> (f64, f64) {
        let p = ArisPose {
            position_m: Vec3::new(100.0, 100.0, height),
            attitude: EulerAngles::LEVEL,
        };
        let mut acc = 0.0;
        let draws = 400;
        for _ in 0..draws {
            ws.realize(&model, &[p], &user, RisMount::Tilted, &mut rng).unwrap();
            acc += ws.bs_ris(0).unwrap().iter().map(|z| z.norm_sqr()).sum::<f64>();
        }
        (acc / (draws * 320) as f64, ws.channel().distance_bs_m[0])
    };
    let (p1, d1) = mean_power(50.0);
    let (p2, d2) = mean_power(200.0);
    assert_relative_eq!(p1, 1e-3 / (d1 * d1), max_relative = 0.02);
    assert_relative_eq!(p2, 1e-3 / (d2 * d2), max_relative = 0.02);
    assert_relative_eq!(p1 / p2, (d2 / d1).powi(2), max_relative = 0.03);
}

/// v_k = Σ_i g_ik h_ikᴴ Θ_i G_i, computed with nalgebra from the stored draws.
fn reference_v(
    ws: &ChannelWorkspace,
    model: &ChannelModel,
    phases: &[f64],
    n_aris: usize,
    k: usize,
) -> DMatrix<Complex64> {
    let p = model.params();
    let n_sub = p.n_subsurfaces();
    let mut v = ws.direct().clone();
    for i in 0..n_aris {
        let theta = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(p.n_elements, |r, _| {
            Complex64::from_polar(1.0, phases[i * n_sub + r / p.elements_per_subsurface])
        }));
        let hv = ws.ris_gu(i).unwrap().adjoint() * theta * ws.bs_ris(i).unwrap();
        for j in 0..k {
            let g = ws.channel().gains[i * k + j];
            for c in 0..p.m_antennas {
                v[(j, c)] += hv[(j, c)] * g;
            }
        }
    }
    v
}

#[test]
fn cascade_matches_matrix_formula_for_one_and_two_aris() {
    for direct in [DirectLink::Blocked, DirectLink::RAYLEIGH_BLOCKED] {
        let model = ChannelModel::new(ChannelParams {
            direct_link: direct,
            ..Default::default()
        })
        .unwrap();
        let aris = [
            pose(50.0, 60.0, EulerAngles::new(0.2, -0.1, 0.7)),
            pose(90.0, 30.0, EulerAngles::new(-0.3, 0.25, 4.0)),
        ];
        let phases = [0.1, 1.2, 2.3, 3.4, 4.5, 5.6, 0.7, 1.8];
        for n_aris in 1..=2 {
            let mut ws = ChannelWorkspace::new(&model, 4, n_aris);
            let v = ws
                .draw(
                    &model,
                    &aris[..n_aris],
                    &users(),
                    &phases[..4 * n_aris],
                    RisMount::Tilted,
                    &mut channel_rng(3),
                )
                .unwrap()
                .v
                .clone();
            let r = reference_v(&ws, &model, &phases, n_aris, 4);
            let scale = r.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let err = (v - &r).iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(
                scale > 0.0 && err <= 1e-12 * scale,
                "n_aris {n_aris}: error {err} of {scale}"
            );
        }
    }
}

#[test]
fn same_seed_same_bits_other_seed_differs() {
    let model = ChannelModel::new(ChannelParams::default()).unwrap();
    let p = [pose(60.0, 60.0, EulerAngles::new(0.1, 0.1, 0.3))];
    let ph = [0.5; 4];
    let a = cascaded_channel(&model, &p, &users(), &ph, RisMount::Tilted, &mut channel_rng(11)).unwrap();
    let b = cascaded_channel(&model, &p, &users(), &ph, RisMount::Tilted, &mut channel_rng(11)).unwrap();
    let c = cascaded_channel(&model, &p, &users(), &ph, RisMount::Tilted, &mut channel_rng(12)).unwrap();
    assert!(
        a.v.iter()
            .zip(b.v.iter())
            .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits())
    );
    assert!(a.v != c.v);
    assert_eq!(a.gains, c.gains); // geometry does not depend on the fading
}

#[test]
fn level_mount_ignores_attitude() {
    let model = ChannelModel::new(ChannelParams::default()).unwrap();
    let tilted = [pose(60.0, 60.0, EulerAngles::new(0.5, -0.4, 2.0))];
    let level = [pose(60.0, 60.0, EulerAngles::LEVEL)];
    let a = cascaded_channel(
        &model,
        &tilted,
        &users(),
        &[0.0; 4],
        RisMount::Level,
        &mut channel_rng(5),
    )
    .unwrap();
    let b = cascaded_channel(
        &model,
        &level,
        &users(),
        &[0.0; 4],
        RisMount::Tilted,
        &mut channel_rng(5),
    )
    .unwrap();
    assert_eq!(a, b);
    // A level RIS: g_k = D_m² sin β_B sin β_k with D_m = 4 (z = 1).
    let q = level[0].position_m;
    let sin_b = (q.z - 10.0) / (q - Vec3::new(100.0, 100.0, 10.0)).norm();
    for (k, u) in users().iter().enumerate() {
        let sin_k = q.z / (q - u).norm();
        assert_relative_eq!(a.gains[k], 16.0 * sin_b * sin_k, epsilon = 1e-12);
    }
}
/// V from `subsurface_terms`: direct + Σ_q θ_q U_q.
fn v_of_terms(ws: &ChannelWorkspace, model: &ChannelModel, phases: &[f64], k: usize) -> DMatrix<Complex64> {
    let m = model.params().m_antennas;
    let mut terms = Vec::new();
    ws.subsurface_terms(model, &mut terms).unwrap();
    assert_eq!(terms.len(), phases.len() * k * m);
    let mut v = ws.direct().clone();
    for (q, &ph) in phases.iter().enumerate() {
        let theta = Complex64::from_polar(1.0, ph);
        for r in 0..k {
            for c in 0..m {
                v[(r, c)] += theta * terms[(q * k + r) * m + c];
            }
        }
    }
    v
}

#[test]
fn subsurface_terms_sum_to_the_cascade() {
    let model = ChannelModel::new(ChannelParams {
        direct_link: DirectLink::RAYLEIGH_BLOCKED,
        ..Default::default()
    })
    .unwrap();
    // The second ARIS pitched hard so that some users are behind it (terms zero, B stale).
    let aris = [
        pose(50.0, 60.0, EulerAngles::new(0.2, -0.1, 0.7)),
        pose(140.0, 75.0, EulerAngles::new(0.0, -1.4, 0.0)),
    ];
    let phases = [0.1, 1.2, 2.3, 3.4, 4.5, 5.6, 0.7, 1.8];
    let mut ws = ChannelWorkspace::new(&model, 4, 2);
    assert!(matches!(
        ws.subsurface_terms(&model, &mut Vec::new()),
        Err(ChannelError::NotRealized)
    ));
    for seed in 0..3 {
        let v = ws
            .draw(
                &model,
                &aris,
                &users(),
                &phases,
                RisMount::Tilted,
                &mut channel_rng(seed),
            )
            .unwrap()
            .v
            .clone();
        let r = v_of_terms(&ws, &model, &phases, 4);
        let scale = v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let err = (v - &r).iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(
            scale > 0.0 && err <= 1e-12 * scale,
            "seed {seed}: error {err} of {scale}"
        );
    }
    assert!(
        ws.channel().gains.contains(&0.0),
        "the geometry must put a user behind an ARIS"
    );
}

#[test]
fn users_behind_the_surface_get_nothing() {
    let model = ChannelModel::new(ChannelParams::default()).unwrap();
    // Strong pitch at yaw 0 turns the face towards +x... the users to the far -x are behind it.
    let p = [pose(140.0, 75.0, EulerAngles::new(0.0, -1.4, 0.0))];
    let us = [Vec3::new(0.0, 75.0, 0.0), Vec3::new(5.0, 70.0, 0.0)];
    let ch = cascaded_channel(&model, &p, &us, &[0.0; 4], RisMount::Tilted, &mut channel_rng(5)).unwrap();
    for k in 0..2 {
        if ch.cos_gu[k] <= 0.0 || ch.cos_bs[0] <= 0.0 {
            assert_eq!(ch.gains[k], 0.0);
            assert!(!ch.covered[k]);
            assert!(ch.v.row(k).iter().all(|z| *z == Complex64::default()));
        }
    }
    assert!(
        ch.covered.iter().any(|c| !c),
        "the test geometry must put a user behind the RIS: {:?}",
        ch.cos_gu
    );
    // The whole slot blocked: zero forcing gives sum-rate 0, not NaN.
    let sol = aris_beamforming::zf_water_filling(&ch.v, &ch.covered, 1e-12, 20.0).unwrap();
    assert!(sol.sum_rate.is_finite());
}

#[test]
fn bad_input_is_named() {
    let err = |p: ChannelParams| ChannelModel::new(p).unwrap_err().to_string();
    assert_eq!(
        err(ChannelParams {
            n_elements: 37,
            ..Default::default()
        }),
        "`n_elements` (37) must be a multiple of `elements_per_subsurface` (10)"
    );
    assert_eq!(
        err(ChannelParams {
            rician_bs_ris: -1.0,
            ..Default::default()
        }),
        "`rician_bs_ris` (-1) must not be negative"
    );
    assert_eq!(
        err(ChannelParams {
            path_loss_1m_db: f64::NAN,
            ..Default::default()
        }),
        "`path_loss_1m_db` (NaN) must be finite"
    );
    assert_eq!(
        err(ChannelParams {
            m_antennas: 0,
            ..Default::default()
        }),
        "`m_antennas` (0) must be at least 1"
    );

    let model = ChannelModel::new(ChannelParams::default()).unwrap();
    let mut ws = ChannelWorkspace::new(&model, 4, 1);
    let mut rng = channel_rng(0);
    let good = [pose(60.0, 60.0, EulerAngles::LEVEL)];
    // The message of one refused draw.
    let mut refused = |aris: &[ArisPose], users_m: &[Vec3], phases: &[f64]| {
        let e = ws.draw(&model, aris, users_m, phases, RisMount::Tilted, &mut rng);
        e.unwrap_err().to_string()
    };
    let mut nan_user = users();
    nan_user[2].y = f64::NAN;
    let on_top = [Vec3::new(60.0, 60.0, 100.0)];
    let nan_pitch = [pose(60.0, 60.0, EulerAngles::new(0.0, f64::NAN, 0.0))];
    for (aris, users_m, phases, message) in [
        (
            &good[..],
            &users()[..],
            &[0.0; 3][..],
            "`phases_rad` has length 3, expected 4",
        ),
        (
            &good,
            &users(),
            &[0.0, f64::INFINITY, 0.0, 0.0],
            "`phases_rad` (inf) must be finite",
        ),
        (
            &good,
            &nan_user,
            &[0.0; 4],
            "`users_m[2]` has a coordinate NaN; positions must be finite",
        ),
        (
            &good,
            &on_top,
            &[0.0; 4],
            "`users_m[0]` is at distance 0 from the ARIS; directions are undefined",
        ),
        (&nan_pitch, &users(), &[0.0; 4], "`pitch_rad` (NaN) must be finite"),
    ] {
        assert_eq!(refused(aris, users_m, phases), message);
    }
    assert!(ws.draw(&model, &[], &users(), &[], RisMount::Tilted, &mut rng).is_err());
    assert!(
        ws.draw(&model, &good, &[], &[0.0; 4], RisMount::Tilted, &mut rng)
            .is_err()
    );
    let mut fresh = ChannelWorkspace::new(&model, 4, 1);
    assert_eq!(
        fresh.cascade(&model, &[0.0; 4]).unwrap_err().to_string(),
        "no channel has been realized yet: call `realize` before `cascade`"
    );
    // A model with other sub-surfaces than the realized one is refused, not indexed out of range.
    let other = ChannelModel::new(ChannelParams {
        elements_per_subsurface: 5,
        ..Default::default()
    })
    .unwrap();
    ws.realize(&model, &good, &users(), RisMount::Tilted, &mut rng).unwrap();
    assert!(matches!(
        ws.cascade(&other, &[0.0; 8]),
        Err(ChannelError::ModelMismatch)
    ));
    // Re-realizing with the other model resizes the workspace and then works.
    ws.realize(&other, &good, &users(), RisMount::Tilted, &mut rng).unwrap();
    assert_eq!(ws.cascade(&other, &[0.0; 8]).unwrap().v.shape(), (4, 8));
}

/// The physics finding the figures rest on (issue 21, docs/model.md section 6): under pure
/// line of sight on the BS–RIS link the cascaded channel V = diag(g_k h_kᴴ Θ a_R) a_Bᴴ has rank
/// 1 whatever the phases, so zero forcing serves one user; with the paper's Rician factor
/// (10) the fading gives V the rank that zero forcing needs to separate the users, which is
/// why a phase design that sees the slot's fading gains so much over one that does not.
#[test]
fn pure_line_of_sight_leaves_the_cascaded_channel_rank_one() {
    let singular_ratio = |rician: f64, seed: u64, phases: &[f64]| {
        let params = ChannelParams {
            rician_bs_ris: rician,
            ..Default::default()
        };
        let model = ChannelModel::new(params).unwrap();
        let mut ws = ChannelWorkspace::new(&model, 4, 1);
        let p = pose(60.0, 40.0, EulerAngles::new(0.1, -0.2, 1.0));
        ws.realize(&model, &[p], &users(), RisMount::Tilted, &mut channel_rng(seed))
            .unwrap();
        let v = ws.cascade(&model, phases).unwrap().v.clone();
        let s = v.singular_values();
        let mut s: Vec<f64> = s.iter().copied().collect();
        s.sort_by(|a, b| b.total_cmp(a));
        (s[1] / s[0], v)
    };
    let phases: [[f64; 4]; 3] = [[0.0; 4], [0.3, 2.0, 4.1, 5.5], [3.1, 1.0, 0.2, 2.6]];
    for (seed, ph) in phases.iter().enumerate() {
        let (los, v) = singular_ratio(1e14, seed as u64, ph);
        assert!(los < 1e-6, "pure LoS: σ2/σ1 = {los}");
        // Zero forcing on a rank-1 channel keeps one user.
        let mut zf = aris_beamforming::ZfWorkspace::new(aris_beamforming::ZfOptions::default());
        let rates = zf.solve(&v, &[true; 4], 1e-13, 20.0).unwrap().rates.clone();
        assert_eq!(rates.iter().filter(|&&r| r > 0.0).count(), 1, "{rates:?}");
        let (faded, _) = singular_ratio(10.0, seed as u64, ph);
        assert!(faded > 0.05, "Rician factor 10: σ2/σ1 = {faded}");
    }
}
