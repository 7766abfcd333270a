//! The readers of the earlier checkpoint formats, in one place: what a file written before
//! this version's formats holds, read into this version's types. The committed files of the
//! earlier formats (`tests/fixtures/*-v1.ckpt`, `*-v2.ckpt`) are read by `tests/checkpoints.rs`
//! and `tests/v2_resume.rs`.
//!
//! - SAC: `sac` (the header by position, the noise state only from its later writers) and
//!   `sac.json` (the named-field header, burn's optimizer records); this version's is `sac.v3`.
//! - DDPG: `ddpg` (by position, one critic, no TD3 fields), `ddpg2` (by position, with them)
//!   and `ddpg.json` (named fields, burn's optimizer records); this version's is `ddpg.v3`.
//! - The optimizer states of `*.json` and the positional formats: burn's `OptimizerRecord`
//!   bytes, keyed by each member's parameter ids as they were stored.

use crate::adam::{Adam, MemberState};
use crate::checkpoint::Reader;
use crate::error::RlError;
use crate::fused::UpdatePath;
use crate::offpolicy::Header;
use crate::{DdpgConfig, ReplayKind, SacConfig};
use burn::tensor::TensorData;

/// SAC's first format: the header by position.
pub(crate) const SAC_POSITIONAL: &[u8] = b"sac";
/// SAC's second: the named-field header, burn's optimizer records.
pub(crate) const SAC_JSON: &[u8] = b"sac.json";
/// DDPG's first format: the header by position, one critic.
pub(crate) const DDPG_POSITIONAL: &[u8] = b"ddpg";
/// DDPG's second: by position, with TD3's fields.
pub(crate) const DDPG2_POSITIONAL: &[u8] = b"ddpg2";
/// DDPG's third: the named-field header, burn's optimizer records.
pub(crate) const DDPG_JSON: &[u8] = b"ddpg.json";

/// The header of SAC's first format: nine floats, six integers, the widths and the counters,
/// by position.
pub(crate) fn sac_header(r: &mut Reader) -> Result<Header<SacConfig>, RlError> {
    let f = r.f64_array::<9>()?;
    let u = r.u64_array::<6>()?;
    let hidden = r.usizes()?;
    let config = SacConfig {
        lr_actor: f[0],
        lr_critic: f[1],
        lr_alpha: f[2],
        gamma: f[3],
        tau: f[4],
        init_alpha: f[5],
        log_std_range: (f[6], f[7]),
        noise_correlation: 0.0,
        update: UpdatePath::legacy(),
        target_entropy: if f[8].is_nan() { None } else { Some(f[8]) },
        batch_size: u[0] as usize,
        buffer_size: u[1] as usize,
        learning_starts: u[2],
        seed: u[3],
        hidden,
        replay: ReplayKind::Uniform,
    };
    Ok(Header {
        config,
        seed: u[3],
        obs_dim: u[4] as usize,
        act_dim: u[5] as usize,
        steps: r.u64()?,
        episodes: r.u64()?,
        updates: r.u64()?,
        last_actor_loss: None,
    })
}

/// After the replay of SAC's first format: the noise correlation, which its later writers
/// appended (with the noise state after it), or `None` at the end of an older file (white
/// noise, no state).
pub(crate) fn sac_noise_correlation(r: &mut Reader) -> Result<Option<f64>, RlError> {
    if r.at_end() { Ok(None) } else { r.f64().map(Some) }
}

