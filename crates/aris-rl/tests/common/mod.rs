//! Helpers shared by the learning tests.

use aris_rl::*;

#[allow(dead_code)]
/// The normalized score (R - R_random) / (R_best - R_random) of a deterministic policy on 20
/// evaluation episodes of the point task.
pub fn point_score(agent: &mut dyn Population) -> f64 {
    let mut env = PointTarget::new(0);
    let (mut best, mut random, mut got) = (0.0, 0.0, 0.0);
    let mut obs = [0.0f32; 2];
    for e in 0..20u64 {
        env.reset(Some(10_000 + e), &mut obs);
        best += PointTarget::best_return(env.position());
        // A uniform random policy's expected return, estimated on the same start.
        let mut probe = env.clone();
        let mut rng_obs = obs;
        for k in 0..10 {
            let a = [
                ((k * 37 + e as usize * 11) as f32 * 0.61).sin(),
                ((k * 53 + e as usize * 7) as f32 * 0.37).cos(),
            ];
            random += probe.step(&a, &mut rng_obs).unwrap().reward;
        }
        let mut action = [0.0f32; 2];
        loop {
            agent.act(&obs, true, &mut action).unwrap();
            let s = env.step(&action, &mut obs).unwrap();
            got += s.reward;
            if s.truncated {
                break;
            }
        }
    }
    (got - random) / (best - random)
}

/// FNV-1a over the bits of every value: a stable 64-bit fingerprint of parameters.
#[allow(dead_code)]
pub fn fingerprint(values: &[f32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The size of a small test learner: two hidden layers of `width`, minibatch, replay buffer
/// and warm-up steps.
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)]
pub struct Size {
    pub width: usize,
    pub batch: usize,
    pub buffer: usize,
    pub starts: u64,
}

/// 32×32, batch 32, a buffer of 1000 and 100 warm-up steps: short exact-comparison runs.
#[allow(dead_code)]
pub const SMALL: Size = Size {
    width: 32,
    batch: 32,
    buffer: 1000,
    starts: 100,
};

/// `$config`'s defaults at a [`Size`] and seed (SAC and DDPG share these fields).
macro_rules! sized {
    ($config:ident, $size:expr, $seed:expr) => {{
        let s: Size = $size;
        $config {
            hidden: vec![s.width; 2],
            batch_size: s.batch,
            buffer_size: s.buffer,
            learning_starts: s.starts,
            seed: $seed,
            ..$config::default()
        }
    }};
}

/// SAC's defaults at `size` and `seed`.
#[allow(dead_code)]
pub fn sac_of(size: Size, seed: u64) -> SacConfig {
    sized!(SacConfig, size, seed)
}

/// DDPG's defaults at `size` and `seed`.
#[allow(dead_code)]
pub fn ddpg_of(size: Size, seed: u64) -> DdpgConfig {
    sized!(DdpgConfig, size, seed)
}

/// PPO's defaults with two hidden layers of `width`, rollouts of `n_steps`, minibatch `batch`,
/// `epochs` passes and `seed`.
#[allow(dead_code)]
pub fn ppo_of(width: usize, n_steps: usize, batch: usize, epochs: usize, seed: u64) -> PpoConfig {
    PpoConfig {
        hidden: vec![width; 2],
        n_steps,
        batch_size: batch,
        n_epochs: epochs,
        seed,
        ..PpoConfig::default()
    }
}

/// A small SAC ([`SMALL`]) for short exact-comparison runs.
#[allow(dead_code)]
pub fn small_sac(replay: ReplayKind, noise_correlation: f64, seed: u64) -> SacConfig {
    SacConfig {
        noise_correlation,
        replay,
        ..sac_of(SMALL, seed)
    }
}

/// A small DDPG ([`SMALL`]); `td3` switches on TD3's remedies, otherwise the pre-activation
/// penalty is on.
#[allow(dead_code)]
pub fn small_ddpg(td3: bool, seed: u64) -> DdpgConfig {
    let config = DdpgConfig {
        preactivation_penalty: if td3 { 0.0 } else { 3.0 },
        ..ddpg_of(SMALL, seed)
    };
    with_td3(config, td3)
}

