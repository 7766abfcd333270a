//! `aris._aris`: the aerial-RIS environment as a Python extension module. The Gymnasium
//! classes around it live in `python/aris/__init__.py`; this module owns the environments and
//! writes observations straight into NumPy buffers the caller preallocated.
//!
//! - [`Env`]: one [`ArisEnv`] (`reset`, `step`, the info as a dict).
//! - [`VectorEnv`]: `n` environments stepped in one call with the GIL released, with
//!   Gymnasium 1.x's next-step autoreset.
//! - [`references`]: the non-learning references of `cargo xtask references`.
//!
//! Configuration errors, wrong lengths and actions outside [-1, 1] raise `ValueError` with the
//! environment's own message, which names the field or the index and the value.

use aris_env::references::{CemOptions, Reference};
use aris_env::{ArisEnv, EnvConfig, EnvError, EnvRole, StepInfo};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The environment configuration: the paper's defaults, a TOML file (an environment file such
/// as `configs/paper.toml`, or a run configuration whose `[env]` section is taken) read over
/// them, then the `(dotted key, TOML value)` overrides.
fn resolve(path: Option<&str>, overrides: &[(String, String)], allow_unphysical: bool) -> PyResult<EnvConfig> {
    let text = match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| value_error(format!("config `{p}`: {e}")))?;
            let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                value_error(format!("config `{p}`: {}", aris_env::overrides::one_line(&e)))
            })?;
            // A run configuration holds the environment under [env].
            Some(match table.get("env") {
                Some(toml::Value::Table(env)) => env.to_string(),
                _ => text,
            })
        }
        None => None,
    };
    EnvConfig::default()
        .with_overrides(text.as_deref(), overrides, allow_unphysical)
        .map_err(value_error)
}

fn role(name: &str) -> PyResult<EnvRole> {
    match name {
        "train" => Ok(EnvRole::Train),
        "evaluate" => Ok(EnvRole::Evaluate),
        other => Err(value_error(format!("`role` ({other}) must be train or evaluate"))),
    }
}

/// The step's info as a dict: sum-rate, per-user rates, energy, the reward's terms,
/// violations, slot and episode seed.
fn info_dict<'py>(py: Python<'py>, info: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let t = &info.terms;
    d.set_item("sum_rate", t.sum_rate)?;
    d.set_item("rates", info.rates_bps_hz.clone())?;
    d.set_item("energy_used_j", info.energy_used_j())?;
    d.set_item(
        "energy_left_j",
        info.aris.iter().map(|a| a.energy_left_j).collect::<Vec<f64>>(),
    )?;
    d.set_item("penalty_region", t.region)?;
    d.set_item("penalty_speed", t.speed)?;
    d.set_item("penalty_accel", t.accel)?;
    d.set_item("penalty_energy", t.energy)?;
    d.set_item("penalty_separation", t.separation)?;
    d.set_item("shaping", t.shaping)?;
    d.set_item("violations", info.violations())?;
    d.set_item("cumulative_sum_rate", info.cumulative_sum_rate)?;
    d.set_item("slot", info.slot)?;
    d.set_item("episode_seed", info.episode_seed)?;
    Ok(d)
}

fn write_obs(out: &mut [f32], obs: &[f64]) {
    for (d, &x) in out.iter_mut().zip(obs) {
        *d = x as f32;
    }
}

/// The first action entry that is NaN, infinite or outside [-1, 1]: its row (environment)
/// and the environment's error for it, with the index within the row of `row_len` entries and
/// the value as the float32 it was given (1.1, not 1.100000023841858).
fn first_bad_entry(actions: &[f32], row_len: usize) -> Option<(usize, EnvError)> {
    let (k, &x) = actions
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && x.abs() <= 1.0))?;
    let value = x.to_string().parse().unwrap_or(f64::from(x));
    Some((
        k / row_len,
        EnvError::ActionRange {
            index: k % row_len,
            value,
        },
    ))
}

fn check_len(what: &str, got: usize, want: usize) -> PyResult<()> {
    if got == want {
        Ok(())
    } else {
        Err(value_error(format!(
            "the {what} has {got} entries; the environment takes {want}"
        )))
    }
}

