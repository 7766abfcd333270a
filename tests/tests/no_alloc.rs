//! The hot path of a slot (channel draw, cascade, zero forcing, water-filling) allocates
//! nothing after warm-up, and an environment allocates what its configuration's memory
//! estimate says. A counting global allocator checks both; counts are per thread so that the
//! test harness's own threads do not interfere.

// A global allocator is an `unsafe` trait; this test file is the one place that needs it.
#![allow(unsafe_code)]

use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_channel::{ArisPose, ChannelModel, ChannelParams, ChannelWorkspace, DirectLink, RisMount, channel_rng};
use aris_dynamics::{EulerAngles, FlightState, SlotDynamics, Vec3};
use aris_energy::{EnergyBudget, PowerModel};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Bytes held now and the most held at once, by this thread's allocations.
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn held(change: isize) {
    let live = LIVE.with(|l| {
        l.set(l.get() + change);
        l.get()
    });
    PEAK.with(|p| p.set(p.get().max(live)));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        held(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        held(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        held(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn an_environment_step_allocates_nothing() {
    use aris_env::{ArisEnv, EnvConfig, EnvRole, PhaseDesign, Scheme};
    for (scheme, design, n_aris, eps) in [
        (Scheme::Proposed, PhaseDesign::Learned, 1, 0.0),
        (Scheme::Proposed, PhaseDesign::Random, 2, 2.0),
        (Scheme::Proposed, PhaseDesign::Optimized, 1, 0.0),
        (Scheme::IgnoreTilt, PhaseDesign::Optimized, 1, 0.0),
    ] {
        let mut cfg = EnvConfig::default();
        cfg.scheme.name = scheme;
        cfg.mdp.phases = design;
        cfg.scheme.n_aris = n_aris;
        cfg.scheme.position_error_std_m = eps;
        // Evaluated, ignore-tilt's search designs on a second (level-RIS) channel.
        let mut env = ArisEnv::with_role(cfg, EnvRole::Evaluate).unwrap();
        let action = vec![0.3; env.action_dim()];
        env.reset(Some(1));
        env.step(&action).unwrap(); // warm-up
        let before = allocations();
        let mut total = 0.0;
        for _ in 1..60 {
            total += env.step(&action).unwrap().reward;
        }
        env.reset(None);
        total += env.step(&action).unwrap().reward;
        assert_eq!(
            allocations() - before,
            0,
            "{scheme}, {design} phases, {n_aris} ARIS: step or reset allocated"
        );
        assert!(total.is_finite());
    }
}

#[test]
fn a_slot_allocates_nothing_after_warm_up() {
    for (n_aris, direct) in [(1, DirectLink::Blocked), (2, DirectLink::RAYLEIGH_BLOCKED)] {
        let model = ChannelModel::new(ChannelParams {
            direct_link: direct,
            ..Default::default()
        })
        .unwrap();
        let dynamics = SlotDynamics::paper_default();
        let power = PowerModel::paper_default();
        let mut budget = EnergyBudget::new(9000.0).unwrap();
        let users: Vec<Vec3> = (0..8)
            .map(|k| Vec3::new(15.0 * k as f64 + 5.0, 140.0 - 16.0 * k as f64, 0.0))
            .collect();
        let mut states: Vec<FlightState> = (0..n_aris)
            .map(|i| FlightState::at_rest(Vec3::new(20.0 + 30.0 * i as f64, 20.0, 100.0)))
            .collect();
        let mut poses = vec![
            ArisPose {
                position_m: Vec3::zeros(),
                attitude: EulerAngles::LEVEL
            };
            n_aris
        ];
        let phases: Vec<f64> = (0..4 * n_aris).map(|i| i as f64).collect();
        let mut ws = ChannelWorkspace::new(&model, users.len(), n_aris);
        let mut zf = ZfWorkspace::new(ZfOptions::default());
        let mut rng = channel_rng(1);
        let mut total = 0.0;
        let mut slot = |states: &mut Vec<FlightState>, l: usize| {
            for (s, pose) in states.iter_mut().zip(poses.iter_mut()) {
                let delta = EulerAngles::new(0.05 * (l as f64).sin(), 0.1 * (l as f64 * 0.3).cos(), 0.05);
                let out = dynamics.step(s, &delta).unwrap();
                *s = out.state;
                budget
                    .consume(power.flight_power_w(&s.attitude).unwrap(), dynamics.slot_s())
                    .unwrap();
                *pose = ArisPose::from(&*s);
            }
            let ch = ws
                .draw(&model, &poses, &users, &phases, RisMount::Tilted, &mut rng)
                .unwrap();
            total += zf.solve(&ch.v, &ch.covered, 1e-12, 20.0).unwrap().sum_rate;
        };
        slot(&mut states, 0); // warm-up: buffers are sized here
        let before = allocations();
        for l in 1..60 {
            slot(&mut states, l);
        }
        assert_eq!(allocations() - before, 0, "{n_aris} ARIS: the slot loop allocated");
        assert!(total.is_finite() && total > 0.0);
    }
}

/// The configuration's memory estimate (`EnvConfig::memory_estimate`, which refuses a
/// configuration before anything is allocated) holds what an environment of it allocates,
/// built, reset, stepped and phase-searched, within a factor of 1.5 either way, where the
/// sizes dominate.
#[test]
fn an_environment_allocates_what_its_memory_estimate_says() {
    use aris_env::{ArisEnv, EnvConfig, EnvRole, PhaseDesign, Scheme};
    for (scheme, design, n, k, m, n_aris) in [
        (Scheme::Proposed, PhaseDesign::Learned, 8000, 16, 64, 1),
        (Scheme::Proposed, PhaseDesign::Optimized, 400, 64, 128, 1),
        (Scheme::Proposed, PhaseDesign::Fixed, 2000, 32, 64, 2),
        (Scheme::IgnoreTilt, PhaseDesign::Optimized, 4000, 16, 32, 1),
    ] {
        let mut cfg = EnvConfig::default();
        cfg.scheme.name = scheme;
        cfg.mdp.phases = design;
        cfg.scheme.n_aris = n_aris;
        cfg.scenario.n_elements = n;
        cfg.scenario.k_users = k;
        cfg.scenario.m_antennas = m;
        let estimate = cfg.memory_estimate().bytes();
        let base = LIVE.with(Cell::get);
        PEAK.with(|p| p.set(base));
        let mut env = ArisEnv::with_role(cfg, EnvRole::Evaluate).unwrap();
        let action = vec![0.3; env.action_dim()];
        env.reset(Some(1));
        for _ in 0..3 {
            env.step(&action).unwrap();
        }
        // A phase-optimized reference's search, which an environment whose own slots do not
        // search may run (one that does holds its slot terms already).
        if design != PhaseDesign::Optimized {
            let starts: Vec<_> = env.flight_states().iter().map(|s| s.position_m.xy()).collect();
            env.hover_sum_rate(&starts, 1, aris_env::PhaseSearch::default(), 7)
                .unwrap();
        }
        let peak = (PEAK.with(Cell::get) - base) as f64;
        drop(env);
        let ratio = estimate / peak;
        assert!(
            (1.0 / 1.5..=1.5).contains(&ratio),
            "{scheme}, {design} phases, N = {n}, K = {k}, M = {m}, {n_aris} ARIS: estimated {estimate} bytes, allocated {peak} at most ({ratio:.2}x)"
        );
    }
}
