//! Every compiled-in CPU backend trains SAC-PER on the ARIS environment, deterministically
//! from its seed.

use aris_env::{ArisEnv, EnvConfig};
use aris_rl::*;
use std::ops::ControlFlow;

fn run(backend: Backend) -> (Vec<f32>, f64) {
    let cfg = SacConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        buffer_size: 2000,
        learning_starts: 60,
        seed: 4,
        ..SacConfig::default()
    };
    let mut agent = Sac::new(11, 7, cfg, backend).unwrap();
    let mut env = ArisTask::new(ArisEnv::new(EnvConfig::default()).unwrap());
    let mut last = 0.0;
    learn(&mut agent, &mut env, 240, 1, &mut |m| {
        last = m.train.critic_loss;
        ControlFlow::Continue(())
    })
    .unwrap();
    (agent.parameters(), last)
}

#[test]
fn each_backend_trains_and_repeats_itself() {
    let backends = Backend::available();
    assert!(backends.len() >= 2, "CI builds both flex and ndarray: {backends:?}");
    for b in backends {
        let (p1, loss) = run(b);
        let (p2, _) = run(b);
        assert!(loss.is_finite() && loss > 0.0, "{}: critic loss {loss}", b.name());
        assert!(p1.iter().all(|x| x.is_finite()));
        assert_eq!(p1, p2, "{}: the same seed must give the same parameters", b.name());
        assert_eq!(b.name().parse::<Backend>().unwrap(), b);
    }
    assert!("wgpu".parse::<Backend>().unwrap_err().contains("available"));
}

#[test]
fn the_aris_env_runs_behind_burns_environment_trait() {
    use burn::rl::Environment;
    let mut env = BurnArisEnv::new(ArisEnv::new(EnvConfig::default()).unwrap(), 1);
    let r = env.step(vec![0.1; 7]);
    assert!(r.reward > 0.0 && !r.done);
}
