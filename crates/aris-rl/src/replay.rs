//! Replay buffers: uniform, and prioritized on a [`SumTree`] (spec section 11, PER).
//!
//! Both share one ring storage and one [`Batch`] type, so SAC with uniform replay and SAC-PER
//! are the same agent code with a different [`Replay`].

use crate::sumtree::SumTree;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A sampled minibatch, stored flat (row-major) for one copy into tensors. Buffers are reused.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Rows sampled.
    pub size: usize,
    /// Observations, `size × obs_dim`.
    pub obs: Vec<f32>,
    /// Actions, `size × act_dim`.
    pub actions: Vec<f32>,
    /// Rewards, `size`.
    pub rewards: Vec<f32>,
    /// Next observations, `size × obs_dim`.
    pub next_obs: Vec<f32>,
    /// 1.0 where the episode terminated at this transition (no bootstrap), else 0.0.
    /// Truncation (time limit) is not termination: it still bootstraps.
    pub dones: Vec<f32>,
    /// Importance-sampling weights (all 1 for uniform replay).
    pub weights: Vec<f32>,
    /// Buffer indices of the rows (for priority updates).
    pub indices: Vec<usize>,
}

impl Batch {
    /// `parts` one after the other (a population's minibatches, in member order), reusing this
    /// batch's buffers. `indices` is left empty: each part's index into its own buffer means
    /// nothing in the stack (priorities are updated from the parts).
    pub(crate) fn stack<'a>(&mut self, parts: impl IntoIterator<Item = &'a Batch>) {
        self.size = 0;
        for v in [
            &mut self.obs,
            &mut self.actions,
            &mut self.rewards,
            &mut self.next_obs,
            &mut self.dones,
            &mut self.weights,
        ] {
            v.clear();
        }
        self.indices.clear();
        for b in parts {
            self.size += b.size;
            self.obs.extend_from_slice(&b.obs);
            self.actions.extend_from_slice(&b.actions);
            self.rewards.extend_from_slice(&b.rewards);
            self.next_obs.extend_from_slice(&b.next_obs);
            self.dones.extend_from_slice(&b.dones);
            self.weights.extend_from_slice(&b.weights);
        }
    }
}

/// Ring storage of transitions, one contiguous row per transition
/// (`obs | action | reward | next_obs | done`), so that gathering a random row touches two or
/// three cache lines instead of one per field.
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    capacity: usize,
    obs_dim: usize,
    act_dim: usize,
    len: usize,
    next: usize,
    rows: Vec<f32>,
}

impl Storage {
    /// Room for `capacity` transitions of the given dimensions.
    pub fn new(capacity: usize, obs_dim: usize, act_dim: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            capacity,
            obs_dim,
            act_dim,
            len: 0,
            next: 0,
            rows: vec![0.0; capacity * Self::stride_of(obs_dim, act_dim)],
        }
    }

    fn stride_of(obs_dim: usize, act_dim: usize) -> usize {
        2 * obs_dim + act_dim + 2
    }

    /// Stores a transition, overwriting the oldest when full; returns its index.
    pub fn push(&mut self, obs: &[f32], action: &[f32], reward: f32, next_obs: &[f32], terminated: bool) -> usize {
        let i = self.next;
        let (o, a) = (self.obs_dim, self.act_dim);
        let stride = Self::stride_of(o, a);
        let row = &mut self.rows[i * stride..(i + 1) * stride];
        row[..o].copy_from_slice(obs);
        row[o..o + a].copy_from_slice(action);
        row[o + a] = reward;
        row[o + a + 1..2 * o + a + 1].copy_from_slice(next_obs);
        row[2 * o + a + 1] = if terminated { 1.0 } else { 0.0 };
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        i
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    fn gather(&self, batch: &mut Batch) {
        let (o, a, n) = (self.obs_dim, self.act_dim, batch.indices.len());
        batch.size = n;
        batch.obs.resize(n * o, 0.0);
        batch.actions.resize(n * a, 0.0);
        batch.rewards.resize(n, 0.0);
        batch.next_obs.resize(n * o, 0.0);
        batch.dones.resize(n, 0.0);
        let stride = Self::stride_of(o, a);
        for (r, &i) in batch.indices.iter().enumerate() {
            let row = &self.rows[i * stride..(i + 1) * stride];
            batch.obs[r * o..(r + 1) * o].copy_from_slice(&row[..o]);
            batch.actions[r * a..(r + 1) * a].copy_from_slice(&row[o..o + a]);
            batch.rewards[r] = row[o + a];
            batch.next_obs[r * o..(r + 1) * o].copy_from_slice(&row[o + a + 1..2 * o + a + 1]);
            batch.dones[r] = row[2 * o + a + 1];
        }
    }
}

