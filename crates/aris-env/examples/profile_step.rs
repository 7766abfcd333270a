//! A fixed workload for profilers: 40 episodes (2400 steps) of the paper scenario with a
//! wiggling action. `valgrind --tool=callgrind target/release/examples/profile_step`.
use aris_env::{ArisEnv, EnvConfig};

fn main() {
    let mut env = ArisEnv::new(EnvConfig::default()).expect("valid config");
    let mut action = vec![0.0; env.action_dim()];
    let mut total = 0.0;
    for episode in 0..40 {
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