/// One aerial-RIS environment.
#[pyclass(module = "aris._aris")]
struct Env {
    env: ArisEnv,
    action: Vec<f64>,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (config_path=None, overrides=Vec::new(), allow_unphysical=false, role="train"))]
    fn new(
        config_path: Option<&str>,
        overrides: Vec<(String, String)>,
        allow_unphysical: bool,
        role: &str,
    ) -> PyResult<Self> {
        let config = resolve(config_path, &overrides, allow_unphysical)?;
        let env = ArisEnv::with_role(config, self::role(role)?).map_err(value_error)?;
        let action = vec![0.0; env.action_dim()];
        Ok(Self { env, action })
    }

    /// Observation length (11 per ARIS).
    #[getter]
    fn observation_dim(&self) -> usize {
        self.env.observation_dim()
    }

    /// Action length.
    #[getter]
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }

    /// Slots per episode (L).
    #[getter]
    fn episode_slots(&self) -> usize {
        self.env.episode_slots()
    }

    /// The observation's lower and upper bounds.
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.env.observation_bounds()
    }

    /// The observation's entry names, in order (`aris_env::ObsEntry`).
    fn observation_names(&self) -> Vec<String> {
        self.env.observation_names()
    }

    /// The resolved configuration as TOML.
    fn config_toml(&self) -> String {
        self.env.config().to_toml_string()
    }

    /// Starts an episode (`seed`: its fading; `None` continues the environment's stream),
    /// writes the observation into `obs` and returns the info.
    #[pyo3(signature = (obs, seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mut obs: PyReadwriteArray1<'py, f32>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let out = obs.as_slice_mut().map_err(value_error)?;
        check_len("observation buffer", out.len(), self.env.observation_dim())?;
        let (o, info) = self.env.reset(seed);
        write_obs(out, o);
        info_dict(py, info)
    }

    /// Applies `action` (entries in [-1, 1]), writes the next observation into `obs`, and
    /// returns `(reward, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
        mut obs: PyReadwriteArray1<'py, f32>,
    ) -> PyResult<(f64, bool, bool, Bound<'py, PyDict>)> {
        let a = action.as_slice().map_err(value_error)?;
        check_len("action", a.len(), self.action.len())?;
        if let Some((_, e)) = first_bad_entry(a, a.len()) {
            return Err(value_error(e));
        }
        let out = obs.as_slice_mut().map_err(value_error)?;
        check_len("observation buffer", out.len(), self.env.observation_dim())?;
        for (d, &x) in self.action.iter_mut().zip(a) {
            *d = f64::from(x);
        }
        let s = self.env.step(&self.action).map_err(value_error)?;
        write_obs(out, s.observation);
        let (reward, terminated, truncated) = (s.learning_reward(), s.terminated, s.truncated);
        Ok((reward, terminated, truncated, info_dict(py, self.env.info())?))
    }
}

/// `n` environments of one configuration, stepped together with the GIL released. Autoreset
/// follows Gymnasium 1.x's next-step mode: the step after an episode's end resets that
/// environment (continuing its own seed stream) and reports reward 0 and no end.
#[pyclass(module = "aris._aris")]
struct VectorEnv {
    envs: Vec<ArisEnv>,
    actions: Vec<f64>,
    needs_reset: Vec<bool>,
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (n, config_path=None, overrides=Vec::new(), allow_unphysical=false, role="train"))]
    fn new(
        n: usize,
        config_path: Option<&str>,
        overrides: Vec<(String, String)>,
        allow_unphysical: bool,
        role: &str,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_error("`n` (0) must be at least 1"));
        }
        let config = resolve(config_path, &overrides, allow_unphysical)?;
        let role = self::role(role)?;
        config.validate().map_err(value_error)?;
        config
            .memory_estimate()
            .times(n, "environments of the vector")
            .check()
            .map_err(value_error)?;
        let envs = (0..n)
            .map(|_| ArisEnv::with_role(config.clone(), role).map_err(value_error))
            .collect::<PyResult<Vec<_>>>()?;
        let actions = vec![0.0; n * envs[0].action_dim()];
        Ok(Self {
            envs,
            actions,
            needs_reset: vec![false; n],
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Observation length of one environment.
    #[getter]
    fn observation_dim(&self) -> usize {
        self.envs[0].observation_dim()
    }

    /// Action length of one environment.
    #[getter]
    fn action_dim(&self) -> usize {
        self.envs[0].action_dim()
    }

    /// The observation's lower and upper bounds for one environment.
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.envs[0].observation_bounds()
    }

    /// The observation's entry names for one environment, in order.
    fn observation_names(&self) -> Vec<String> {
        self.envs[0].observation_names()
    }

    /// Resets every environment, observations into `obs` (n × observation_dim): environment
    /// i from fading seed `seed + i`, or from `seeds[i]` when a list is given (`None`: it
    /// continues its own stream; the Python wrapper seeds the first reset, so the n streams
    /// differ).
    #[pyo3(signature = (obs, seed=None, seeds=None))]
    fn reset(
        &mut self,
        mut obs: PyReadwriteArray2<'_, f32>,
        seed: Option<u64>,
        seeds: Option<Vec<Option<u64>>>,
    ) -> PyResult<()> {
        let (n, od) = (self.envs.len(), self.envs[0].observation_dim());
        check_len("observation buffer", obs.len(), n * od)?;
        if let Some(list) = &seeds {
            check_len("seed list", list.len(), n)?;
        }
        let out = obs.as_slice_mut().map_err(value_error)?;
        if let Some(s) = seed
            && s.checked_add(n as u64 - 1).is_none()
        {
            return Err(value_error(format!(
                "`seed` ({s}) + {} (the last environment's) exceeds 2^64 - 1",
                n - 1
            )));
        }
        for (i, (env, o)) in self.envs.iter_mut().zip(out.chunks_mut(od)).enumerate() {
            let s = match &seeds {
                Some(list) => list[i],
                None => seed.map(|s| s + i as u64),
            };
            let (x, _) = env.reset(s);
            write_obs(o, x);
        }
        self.needs_reset.iter_mut().for_each(|r| *r = false);
        Ok(())
    }

    /// Steps every environment with its row of `actions` (n × action_dim), writing
    /// observations, rewards, terminations, truncations and each step's sum-rate into the
    /// given arrays, with the GIL released.
    // One argument per preallocated output buffer of the Python side.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f32>,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut sum_rates: PyReadwriteArray1<'_, f64>,
    ) -> PyResult<()> {
        let n = self.envs.len();
        let (od, ad) = (self.envs[0].observation_dim(), self.envs[0].action_dim());
        check_len("actions array", actions.len(), n * ad)?;
        check_len("observation buffer", obs.len(), n * od)?;
        for (what, len) in [("rewards", rewards.len()), ("terminated", terminated.len())] {
            check_len(&format!("{what} buffer"), len, n)?;
        }
        check_len("truncated buffer", truncated.len(), n)?;
        check_len("sum_rates buffer", sum_rates.len(), n)?;
        let a = actions.as_slice().map_err(value_error)?;
        // Checked before any environment steps, so a bad action leaves all n untouched.
        if let Some((row, e)) = first_bad_entry(a, ad) {
            return Err(value_error(format!("environment {row}: {e}")));
        }
        for (d, &x) in self.actions.iter_mut().zip(a) {
            *d = f64::from(x);
        }
        let (o, r) = (
            obs.as_slice_mut().map_err(value_error)?,
            rewards.as_slice_mut().map_err(value_error)?,
        );
        let (te, tr) = (
            terminated.as_slice_mut().map_err(value_error)?,
            truncated.as_slice_mut().map_err(value_error)?,
        );
        let rates = sum_rates.as_slice_mut().map_err(value_error)?;
        let (envs, acts, needs_reset) = (&mut self.envs, &self.actions, &mut self.needs_reset);
        py.detach(|| -> Result<(), String> {
            for i in 0..n {
                let out = &mut o[i * od..(i + 1) * od];
                if needs_reset[i] {
                    let (x, _) = envs[i].reset(None);
                    write_obs(out, x);
                    (r[i], te[i], tr[i], rates[i]) = (0.0, false, false, 0.0);
                    needs_reset[i] = false;
                    continue;
                }
                let s = envs[i]
                    .step(&acts[i * ad..(i + 1) * ad])
                    .map_err(|e| format!("environment {i}: {e}"))?;
                write_obs(out, s.observation);
                (r[i], te[i], tr[i], rates[i]) =
                    (s.learning_reward(), s.terminated, s.truncated, s.info.terms.sum_rate);
                needs_reset[i] = s.terminated || s.truncated;
            }
            Ok(())
        })
        .map_err(value_error)
    }
}