/// Settings of prioritized replay (spec section 11).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerConfig {
    /// β_1, priority exponent: P(i) = p_i^β1 / Σ p^β1.
    pub beta1: f64,
    /// β_2 at the start of training (importance-sampling exponent).
    pub beta2_start: f64,
    /// β_2 at the end of its schedule.
    pub beta2_end: f64,
    /// Sampling steps over which β_2 goes linearly from start to end.
    pub beta2_steps: u64,
    /// ε added to |δ|.
    pub epsilon: f64,
    /// The TD error at which a priority stops growing: p = min(|δ|, clip) + ε. Infinite (the
    /// default, the paper's (52)) does not clip. A clip keeps a few large errors (a penalty's
    /// slots) from drawing most of each minibatch and from raising every new transition's
    /// priority (the max seen) for the rest of training.
    #[serde(skip_serializing_if = "unclipped")]
    pub priority_clip: f64,
}

/// Whether a priority clip is off (so the key of a run without one is unchanged).
fn unclipped(clip: &f64) -> bool {
    clip.is_infinite()
}

impl PerConfig {
    /// Checks the settings, naming the field and its value.
    pub fn validate(&self) -> Result<(), crate::RlError> {
        let c = self.priority_clip;
        crate::error::ensure(c > 0.0, "priority_clip", c, "must be positive (inf: no clip)")
    }
}

impl Default for PerConfig {
    fn default() -> Self {
        Self {
            beta1: 0.6,
            beta2_start: 0.4,
            beta2_end: 1.0,
            beta2_steps: 100_000,
            epsilon: 1e-6,
            priority_clip: f64::INFINITY,
        }
    }
}

/// A replay buffer: uniform or prioritized.
#[derive(Debug, Clone, PartialEq)]
pub enum Replay {
    /// Uniform sampling.
    Uniform(Storage),
    /// Prioritized sampling on a sum tree.
    Prioritized(Prioritized),
}

/// Prioritized replay: storage, a sum tree of p^β1, the max priority for new transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct Prioritized {
    /// The transitions.
    pub storage: Storage,
    /// Priorities p_i^β1 of the stored transitions.
    pub tree: SumTree,
    /// The largest raw priority p seen (new transitions get it, so each is sampled soon).
    pub max_priority: f64,
    /// Settings.
    pub config: PerConfig,
    /// Sampling steps taken (drives the β_2 schedule).
    pub steps: u64,
    /// Reused per-row weights of the last sample.
    pub(crate) scratch: Vec<f64>,
}

impl Replay {
    /// A uniform buffer.
    pub fn uniform(capacity: usize, obs_dim: usize, act_dim: usize) -> Self {
        Replay::Uniform(Storage::new(capacity, obs_dim, act_dim))
    }

    /// A prioritized buffer.
    pub fn prioritized(capacity: usize, obs_dim: usize, act_dim: usize, config: PerConfig) -> Self {
        let storage = Storage::new(capacity, obs_dim, act_dim);
        let tree = SumTree::new(storage.capacity());
        Replay::Prioritized(Prioritized {
            storage,
            tree,
            max_priority: 1.0,
            config,
            steps: 0,
            scratch: Vec::new(),
        })
    }

