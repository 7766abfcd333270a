//! The four physics crates together: fly an episode slot by slot as the environment will,
//! and check the paper's check values and the invariants that span crates.

use approx::assert_relative_eq;
use aris_beamforming::{ZfOptions, ZfWorkspace, sum_rate};
use aris_channel::{ArisPose, ChannelModel, ChannelParams, ChannelWorkspace, RisMount, channel_rng};
use aris_dynamics::{EulerAngles, FlightState, SlotDynamics, Vec3};
use aris_energy::{EnergyBudget, PowerModel};

fn users() -> Vec<Vec3> {
    vec![
        Vec3::new(30.0, 120.0, 0.0),
        Vec3::new(75.0, 40.0, 0.0),
        Vec3::new(130.0, 130.0, 0.0),
        Vec3::new(140.0, 20.0, 0.0),
    ]
}

/// Flies 60 slots with a fixed attitude change per slot; returns (energy J, Σ sum-rate).
fn fly(delta: EulerAngles, mount: RisMount, seed: u64) -> (f64, f64, Vec<f64>) {
    let dynamics = SlotDynamics::paper_default();
    let power = PowerModel::paper_default();
    let model = ChannelModel::new(ChannelParams {
        m_antennas: 4,
        ..Default::default()
    })
    .unwrap();
    let mut budget = EnergyBudget::new(9000.0).unwrap();
    let mut state = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
    let mut ws = ChannelWorkspace::new(&model, 4, 1);
    let mut zf = ZfWorkspace::new(ZfOptions::default());
    let mut rng = channel_rng(seed);
    let mut total = 0.0;
    let mut rates = Vec::new();
    for _ in 0..60 {
        state = dynamics.step(&state, &delta).unwrap().state;
        budget
            .consume(power.flight_power_w(&state.attitude).unwrap(), dynamics.slot_s())
            .unwrap();
        let ch = ws
            .draw(
                &model,
                &[ArisPose::from(&state)],
                &users(),
                &[0.0, 1.5, 3.0, 4.5],
                mount,
                &mut rng,
            )
            .unwrap();
        let sol = zf.solve(&ch.v, &ch.covered, 1e-12, 20.0).unwrap();
        // The rate of the ZF precoder by (28) equals the reported sum.
        assert_relative_eq!(
            sum_rate(&ch.v, &sol.w, 1e-12).unwrap(),
            sol.sum_rate,
            max_relative = 1e-6
        );
        total += sol.sum_rate;
        rates.push(sol.sum_rate);
    }
    (budget.used_j(), total, rates)
}

#[test]
fn hover_episode_costs_the_check_value() {
    let (energy, total, _) = fly(EulerAngles::LEVEL, RisMount::Tilted, 1);
    assert_relative_eq!(energy, 8234.0, epsilon = 1.0);
    assert!(total.is_finite() && total > 0.0);
}

#[test]
fn tilted_flight_costs_more_and_level_mount_differs() {
    let (hover, _, _) = fly(EulerAngles::LEVEL, RisMount::Tilted, 1);
    let tilt = EulerAngles::new(0.02, 0.03, 0.0);
    let (tilted, _, tilted_rates) = fly(tilt, RisMount::Tilted, 1);
    let (_, _, level_rates) = fly(tilt, RisMount::Level, 1);
    assert!(tilted > hover);
    // Same fading seed, same trajectory: the only difference is the RIS tilt.
    assert!(tilted_rates.iter().zip(&level_rates).any(|(a, b)| a != b));
    // Same seed, same everything.
    let (again, _, again_rates) = fly(tilt, RisMount::Tilted, 1);
    assert_eq!(again.to_bits(), tilted.to_bits());
    assert_eq!(again_rates, tilted_rates);
}

#[test]
fn a_fully_blocked_slot_has_zero_sum_rate() {
    // Pitched far over at the region's edge, the RIS faces away from the BS: no user is served.
    let model = ChannelModel::new(ChannelParams::default()).unwrap();
    let pose = ArisPose {
        position_m: Vec3::new(0.0, 100.0, 100.0),
        attitude: EulerAngles::new(0.0, 1.2, 0.0),
    };
    let mut ws = ChannelWorkspace::new(&model, 4, 1);
    let ch = ws
        .draw(
            &model,
            &[pose],
            &users(),
            &[0.0; 4],
            RisMount::Tilted,
            &mut channel_rng(3),
        )
        .unwrap();
    assert!(ch.cos_bs[0] <= 0.0, "the geometry must put the BS behind the RIS");
    assert!(ch.covered.iter().all(|c| !c));
    let sol = aris_beamforming::zf_water_filling(&ch.v, &ch.covered, 1e-12, 20.0).unwrap();
    assert_eq!(sol.sum_rate, 0.0);
    assert!(sol.rates.iter().all(|r| *r == 0.0));
}