/// The header of DDPG's positional formats: `ddpg` (`td3` false) or `ddpg2`. Both begin with
/// lr_actor, lr_critic, gamma, tau, noise_std and batch_size, buffer_size, learning_starts,
/// seed, obs_dim, act_dim; the second appends its fields.
pub(crate) fn ddpg_header(r: &mut Reader, td3: bool) -> Result<Header<DdpgConfig>, RlError> {
    let common = |f: &[f64], u: &[u64], hidden: Vec<usize>| DdpgConfig {
        lr_actor: f[0],
        lr_critic: f[1],
        gamma: f[2],
        tau: f[3],
        noise_std: f[4],
        batch_size: u[0] as usize,
        buffer_size: u[1] as usize,
        learning_starts: u[2],
        seed: u[3],
        hidden,
        update: UpdatePath::legacy(),
        ..DdpgConfig::default()
    };
    let (config, u, updates, last_actor_loss) = if td3 {
        let f = r.f64_array::<9>()?;
        let u = r.u64_array::<9>()?;
        if u[7] > 1 {
            return Err(r.fail("twin_critics flag is neither 0 nor 1"));
        }
        let config = DdpgConfig {
            target_noise_std: f[5],
            target_noise_clip: f[6],
            preactivation_penalty: f[7],
            policy_delay: u[6],
            twin_critics: u[7] == 1,
            ..common(&f, &u, r.usizes()?)
        };
        (config, u.to_vec(), u[8], f[8])
    } else {
        let f = r.f64_array::<5>()?;
        let u = r.u64_array::<6>()?;
        (common(&f, &u, r.usizes()?), u.to_vec(), 0, 0.0)
    };
    Ok(Header {
        seed: config.seed,
        config,
        obs_dim: u[4] as usize,
        act_dim: u[5] as usize,
        steps: r.u64()?,
        episodes: r.u64()?,
        updates,
        last_actor_loss: Some(last_actor_loss),
    })
}

/// Reads one optimizer state per entry of `ids` from every member's checkpoint and stacks
/// them: [`Adam`]'s own format (`own`, this version's), or burn's optimizer records of the
/// earlier formats, whose states are keyed by the parameter ids each member's modules were
/// stored with.
pub(crate) fn read_optimizers(readers: &mut [Reader], own: bool, ids: &[&Vec<Vec<u64>>]) -> Result<Vec<Adam>, RlError> {
    let mut out = Vec::with_capacity(ids.len());
    for ids in ids {
        out.push(if own {
            Adam::read_members(readers)?
        } else {
            let parts = readers
                .iter_mut()
                .zip(ids.iter())
                .map(|(r, ids)| {
                    let bytes = r.bytes()?;
                    burn_record(bytes, ids, r)
                })
                .collect::<Result<Vec<_>, RlError>>()?;
            Adam::stack(parts, readers[0].path().to_string())?
        });
    }
    Ok(out)
}

/// The state of burn's `ModuleOptimizer` as the earlier formats stored it (its
/// `OptimizerRecord` bytes), for the parameters `ids` in visiting order: one member's states as
/// [`Adam::stack`] takes them.
fn burn_record(bytes: Vec<u8>, ids: &[u64], r: &Reader) -> Result<Vec<MemberState>, RlError> {
    let fail = |m: String| r.fail(&format!("optimizer state: {m}"));
    let reader = burn_pack::Reader::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes))
        .map_err(|e| fail(format!("{e:?}")))?;
    let scalars = reader.scalars().clone();
    let mut tensors = std::collections::BTreeMap::new();
    for t in reader.into_tensors().map_err(|e| fail(format!("{e:?}")))? {
        let (name, dtype, shape, _, bytes) = t.into_parts().map_err(|e| fail(format!("{e:?}")))?;
        let data = TensorData::from_bytes(bytes, shape, dtype).convert::<f32>();
        tensors.insert(name, data.try_to_vec::<f32>().map_err(|e| fail(format!("{e:?}")))?);
    }
    ids.iter()
        .map(|id| {
            let m1 = tensors.remove(&format!("{id}.momentum.moment_1"));
            let m2 = tensors.remove(&format!("{id}.momentum.moment_2"));
            let time = scalars.get(&format!("{id}.momentum.time"));
            match (m1, m2, time) {
                (Some(m1), Some(m2), Some(t)) => {
                    let time = u64::try_from(*t).map_err(|e| fail(format!("{e}")))? as i32;
                    Ok(Some((time, m1, m2)))
                }
                (None, None, None) => Ok(None),
                _ => Err(fail(format!("incomplete state of parameter {id}"))),
            }
        })
        .collect()
}