    /// The storage.
    pub fn storage(&self) -> &Storage {
        match self {
            Replay::Uniform(s) => s,
            Replay::Prioritized(p) => &p.storage,
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.storage().len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.storage().is_empty()
    }

    /// Stores a transition (a prioritized buffer gives it the current max priority).
    pub fn push(&mut self, obs: &[f32], action: &[f32], reward: f32, next_obs: &[f32], terminated: bool) {
        match self {
            Replay::Uniform(s) => {
                s.push(obs, action, reward, next_obs, terminated);
            }
            Replay::Prioritized(p) => {
                let i = p.storage.push(obs, action, reward, next_obs, terminated);
                p.tree.set(i, p.max_priority.powf(p.config.beta1));
            }
        }
    }

    /// Samples `size` transitions into `batch` (reusing its buffers). Uniform: with
    /// replacement, weights 1. Prioritized: stratified over the sum tree, weights
    /// `(N P(i))^{-β2} / max_batch w`, β2 annealed per call.
    pub fn sample(&mut self, size: usize, rng: &mut ChaCha8Rng, batch: &mut Batch) {
        batch.indices.resize(size, 0);
        batch.weights.resize(size, 1.0);
        match self {
            Replay::Uniform(s) => {
                let n = s.len().max(1);
                for i in batch.indices.iter_mut() {
                    *i = rng.random_range(0..n);
                }
                batch.weights.fill(1.0);
                s.gather(batch);
            }
            Replay::Prioritized(p) => {
                p.tree.sample_stratified(&mut batch.indices, || rng.random::<f64>());
                let c = &p.config;
                let frac = (p.steps as f64 / c.beta2_steps.max(1) as f64).min(1.0);
                let beta2 = c.beta2_start + frac * (c.beta2_end - c.beta2_start);
                p.steps += 1;
                let (total, n) = (p.tree.total(), p.storage.len() as f64);
                // (N P(i))^{-β2} once per row in f64, then normalized by the batch's largest, so
                // that the largest weight is exactly 1.
                p.scratch.resize(size, 0.0);
                let mut max_w = 0.0f64;
                for (x, &i) in p.scratch.iter_mut().zip(&batch.indices) {
                    *x = (n * (p.tree.get(i) / total).max(f64::MIN_POSITIVE)).powf(-beta2);
                    max_w = max_w.max(*x);
                }
                for (w, x) in batch.weights.iter_mut().zip(&p.scratch) {
                    *w = (x / max_w) as f32;
                }
                p.storage.gather(batch);
            }
        }
    }

    /// Sets the priorities of sampled rows from their TD errors |δ| (52): p = |δ| + ε.
    /// A uniform buffer ignores this. Non-finite errors are skipped (their priority stays).
    pub fn update_priorities(&mut self, indices: &[usize], td_abs: &[f32]) {
        if let Replay::Prioritized(p) = self {
            for (&i, &d) in indices.iter().zip(td_abs) {
                let d = d as f64;
                if !d.is_finite() {
                    continue;
                }
                let raw = d.abs().min(p.config.priority_clip) + p.config.epsilon;
                p.max_priority = p.max_priority.max(raw);
                p.tree.set(i, raw.powf(p.config.beta1));
            }
        }
    }

    /// The current β_2 (prioritized) or 0.
    pub fn beta2(&self) -> f64 {
        match self {
            Replay::Uniform(_) => 0.0,
            Replay::Prioritized(p) => {
                let c = &p.config;
                let frac = (p.steps as f64 / c.beta2_steps.max(1) as f64).min(1.0);
                c.beta2_start + frac * (c.beta2_end - c.beta2_start)
            }
        }
    }
}

impl Storage {
    pub(crate) fn write(&self, w: &mut crate::checkpoint::Writer) {
        for v in [self.capacity, self.obs_dim, self.act_dim, self.len, self.next] {
            w.u64(v as u64);
        }
        // Only the filled rows: the ring fills from index 0, so rows `len..` are still zero.
        w.f32s(&self.rows[..self.len * Self::stride_of(self.obs_dim, self.act_dim)]);
    }