/// Trains `agent` for `steps` on the point task of `task_seed` (learner seed `learn_seed`) and
/// asserts that its normalized score ([`point_score`]) reaches 0.8.
#[allow(dead_code)]
pub fn assert_steers(name: &str, agent: &mut dyn Population, task_seed: u64, steps: u64, learn_seed: u64) {
    learn(agent, &mut PointTarget::new(task_seed), steps, learn_seed, &mut |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    let score = point_score(agent);
    eprintln!("{name}: normalized score {score:.3} after {steps} steps");
    assert!(
        score >= 0.8,
        "{name}: normalized score {score:.3} after {steps} steps (need 0.8)"
    );
}

/// `config` with TD3's remedies (twin critics, target smoothing 0.2, actor updates every
/// second step) when `td3`, as DDPG otherwise.
#[allow(dead_code)]
pub fn with_td3(config: DdpgConfig, td3: bool) -> DdpgConfig {
    DdpgConfig {
        twin_critics: td3,
        target_noise_std: if td3 { 0.2 } else { 0.0 },
        policy_delay: if td3 { 2 } else { 1 },
        ..config
    }
}

/// The environment of the golden fixture and the population profile: the paper's, with the
/// recipe's flight settings (tilt limits 0.33 rad, fixed phases, the safe layer without region
/// keeping).
#[allow(dead_code)]
pub fn recipe_flight_env() -> aris_env::EnvConfig {
    let mut cfg = aris_env::EnvConfig::default();
    cfg.uav.max_roll_rad = 0.33;
    cfg.uav.max_pitch_rad = 0.33;
    cfg.mdp.phases = aris_env::PhaseDesign::Fixed;
    cfg.mdp.action_layer = aris_env::ActionLayer::Safe;
    cfg.mdp.keep_region = false;
    cfg
}

/// The point task with its episode seeds shifted by `seed_offset` (another fading stream for
/// the same agent seed) and `edit` applied to each step's outcome, given the steps taken.
#[allow(dead_code)]
pub struct Altered<F> {
    pub task: PointTarget,
    pub seed_offset: u64,
    pub steps: u64,
    pub edit: F,
}

#[allow(dead_code)]
impl<F: FnMut(u64, &mut StepOutcome)> Altered<F> {
    pub fn new(task_seed: u64, seed_offset: u64, edit: F) -> Self {
        Self {
            task: PointTarget::new(task_seed),
            seed_offset,
            steps: 0,
            edit,
        }
    }
}

impl<F: FnMut(u64, &mut StepOutcome)> ContinuousEnv for Altered<F> {
    type Info = ();
    fn episode_info(&self) {}
    fn observation_dim(&self) -> usize {
        self.task.observation_dim()
    }
    fn action_dim(&self) -> usize {
        self.task.action_dim()
    }
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        self.task.reset(seed.map(|s| s + self.seed_offset), obs)
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, RlError> {
        self.steps += 1;
        let mut s = self.task.step(action, obs)?;
        (self.edit)(self.steps, &mut s);
        Ok(s)
    }
}

/// The environment variable that makes a golden test compare with another kernel path's
/// fixture than this machine's (a path with no fixture takes the fallback): how the fallback
/// is run on a machine that has a fixture.
#[allow(dead_code)]
pub const KERNEL_PATH_OVERRIDE: &str = "ARIS_GOLDEN_KERNEL_PATH";

/// The kernel path whose fixture a golden test compares with: [`KERNEL_PATH_OVERRIDE`] when
/// set, else this machine's (`aris_rl::kernel_path()`).
#[allow(dead_code)]
pub fn fixture_kernel_path() -> String {
    std::env::var(KERNEL_PATH_OVERRIDE).unwrap_or_else(|_| kernel_path().to_string())
}

/// What a golden comparison found.
#[allow(dead_code)]
#[derive(Debug, PartialEq, Eq)]
pub enum Golden {
    /// The fixture of the path exists and equals what was computed.
    Matched,
    /// `ARIS_BLESS_GOLDEN` is set: the fixture of the path was (re)written.
    Blessed,
    /// No fixture exists for the path: nothing was compared (the caller checks what holds on
    /// every path instead).
    NoFixture,
}

/// Compares `got` (one `name fingerprint` line per run) with the fixture
/// `tests/fixtures/{stem}.{path}.txt`, whose `#` lines are its header (the kernel path and how
/// it was written). Fails when the fixture exists and differs; with `ARIS_BLESS_GOLDEN` set
/// it writes the fixture instead; without a fixture it says so and returns
/// [`Golden::NoFixture`].
#[allow(dead_code)]
pub fn golden(stem: &str, path: &str, got: &str) -> Golden {
    let file = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(format!("{stem}.{path}.txt"));
    if std::env::var_os("ARIS_BLESS_GOLDEN").is_some() {
        let cpu = aris_rl::kernels::cpu_model();
        let header = format!(
            "# kernel path: {path}\n# written by `ARIS_BLESS_GOLDEN=1 cargo test -p aris-rl --test {}` on a machine of this path ({cpu})\n",
            stem.replace('-', "_")
        );
        std::fs::write(&file, header + got).unwrap();
        return Golden::Blessed;
    }
    let Ok(text) = std::fs::read_to_string(&file) else {
        eprintln!(
            "no {stem} fixture for kernel path {path} ({} is absent): checking only what holds on every path",
            file.display()
        );
        return Golden::NoFixture;
    };
    let header = format!("# kernel path: {path}\n");
    assert!(
        text.starts_with(&header),
        "{} does not open with `{}`",
        file.display(),
        header.trim()
    );
    let want: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        got,
        want,
        "a learner no longer trains on kernel path {path} as it did when {} was written",
        file.display()
    );
    Golden::Matched
}

/// What holds on every kernel path: the same computation, run again in this process, gives
/// the bits it gave the first time.
#[allow(dead_code)]
pub fn check_everywhere(first: &str, again: &str) {
    assert_eq!(
        first, again,
        "the same runs, trained twice in one process, ended with other bits"
    );
}

/// [`golden`] for the fingerprints `compute` gives on kernel path `path`; without a fixture of
/// the path, the fallback: `compute` run a second time must give the same fingerprints
/// ([`check_everywhere`]).
#[allow(dead_code)]
pub fn golden_or_twice(stem: &str, path: &str, compute: impl Fn() -> String) -> Golden {
    let got = compute();
    let found = golden(stem, path, &got);
    if found == Golden::NoFixture {
        check_everywhere(&got, &compute());
    }
    found
}

/// The fixture kernel paths that exist for `stem` (the `{stem}.{path}.txt` files).
#[allow(dead_code)]
pub fn fixture_paths(stem: &str) -> Vec<String> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().ok()?;
            Some(
                name.strip_prefix(&format!("{stem}."))?
                    .strip_suffix(".txt")?
                    .to_string(),
            )
        })
        .collect();
    out.sort();
    out
}
