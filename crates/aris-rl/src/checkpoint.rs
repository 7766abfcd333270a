//! Checkpoint files: a small, versioned binary container written atomically (temp file, fsync,
//! rename), so that a kill during a save never leaves a corrupt checkpoint, and ending with an
//! XXH3-64 checksum of everything before it (format 2), so that a file changed after it was
//! written (a bit flip on disk, a bad copy) is refused with a named error instead of loaded.
//! Format 1 files (before the checksum) still load, with a warning. Every length read from a
//! file is checked against the bytes left in it before anything is allocated.
//!
//! Module parameters are stored with their burn `ParamId`s, so that they line up with their
//! modules again after a load. SAC's and DDPG's optimizer states are the crate's own Adam's
//! moments (`adam.rs` writes them; checkpoints from before it, in burn's `OptimizerRecord`
//! format, still load through `legacy.rs`); PPO's optimizer is still burn's and keeps that
//! format ([`write_optimizer`]). Everything else (replay, counters, generator states) is
//! written field by field.

use crate::error::RlError;
use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::tensor::{Device, Tensor, TensorData};
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8; 8] = b"ARISCKPT";
/// The format written: 2 adds the trailing checksum.
const VERSION: u32 = 2;
/// The format before the checksum, still read.
const VERSION_UNCHECKED: u32 = 1;
/// Bytes of the trailing checksum (XXH3-64, little-endian).
const CHECKSUM_BYTES: usize = 8;

/// The checksum of a checkpoint's bytes before the trailer.
fn checksum(bytes: &[u8]) -> u64 {
    xxhash_rust::xxh3::xxh3_64(bytes)
}

/// A growing byte buffer with typed writers.
#[derive(Debug, Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// A buffer starting with the file header.
    pub fn new() -> Self {
        let mut w = Self { buf: Vec::new() };
        w.buf.extend_from_slice(MAGIC);
        w.u32(VERSION);
        w
    }
    /// Writes a u32.
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes a u64.
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes a u128.
    pub fn u128(&mut self, v: u128) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes an f64.
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes a length-prefixed byte string.
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    /// Writes a length-prefixed f32 slice.
    pub fn f32s(&mut self, v: &[f32]) {
        self.u64(v.len() as u64);
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
    /// Writes a length-prefixed f64 slice.
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
    /// Writes a length-prefixed list of sizes (e.g. hidden widths).
    pub fn usizes(&mut self, v: &[usize]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.u64(x as u64);
        }
    }
    /// Writes a ChaCha8 generator's full state (seed, stream, position).
    pub fn rng(&mut self, r: &rand_chacha::ChaCha8Rng) {
        self.buf.extend_from_slice(&r.get_seed());
        self.u64(r.get_stream());
        self.u128(r.get_word_pos());
    }
    /// Writes `v` as a length-prefixed JSON document: a configuration with named fields, so a
    /// field added later reads as its default from an older file instead of shifting the rest.
    pub fn json<T: serde::Serialize>(&mut self, v: &T) {
        self.bytes(&serde_json::to_vec(v).expect("configurations serialize to JSON"));
    }
    /// Writes a module's float parameters (id, shape, values) in visiting order.
    pub fn module<M: Module>(&mut self, m: &M) {
        let mut v = Collect { out: Vec::new() };
        m.visit(&mut v);
        self.u64(v.out.len() as u64);
        for (id, shape, data) in v.out {
            self.u64(id);
            self.u64(shape.len() as u64);
            for s in shape {
                self.u64(s as u64);
            }
            self.f32s(&data);
        }
    }

    /// Writes member `member`'s share of a module whose parameters stack `members` members
    /// along their first dimension (each parameter `[members·k, ...]` → `[k, ...]`), in the
    /// format of [`module`](Self::module) (a single agent's checkpoint), with each parameter's
    /// position in place of its id.
    pub fn member_module<M: Module>(&mut self, m: &M, member: usize, members: usize) {
        let mut v = Collect { out: Vec::new() };
        m.visit(&mut v);
        self.u64(v.out.len() as u64);
        // The parameters' position stands in for burn's `ParamId`s (random per process), so
        // that a checkpoint's bytes are a function of the training alone.
        for (j, (_, mut shape, data)) in v.out.into_iter().enumerate() {
            let per = data.len() / members;
            shape[0] /= members;
            self.u64(j as u64);
            self.u64(shape.len() as u64);
            for s in shape {
                self.u64(s as u64);
            }
            self.f32s(&data[member * per..(member + 1) * per]);
        }
    }

    /// Writes the buffer to `path` atomically: a temporary file beside it, fsync, rename.
    pub fn save(self, path: &Path) -> Result<(), RlError> {
        let err = |e: std::io::Error| RlError::Checkpoint {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(err)?;
        }
        let tmp = path.with_extension("tmp");
        let mut buf = self.buf;
        let sum = checksum(&buf);
        buf.extend_from_slice(&sum.to_le_bytes());
        {
            let mut f = std::fs::File::create(&tmp).map_err(err)?;
            f.write_all(&buf).map_err(err)?;
            f.sync_all().map_err(err)?;
        }
        std::fs::rename(&tmp, path).map_err(err)
    }
}

