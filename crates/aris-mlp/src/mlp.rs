//! A stack of N MLPs on the host (the values of a [`StackedMlp`](crate::nets::StackedMlp)):
//! the forward pass, which keeps each layer's output for the backward pass, and the backward
//! pass, which gives the parameters' gradients and, where asked, the input's. One
//! [`matmul`](crate::matmul) per layer and network in each direction, the bias and ReLU fused into the
//! forward product, no allocation once the buffers have their sizes.

use crate::matmul::{Epilogue, Product, Strided, matmul};

/// N networks of the same `sizes = [input, hidden…, output]`, ReLU between layers. The
/// parameters are in a burn module's visiting order: per layer the weights `[N, in, out]`
/// (row-major, x·W), then the biases `[N, out]`.
#[derive(Clone, Debug, PartialEq)]
pub struct HostMlp {
    /// `[input, hidden…, output]`.
    pub sizes: Vec<usize>,
    /// Networks in the stack.
    pub nets: usize,
    /// Per layer the weights, then the biases.
    pub params: Vec<Vec<f32>>,
}

/// Where network j reads its input: block `j / share` of `[N / share, batch, input]` (the
/// critics of one member share their input, `share` = critics per member).
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// `[N / share, batch, input]`.
    pub data: &'a [f32],
    /// Consecutive networks that read one block.
    pub share: usize,
}

/// What a forward pass keeps: each layer's output, `[N, batch, width]` (after the ReLU for
/// the hidden layers).
#[derive(Clone, Debug, Default)]
pub struct Tape {
    /// Rows of the pass.
    pub batch: usize,
    /// Each layer's output.
    pub outs: Vec<Vec<f32>>,
}

impl Tape {
    /// The last layer's output `[N, batch, output]`.
    pub fn output(&self) -> &[f32] {
        self.outs.last().expect("a forward pass ran")
    }
}

/// The buffers of a backward pass (sized on first use, reused after).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    dz: Vec<f32>,
    dx: Vec<f32>,
    wt: Vec<f32>,
}

impl HostMlp {
    /// Layers.
    pub fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Layer l's weights of network j, `[in, out]`.
    fn weight(&self, l: usize, j: usize) -> &[f32] {
        let (i, o) = (self.sizes[l], self.sizes[l + 1]);
        &self.params[2 * l][j * i * o..(j + 1) * i * o]
    }

    /// Layer l's biases of network j.
    fn bias(&self, l: usize, j: usize) -> &[f32] {
        let o = self.sizes[l + 1];
        &self.params[2 * l + 1][j * o..(j + 1) * o]
    }

    /// The forward pass of every network on `batch` rows, into `tape`.
    pub fn forward(&self, input: Input<'_>, batch: usize, tape: &mut Tape) {
        let (n, layers) = (self.nets, self.layers());
        tape.batch = batch;
        tape.outs.resize_with(layers, Vec::new);
        for l in 0..layers {
            let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
            let mut out = std::mem::take(&mut tape.outs[l]);
            out.resize(n * batch * fan_out, 0.0);
            for j in 0..n {
                let x = if l == 0 {
                    let block = batch * fan_in;
                    &input.data[(j / input.share) * block..(j / input.share + 1) * block]
                } else {
                    let block = batch * fan_in;
                    &tape.outs[l - 1][j * block..(j + 1) * block]
                };
                let bias = self.bias(l, j);
                let epilogue = if l + 1 < layers {
                    Epilogue::BiasRelu(bias)
                } else {
                    Epilogue::Bias(bias)
                };
                let y = &mut out[j * batch * fan_out..(j + 1) * batch * fan_out];
                let op = Product::dense(
                    [batch, fan_out, fan_in],
                    Strided::rows(x, fan_in),
                    self.weight(l, j),
                    epilogue,
                );
                matmul(op, y);
            }
            tape.outs[l] = out;
        }
    }

