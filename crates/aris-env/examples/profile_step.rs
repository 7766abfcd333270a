//! A fixed workload for profilers: 40 episodes (2400 steps) of the paper scenario with a
//! wiggling action. `valgrind --tool=callgrind target/release/examples/profile_step [LEVER]
//! [EPISODES]`, where LEVER is `paper` (default), `safe-layer`, `energy-margin`, `shaping`,
//! `absolute` or `hybrid` (the `[mdp]` keys of docs/rl.md): the difference in instructions to
//! `paper`, over the steps, is the lever's cost per step (run with EPISODES = 0 to subtract
//! the set-up, which for `shaping` includes its hover-rate map).
use aris_env::{ActionLayer, ArisEnv, AttitudeAction, EnergyObservation, EnvConfig, PhaseDesign};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lever = args.get(1).map_or("paper", String::as_str);
    let episodes: u64 = args.get(2).map_or(40, |n| n.parse().expect("EPISODES is a number"));
    let mut config = EnvConfig::default();
    let m = &mut config.mdp;
    match lever {
        "paper" => {}
        "safe-layer" => m.action_layer = ActionLayer::Safe,
        "energy-margin" => m.energy_observation = EnergyObservation::Margin,
        "shaping" => m.shaping_slots = 10.0,
        "absolute" => m.attitude_action = AttitudeAction::Absolute,
        "hybrid" => m.phases = PhaseDesign::Optimized,
        other => panic!("unknown lever `{other}`"),
    }
    let mut env = ArisEnv::new(config).expect("valid config");
    let mut action = vec![0.0; env.action_dim()];
    let mut total = 0.0;
    for episode in 0..episodes {
        env.reset(Some(episode));
        for l in 0..env.episode_slots() {
            for (i, a) in action.iter_mut().enumerate() {
                *a = ((l * 7 + i * 3) as f64 * 0.37).sin() * 0.5;
            }
            total += env.step(&action).expect("valid action").reward;
        }
    }
    println!("checksum {total}");
}