/// A cursor over a checkpoint's bytes with typed readers.
#[derive(Debug)]
pub struct Reader {
    buf: Vec<u8>,
    pos: usize,
    path: String,
}

impl Reader {
    /// The file being read (for error messages).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Reads a checkpoint file and checks its header and checksum.
    pub fn open(path: &Path) -> Result<Self, RlError> {
        let buf = std::fs::read(path).map_err(|e| RlError::Checkpoint {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_bytes(buf, &path.display().to_string())
    }

    /// Checks the header and the checksum of a checkpoint's bytes (`path` names it in errors).
    /// A format 1 file, written before the checksum, is read with a warning on stderr.
    pub fn from_bytes(buf: Vec<u8>, path: &str) -> Result<Self, RlError> {
        let mut r = Self {
            buf,
            pos: 0,
            path: path.to_string(),
        };
        if r.take(8)? != MAGIC {
            return Err(r.fail("not an aris checkpoint (bad magic)"));
        }
        match r.u32()? {
            VERSION => {
                let body = r.buf.len().checked_sub(CHECKSUM_BYTES).filter(|&b| b >= r.pos);
                let Some(body) = body else {
                    return Err(r.fail("truncated file (no checksum)"));
                };
                let stored = u64::from_le_bytes(r.buf[body..].try_into().expect("8 bytes"));
                if checksum(&r.buf[..body]) != stored {
                    return Err(r.fail(
                        "corrupted: its checksum does not match its contents (the file changed after it was written); \
                         it was not loaded",
                    ));
                }
                r.buf.truncate(body);
            }
            VERSION_UNCHECKED => {
                // Once per process: a figure reads hundreds of such files.
                static WARNED: std::sync::Once = std::sync::Once::new();
                WARNED.call_once(|| {
                    eprintln!(
                        "warning: {path} is a format 1 checkpoint, written before checksums: loaded unchecked \
                         (so are any others of this format read by this process)"
                    )
                });
            }
            v => {
                return Err(r.fail(&format!(
                    "format version {v}, this build reads {VERSION_UNCHECKED} and {VERSION}"
                )));
            }
        }
        Ok(r)
    }
    /// Whether everything has been read (fields appended by later versions are optional).
    pub fn at_end(&self) -> bool {
        self.pos >= self.buf.len()
    }
    pub(crate) fn fail(&self, m: &str) -> RlError {
        RlError::Checkpoint {
            path: self.path.clone(),
            message: m.to_string(),
        }
    }
    fn take(&mut self, n: usize) -> Result<&[u8], RlError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.buf.len());
        let Some(end) = end else {
            return Err(self.fail("truncated file"));
        };
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    /// Reads the length of a list whose items take at least `item_bytes` bytes each, refusing
    /// (before anything is allocated) a length the rest of the file cannot hold.
    pub fn count(&mut self, item_bytes: usize) -> Result<usize, RlError> {
        let n = self.u64()?;
        let left = (self.buf.len() - self.pos) as u64;
        match n.checked_mul(item_bytes.max(1) as u64) {
            Some(b) if b <= left => Ok(n as usize),
            _ => Err(self.fail(&format!(
                "corrupted: a list of {n} items does not fit in the {left} bytes left in the file"
            ))),
        }
    }
    /// Reads a document written by [`Writer::json`]; a missing field takes its default, an
    /// unknown or ill-typed one is an error naming it.
    pub fn json<T: serde::de::DeserializeOwned>(&mut self) -> Result<T, RlError> {
        let bytes = self.bytes()?;
        serde_json::from_slice(&bytes).map_err(|e| self.fail(&format!("configuration header: {e}")))
    }
    /// Reads a u32.
    pub fn u32(&mut self) -> Result<u32, RlError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    /// Reads a u64.
    pub fn u64(&mut self) -> Result<u64, RlError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    /// Reads a u128.
    pub fn u128(&mut self) -> Result<u128, RlError> {
        Ok(u128::from_le_bytes(self.take(16)?.try_into().expect("16 bytes")))
    }
    /// Reads an f64.
    pub fn f64(&mut self) -> Result<f64, RlError> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    /// Reads a length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<Vec<u8>, RlError> {
        let n = self.count(1)?;
        Ok(self.take(n)?.to_vec())
    }
    /// Reads a length-prefixed f32 slice.
    pub fn f32s(&mut self) -> Result<Vec<f32>, RlError> {
        self.values(f32::from_le_bytes)
    }
    /// Reads a length-prefixed f64 slice.
    pub fn f64s(&mut self) -> Result<Vec<f64>, RlError> {
        self.values(f64::from_le_bytes)
    }
    /// Reads a length-prefixed slice of `W`-byte little-endian values.
    fn values<const W: usize, T>(&mut self, from: fn([u8; W]) -> T) -> Result<Vec<T>, RlError> {
        let n = self.count(W)?;
        Ok(self
            .take(W * n)?
            .chunks_exact(W)
            .map(|c| from(c.try_into().expect("W bytes")))
            .collect())
    }
    /// Reads `N` f64 values.
    pub fn f64_array<const N: usize>(&mut self) -> Result<[f64; N], RlError> {
        let mut out = [0.0; N];
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(out)
    }
    /// Reads `N` u64 values.
    pub fn u64_array<const N: usize>(&mut self) -> Result<[u64; N], RlError> {
        let mut out = [0; N];
        for x in out.iter_mut() {
            *x = self.u64()?;
        }
        Ok(out)
    }
    /// Reads a list written by [`Writer::usizes`].
    pub fn usizes(&mut self) -> Result<Vec<usize>, RlError> {
        let n = self.count(8)?;
        (0..n).map(|_| self.u64().map(|x| x as usize)).collect()
    }
    /// Reads a ChaCha8 generator state.
    pub fn rng(&mut self) -> Result<rand_chacha::ChaCha8Rng, RlError> {
        use rand::SeedableRng;
        let seed: [u8; 32] = self.take(32)?.try_into().expect("32 bytes");
        let stream = self.u64()?;
        let pos = self.u128()?;
        let mut r = rand_chacha::ChaCha8Rng::from_seed(seed);
        r.set_stream(stream);
        r.set_word_pos(pos);
        Ok(r)
    }
    /// Loads float parameters written by [`Writer::module`] into `m` (same architecture),
    /// restoring their ids; tensors are created on `device`.
    pub fn module<M: Module>(&mut self, m: M, device: &Device) -> Result<M, RlError> {
        // Each parameter: id, rank and value count, 24 bytes at least.
        let n = self.count(24)?;
        let mut params = Vec::with_capacity(n);
        for _ in 0..n {
            let id = self.u64()?;
            let shape = self.usizes()?;
            let values = self.f32s()?;
            if shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) != Some(values.len()) {
                return Err(self.fail("corrupted: a parameter's values do not fill its shape"));
            }
            params.push((id, shape, values));
        }
        let mut count = Collect { out: Vec::new() };
        m.visit(&mut count);
        if count.out.len() != params.len() || count.out.iter().zip(&params).any(|(a, b)| a.1 != b.1) {
            return Err(self.fail("the networks in the checkpoint have another architecture"));
        }
        let mut loader = Load {
            params: params.into_iter(),
            device: device.clone(),
        };
        Ok(m.map(&mut loader))
    }
}