    /// The backward pass of the forward pass in `tape` on `input`: `d_out` (`[N, batch,
    /// output]`) is the loss's gradient with respect to the outputs. Writes the parameters'
    /// gradients into `grads` (the layout of `params`) when given, and the gradient with
    /// respect to each network's input into `d_input` (`[N, batch, input]`, one block per
    /// network, not summed over a shared input) when given.
    pub fn backward(
        &self,
        input: Input<'_>,
        tape: &Tape,
        d_out: &[f32],
        mut grads: Option<&mut [Vec<f32>]>,
        mut d_input: Option<&mut [f32]>,
        scratch: &mut Scratch,
    ) {
        let (n, layers, batch) = (self.nets, self.layers(), tape.batch);
        if let Some(g) = grads.as_deref_mut() {
            for (g, p) in g.iter_mut().zip(&self.params) {
                g.resize(p.len(), 0.0);
            }
        }
        let width = *self.sizes.iter().max().expect("sizes");
        scratch.dz.resize(batch * width, 0.0);
        scratch.dx.resize(batch * width, 0.0);
        scratch.wt.resize(width * width, 0.0);
        for j in 0..n {
            // dz: the gradient at layer l's pre-activation, batch × out.
            let out = self.sizes[layers];
            scratch.dz[..batch * out].copy_from_slice(&d_out[j * batch * out..(j + 1) * batch * out]);
            for l in (0..layers).rev() {
                let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
                let block = batch * fan_in;
                let x = if l == 0 {
                    &input.data[(j / input.share) * block..(j / input.share + 1) * block]
                } else {
                    &tape.outs[l - 1][j * block..(j + 1) * block]
                };
                let dz = &scratch.dz[..batch * fan_out];
                if let Some(g) = grads.as_deref_mut() {
                    let (w_grads, rest) = g[2 * l..].split_at_mut(1);
                    // dW = xᵀ dz, in × out.
                    let dw = &mut w_grads[0][j * fan_in * fan_out..(j + 1) * fan_in * fan_out];
                    let xt = Strided::transposed(x, fan_in);
                    matmul(Product::dense([fan_in, fan_out, batch], xt, dz, Epilogue::Store), dw);
                    // db = Σ_rows dz, in row order.
                    let db = &mut rest[0][j * fan_out..(j + 1) * fan_out];
                    db.fill(0.0);
                    for row in dz.chunks_exact(fan_out) {
                        for (d, &z) in db.iter_mut().zip(row) {
                            *d += z;
                        }
                    }
                }
                if l == 0 && d_input.is_none() {
                    break;
                }
                // dx = dz Wᵀ, batch × in (Wᵀ laid out out × in).
                let w = self.weight(l, j);
                let wt = &mut scratch.wt[..fan_in * fan_out];
                transpose(w, fan_in, fan_out, wt);
                let dx = &mut scratch.dx[..batch * fan_in];
                let op = Product::dense(
                    [batch, fan_in, fan_out],
                    Strided::rows(dz, fan_out),
                    wt,
                    Epilogue::Store,
                );
                matmul(op, dx);
                if l == 0 {
                    let d = d_input.as_deref_mut().expect("checked above");
                    d[j * block..(j + 1) * block].copy_from_slice(dx);
                } else {
                    // Through the ReLU: the output was positive where the pre-activation was.
                    for (d, &h) in dx.iter_mut().zip(x) {
                        *d = if h > 0.0 { *d } else { 0.0 };
                    }
                    std::mem::swap(&mut scratch.dz, &mut scratch.dx);
                }
            }
        }
    }
}

/// `dst` (`cols × rows`) = the transpose of `src` (`rows × cols`, row-major), in 8×8 tiles
/// (each read and written a row of eight at a time).
fn transpose(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) {
    const T: usize = 8;
    let (full_r, full_c) = (rows / T * T, cols / T * T);
    for r0 in (0..full_r).step_by(T) {
        for c0 in (0..full_c).step_by(T) {
            let mut tile = [[0.0f32; T]; T];
            for (i, row) in tile.iter_mut().enumerate() {
                row.copy_from_slice(&src[(r0 + i) * cols + c0..(r0 + i) * cols + c0 + T]);
            }
            for j in 0..T {
                let out = &mut dst[(c0 + j) * rows + r0..(c0 + j) * rows + r0 + T];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = tile[i][j];
                }
            }
        }
    }
    // The edges: the last rows (all columns) and the last columns (the tiled rows).
    for r in full_r..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
    for r in 0..full_r {
        for c in full_c..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_is_the_transpose() {
        for (rows, cols) in [(1, 1), (3, 5), (8, 8), (14, 64), (64, 6), (17, 23), (64, 1)] {
            let src: Vec<f32> = (0..rows * cols).map(|i| i as f32).collect();
            let mut dst = vec![f32::NAN; rows * cols];
            transpose(&src, rows, cols, &mut dst);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(dst[c * rows + r], src[r * cols + c], "({rows}, {cols}) at ({r}, {c})");
                }
            }
        }
    }
}
