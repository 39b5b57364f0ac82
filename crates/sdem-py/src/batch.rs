//! Many states through a [`Shared`] engine, read from arrays of any memory layout.
//!
//! An input is a 2-D view, one row per state. Row-major contiguous inputs (NumPy's
//! C order) go to the engine as they are, in one call; any other layout (Fortran
//! order, slices with steps) is gathered [`CHUNK`] states at a time into a small
//! buffer, so no copy of the whole array is ever made. Either way a batch large
//! enough is spread over threads ([`sdem::jit::batch::spread`]), each gathering its
//! own chunks.

use numpy::ndarray::ArrayView2;
use sdem::jit::batch::{spread, Layout};

use crate::engine::Shared;
use crate::error::Result;

/// States gathered per engine call for inputs that are not row-major contiguous.
pub const CHUNK: usize = 256;

/// Evaluates `count` states: `inputs[k]` is `count × len_k` (any strides), `outputs[k]`
/// receives `count` states of output k, row-major.
pub fn run(
    engine: &Shared,
    count: usize,
    inputs: &[ArrayView2<'_, f64>],
    outputs: &mut [&mut [f64]],
) -> Result<()> {
    let slices: Option<Vec<&[f64]>> = inputs.iter().map(|a| a.as_slice()).collect();
    if let Some(slices) = slices {
        return engine.eval_batch(count, &slices, outputs);
    }
    let layout = Layout {
        inputs: &[],
        outputs: engine.output_lens(),
    };
    let threads = engine.threads_for(count);
    spread(count, threads, layout, &[], outputs, |first, n, _, outs| {
        gathered(engine, first, n, inputs, outs)
    })
}

/// Evaluates states `first..first + n` of `inputs` on this thread into `outputs`
/// (those states' part of each output), gathering [`CHUNK`] states at a time.
fn gathered(
    engine: &Shared,
    first: usize,
    n: usize,
    inputs: &[ArrayView2<'_, f64>],
    outputs: &mut [&mut [f64]],
) -> Result<()> {
    let out_lens = engine.output_lens();
    let mut buffers: Vec<Vec<f64>> = inputs
        .iter()
        .map(|a| Vec::with_capacity(CHUNK.min(n) * a.ncols()))
        .collect();
    let mut done = 0;
    while done < n {
        let m = CHUNK.min(n - done);
        let start = first + done;
        let mut ins: Vec<&[f64]> = Vec::with_capacity(inputs.len());
        for (a, buffer) in inputs.iter().zip(buffers.iter_mut()) {
            let rows = a.slice(numpy::ndarray::s![start..start + m, ..]);
            match rows.to_slice() {
                Some(s) => ins.push(s),
                None => {
                    buffer.clear();
                    buffer.extend(rows.iter().copied());
                    ins.push(buffer.as_slice());
                }
            }
        }
        let mut outs: Vec<&mut [f64]> = outputs
            .iter_mut()
            .zip(out_lens)
            .map(|(o, &len)| &mut o[done * len..(done + m) * len])
            .collect();
        engine.eval_on_this_thread(m, &ins, &mut outs)?;
        done += m;
    }
    Ok(())
}