    pub(crate) fn read(r: &mut crate::checkpoint::Reader) -> Result<Self, crate::RlError> {
        let mut h = [0usize; 5];
        for x in h.iter_mut() {
            *x = r.u64()? as usize;
        }
        let [capacity, obs_dim, act_dim, len, next] = h;
        // The capacity is allocated whole, beyond the stored rows: refuse sizes no buffer has
        // (over 2^31 values, 8 GiB) before allocating.
        const MOST_VALUES: usize = 1 << 31;
        let stride = obs_dim
            .checked_mul(2)
            .and_then(|d| d.checked_add(act_dim))
            .and_then(|d| d.checked_add(2))
            .filter(|&st| capacity.checked_mul(st).is_some_and(|v| v <= MOST_VALUES));
        let Some(stride) = stride else {
            return Err(crate::RlError::Checkpoint {
                path: r.path().to_string(),
                message: format!(
                    "corrupted: a replay buffer of capacity {capacity} with {obs_dim} observations and {act_dim} actions"
                ),
            });
        };
        let mut rows = r.f32s()?;
        // Checkpoints hold the filled rows; early ones held the whole capacity (still read).
        if capacity == 0
            || len > capacity
            || next >= capacity
            || (rows.len() != len * stride && rows.len() != capacity * stride)
        {
            return Err(crate::RlError::Checkpoint {
                path: r.path().to_string(),
                message: format!(
                    "replay storage of {} values does not match capacity {capacity}, length {len}, next {next}",
                    rows.len()
                ),
            });
        }
        rows.resize(capacity * stride, 0.0);
        Ok(Self {
            capacity,
            obs_dim,
            act_dim,
            len,
            next,
            rows,
        })
    }
}

impl Replay {
    /// Writes the buffer (transitions, and for PER the priorities, max priority, β_2 steps).
    pub(crate) fn write(&self, w: &mut crate::checkpoint::Writer) {
        match self {
            Replay::Uniform(s) => {
                w.u32(0);
                s.write(w);
            }
            Replay::Prioritized(p) => {
                // Kind 2 appends the clip; an unclipped buffer keeps kind 1, the format before it.
                let clipped = !unclipped(&p.config.priority_clip);
                w.u32(if clipped { 2 } else { 1 });
                p.storage.write(w);
                // Leaves past the filled part are zero.
                let leaves: Vec<f64> = (0..p.storage.len()).map(|i| p.tree.get(i)).collect();
                w.f64s(&leaves);
                w.f64(p.max_priority);
                w.f64(p.config.beta1);
                w.f64(p.config.beta2_start);
                w.f64(p.config.beta2_end);
                w.u64(p.config.beta2_steps);
                w.f64(p.config.epsilon);
                w.u64(p.steps);
                if clipped {
                    w.f64(p.config.priority_clip);
                }
            }
        }
    }