/// Evaluates every reference of `cargo xtask references` (hover, hover + phase-optimized,
/// go-to-best with optimized and with fixed phases, planned with optimized and with fixed
/// phases) on the evaluation-role environment of the configuration and the fading `seeds`.
/// Returns one dict per reference: `id`, `name`, `episodes`, `mean_sum_rate`,
/// `std_sum_rate`, `mean_return`, `mean_energy_j`, `mean_violations`, `seconds`.
#[pyfunction]
#[pyo3(signature = (seeds, config_path=None, overrides=Vec::new(), allow_unphysical=false, cem_iterations=None))]
fn references<'py>(
    py: Python<'py>,
    seeds: Vec<u64>,
    config_path: Option<&str>,
    overrides: Vec<(String, String)>,
    allow_unphysical: bool,
    cem_iterations: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if seeds.is_empty() {
        return Err(value_error("`seeds` is empty; give at least one fading seed"));
    }
    let config = resolve(config_path, &overrides, allow_unphysical)?;
    let env = ArisEnv::with_role(config, EnvRole::Evaluate).map_err(value_error)?;
    let mut cem = CemOptions::default();
    if let Some(n) = cem_iterations {
        if n == 0 {
            return Err(value_error("`cem_iterations` (0) must be at least 1"));
        }
        cem.iterations = n;
    }
    let rows = py
        .detach(|| {
            Reference::ALL
                .iter()
                .map(|&r| r.evaluate(&env, &seeds, &cem).map(|row| (r, row)))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(value_error)?;
    rows.into_iter()
        .map(|(r, row)| {
            let d = PyDict::new(py);
            let e = row.evaluation;
            d.set_item("id", r.id())?;
            d.set_item("name", row.name)?;
            d.set_item("episodes", e.episodes)?;
            let values = [
                ("mean_sum_rate", e.mean_sum_rate),
                ("std_sum_rate", e.std_sum_rate),
                ("mean_return", e.mean_return),
                ("mean_energy_j", e.mean_energy_j),
                ("mean_violations", e.mean_violations),
                ("seconds", row.seconds),
            ];
            for (key, value) in values {
                d.set_item(key, value)?;
            }
            Ok(d)
        })
        .collect()
}

/// The extension module.
#[pymodule]
fn _aris(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VectorEnv>()?;
    m.add_function(wrap_pyfunction!(references, m)?)?;
    m.add("MODEL_VERSION", aris_env::MODEL_VERSION)?;
    Ok(())
}