/// Loads one module's parameters from each member's checkpoint (written by
/// [`Writer::member_module`] or, for a single agent, [`Writer::module`]) into `m`, whose
/// parameters stack the members along their first dimension. A member's parameter may have
/// been stored without the stacking dimensions of size 1 (the 2-D layers of earlier versions):
/// shapes are compared with their 1s dropped. Returns the stacked module and each member's
/// stored parameter ids (in visiting order).
pub fn read_stacked<M: Module>(readers: &mut [Reader], m: M, device: &Device) -> Result<(M, Vec<Vec<u64>>), RlError> {
    let members = readers.len();
    let mut target = Collect { out: Vec::new() };
    m.visit(&mut target);
    let squeeze = |s: &[usize]| s.iter().copied().filter(|&d| d != 1).collect::<Vec<_>>();
    let mut data: Vec<Vec<f32>> = vec![Vec::new(); target.out.len()];
    let mut ids = Vec::with_capacity(members);
    for r in readers.iter_mut() {
        let n = r.u64()?;
        if n != target.out.len() as u64 {
            return Err(r.fail("the networks in the checkpoint have another architecture"));
        }
        let mut member_ids = Vec::with_capacity(target.out.len());
        for (j, (_, tshape, _)) in target.out.iter().enumerate() {
            let id = r.u64()?;
            let shape = r.usizes()?;
            let mut per = tshape.clone();
            per[0] /= members;
            if squeeze(&shape) != squeeze(&per) {
                return Err(r.fail("the networks in the checkpoint have another architecture"));
            }
            let values = r.f32s()?;
            if values.len() != per.iter().product::<usize>() {
                return Err(r.fail("corrupted: a parameter's values do not fill its shape"));
            }
            data[j].extend(values);
            member_ids.push(id);
        }
        ids.push(member_ids);
    }
    let params: Vec<_> = target
        .out
        .into_iter()
        .zip(data)
        .map(|((id, shape, _), d)| (id, shape, d))
        .collect();
    let mut loader = Load {
        params: params.into_iter(),
        device: device.clone(),
    };
    Ok((m.map(&mut loader), ids))
}