    /// Reads a buffer written by [`Replay::write`].
    pub(crate) fn read(r: &mut crate::checkpoint::Reader) -> Result<Self, crate::RlError> {
        match r.u32()? {
            0 => Ok(Replay::Uniform(Storage::read(r)?)),
            kind @ (1 | 2) => {
                let storage = Storage::read(r)?;
                let leaves = r.f64s()?;
                if leaves.iter().any(|p| !p.is_finite() || *p < 0.0) {
                    return Err(r.fail("corrupted: a replay priority is negative or not finite"));
                }
                let mut tree = SumTree::new(storage.capacity());
                for (i, &p) in leaves.iter().enumerate().take(storage.len()) {
                    tree.set(i, p);
                }
                let max_priority = r.f64()?;
                let mut config = PerConfig {
                    beta1: r.f64()?,
                    beta2_start: r.f64()?,
                    beta2_end: r.f64()?,
                    beta2_steps: r.u64()?,
                    epsilon: r.f64()?,
                    priority_clip: f64::INFINITY,
                };
                let steps = r.u64()?;
                if kind == 2 {
                    config.priority_clip = r.f64()?;
                    if config.validate().is_err() {
                        return Err(r.fail("corrupted: the replay's priority clip is not positive"));
                    }
                }
                Ok(Replay::Prioritized(Prioritized {
                    storage,
                    tree,
                    max_priority,
                    config,
                    steps,
                    scratch: Vec::new(),
                }))
            }
            kind => Err(r.fail(&format!("corrupted: unknown replay kind {kind}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn filled(per: bool, n: usize) -> Replay {
        let mut r = if per {
            Replay::prioritized(100, 2, 1, PerConfig::default())
        } else {
            Replay::uniform(100, 2, 1)
        };
        for i in 0..n {
            let x = i as f32;
            r.push(&[x, -x], &[0.5], x, &[x + 1.0, -x - 1.0], i % 10 == 9);
        }
        r
    }

    #[test]
    fn ring_overwrites_the_oldest_and_batches_gather_rows() {
        let mut r = filled(false, 130);
        assert_eq!(r.len(), 100);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut b = Batch::default();
        r.sample(32, &mut rng, &mut b);
        for row in 0..32 {
            let x = b.obs[row * 2];
            assert!(x >= 30.0, "old transitions are overwritten");
            assert_eq!(b.obs[row * 2 + 1], -x);
            assert_eq!(b.rewards[row], x);
            assert_eq!(b.next_obs[row * 2], x + 1.0);
            assert_eq!(b.dones[row], if x as usize % 10 == 9 { 1.0 } else { 0.0 });
        }
        assert!(b.weights.iter().all(|&w| w == 1.0));
    }

    #[test]
    fn importance_weights_are_in_unit_interval_with_max_one() {
        let mut r = filled(true, 100);
        let idx: Vec<usize> = (0..100).collect();
        let td: Vec<f32> = (0..100).map(|i| (i as f32 * 0.37).sin().abs() * 5.0).collect();
        r.update_priorities(&idx, &td);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut b = Batch::default();
        for _ in 0..50 {
            r.sample(64, &mut rng, &mut b);
            assert!(b.weights.iter().all(|&w| w > 0.0 && w <= 1.0));
            assert!(b.weights.contains(&1.0));
        }
        assert!(r.beta2() > 0.4);
    }

    #[test]
    fn a_priority_clip_bounds_priorities_and_survives_a_checkpoint() {
        let config = PerConfig {
            priority_clip: 2.0,
            ..PerConfig::default()
        };
        let mut clipped = Replay::prioritized(100, 2, 1, config);
        for i in 0..10 {
            let x = i as f32;
            clipped.push(&[x, -x], &[0.5], x, &[x + 1.0, -x - 1.0], false);
        }
        clipped.update_priorities(&[3, 4], &[9.0, 0.5]);
        let Replay::Prioritized(p) = &clipped else {
            unreachable!()
        };
        assert!((p.tree.get(3) - (2.0f64 + 1e-6).powf(0.6)).abs() < 1e-9);
        assert!((p.tree.get(4) - (0.5f64 + 1e-6).powf(0.6)).abs() < 1e-9);
        assert!(
            (p.max_priority - (2.0 + 1e-6)).abs() < 1e-12,
            "new rows get the clipped max"
        );
        // A clipped buffer reads back clipped; an unclipped one (the format before the clip)
        // reads back unclipped.
        for (i, r) in [clipped, filled(true, 10)].into_iter().enumerate() {
            let path = std::env::temp_dir().join(format!("aris-per-clip-{}-{i}.ckpt", std::process::id()));
            let mut w = crate::checkpoint::Writer::new();
            r.write(&mut w);
            w.save(&path).unwrap();
            let back = Replay::read(&mut crate::checkpoint::Reader::open(&path).unwrap()).unwrap();
            std::fs::remove_file(&path).ok();
            let (Replay::Prioritized(a), Replay::Prioritized(b)) = (&r, &back) else {
                unreachable!()
            };
            assert_eq!((a.config, a.max_priority, a.steps), (b.config, b.max_priority, b.steps));
        }
        let bad = PerConfig {
            priority_clip: 0.0,
            ..PerConfig::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("priority_clip") && e.contains('0'), "{e}");
        // A file whose clip is not positive is refused, not read into NaN priorities.
        let bad = PerConfig {
            priority_clip: -1.0,
            ..PerConfig::default()
        };
        let path = std::env::temp_dir().join(format!("aris-per-clip-{}-bad.ckpt", std::process::id()));
        // The error reading back what `write` puts in a checkpoint file.
        let refused = |write: &dyn Fn(&mut crate::checkpoint::Writer)| {
            let mut w = crate::checkpoint::Writer::new();
            write(&mut w);
            w.save(&path).unwrap();
            let e = Replay::read(&mut crate::checkpoint::Reader::open(&path).unwrap())
                .err()
                .unwrap();
            std::fs::remove_file(&path).ok();
            e.to_string()
        };
        let e = refused(&|w| Replay::prioritized(10, 2, 1, bad).write(w));
        assert!(e.contains("priority clip"), "{e}");
        // A replay kind this build does not know is refused, not read as another kind.
        let e = refused(&|w| w.u32(3));
        assert!(e.contains("unknown replay kind 3"), "{e}");
    }

    #[test]
    fn new_transitions_get_the_max_priority() {
        let mut r = filled(true, 10);
        r.update_priorities(&[3], &[9.0]);
        r.push(&[0.0, 0.0], &[0.0], 0.0, &[0.0, 0.0], false);
        let Replay::Prioritized(p) = &r else { unreachable!() };
        let expected = (9.0f64 + 1e-6).powf(0.6);
        assert!((p.tree.get(10) - expected).abs() < 1e-9);
        assert!((p.tree.get(3) - expected).abs() < 1e-9);
    }
}