/// Member `member`'s parameter values of a module stacking `members` members, flattened in
/// visiting order (what [`param_values`] gives for that member alone).
pub fn member_values<M: Module>(m: &M, member: usize, members: usize) -> Vec<f32> {
    let mut v = Collect { out: Vec::new() };
    m.visit(&mut v);
    v.out
        .into_iter()
        .flat_map(|(_, _, d)| {
            let per = d.len() / members;
            d[member * per..(member + 1) * per].to_vec()
        })
        .collect()
}

/// Cuts member `member`'s share out of every parameter of a module stacking `members` members
/// (a stack of one, created on `device`).
pub(crate) struct SliceMember {
    pub member: usize,
    pub members: usize,
    pub device: Device,
}

impl ModuleMapper for SliceMember {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, t, mapper) = param.consume();
        let k = t.dims()[0] / self.members;
        let data = t.narrow(0, self.member * k, k).into_data();
        let t = Tensor::<D>::from_data(data, &self.device).require_grad();
        Param::from_mapped_value(id, t, mapper)
    }
}

/// Every float parameter value of a module, flattened in visiting order (no ids: for
/// comparing the parameters of two runs).
pub fn param_values<M: Module>(m: &M) -> Vec<f32> {
    let mut v = Collect { out: Vec::new() };
    m.visit(&mut v);
    v.out.into_iter().flat_map(|(_, _, d)| d).collect()
}

struct Collect {
    out: Vec<(u64, Vec<usize>, Vec<f32>)>,
}

impl ModuleVisitor for Collect {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val();
        let shape = t.shape().dims::<D>().to_vec();
        let data = t.into_data().convert::<f32>();
        self.out.push((
            param.id.val(),
            shape,
            data.as_slice::<f32>().expect("f32 data").to_vec(),
        ));
    }
}

struct Load {
    params: std::vec::IntoIter<(u64, Vec<usize>, Vec<f32>)>,
    device: Device,
}

impl ModuleMapper for Load {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, shape, data) = self.params.next().expect("parameter count checked");
        let dims: [usize; D] = shape.try_into().expect("rank checked");
        let t = Tensor::<D>::from_data(TensorData::new(data, dims), &self.device);
        param.transform_for_load(t, ParamId::from(id))
    }
}

/// Writes an optimizer's state (burn's `OptimizerRecord` bytes).
pub fn write_optimizer(w: &mut Writer, opt: &burn::optim::ModuleOptimizer, path: &Path) -> Result<(), RlError> {
    let bytes = opt.to_record().into_bytes().map_err(|e| RlError::Checkpoint {
        path: path.display().to_string(),
        message: format!("optimizer state: {e:?}"),
    })?;
    w.bytes(&bytes);
    Ok(())
}

/// Reads an Adam optimizer's state written by [`write_optimizer`].
pub fn read_adam(r: &mut Reader) -> Result<burn::optim::ModuleOptimizer, RlError> {
    let bytes = burn::tensor::Bytes::from_bytes_vec(r.bytes()?);
    let rec =
        burn::optim::OptimizerRecord::from_bytes(bytes).map_err(|e| r.fail(&format!("optimizer state: {e:?}")))?;
    // burn panics on a record that decodes but is malformed (a tensor without its parameter
    // id, found by tests/corruption.rs): that is a corrupted file, not a crash.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        burn::optim::AdamConfig::new().init().load_record(rec)
    }))
    .map_err(|_| r.fail("corrupted: the optimizer state is malformed"))
}
