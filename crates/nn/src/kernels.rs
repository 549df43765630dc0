//! Dense f32 kernels shared by the layers: matrix–vector products, axpy, tanh, subnormal
//! flush.
//!
//! The passes run inside `pulp::Arch::dispatch`, which compiles them for the best SIMD level
//! the CPU has (AVX2 + FMA on current x86-64) and picks it at run time, so no target-cpu flag
//! is needed. The dot products are written with explicit SIMD vectors (the auto-vectoriser
//! does not keep several independent reduction chains); the element-wise loops are left to
//! the auto-vectoriser. Reductions have a fixed order for a given SIMD level; levels differ
//! in rounding only (FMA, lane count), far below the 1e-5 parity with PyTorch.

use pulp::Simd;

/// Dot products of `R` rows with each of `B` vectors `x[b]`; every row and vector has
/// `x[0].len()` elements. The `R · B` accumulators are independent dependency chains, each load
/// of a row serves `B` vectors and each load of a vector `R` rows.
///
/// Plain loops instead of array `map`: a closure that is not inlined would lose the SIMD
/// target features of the caller.
#[inline(always)]
fn dot_rows<S: Simd, const R: usize, const B: usize>(
    simd: S,
    rows: [&[f32]; R],
    x: [&[f32]; B],
) -> [[f32; R]; B] {
    let n = S::as_simd_f32s(x[0]).0.len();
    // equal lengths let the compiler drop the bounds checks of the inner loop
    let mut x_heads: [&[S::f32s]; B] = [&[]; B];
    let mut x_tails: [&[f32]; B] = [&[]; B];
    for b in 0..B {
        let (head, tail) = S::as_simd_f32s(x[b]);
        x_heads[b] = &head[..n];
        x_tails[b] = tail;
    }
    let mut heads: [&[S::f32s]; R] = [&[]; R];
    let mut tails: [&[f32]; R] = [&[]; R];
    for r in 0..R {
        let (head, tail) = S::as_simd_f32s(rows[r]);
        heads[r] = &head[..n];
        tails[r] = tail;
    }
    let mut acc = [[simd.splat_f32s(0.0); R]; B];
    for j in 0..n {
        for r in 0..R {
            let w = heads[r][j];
            for b in 0..B {
                acc[b][r] = simd.mul_add_e_f32s(w, x_heads[b][j], acc[b][r]);
            }
        }
    }
    // the leftover elements as one masked vector (a scalar loop costs a lane per element)
    if !x_tails[0].is_empty() {
        let mut x_tail = [simd.splat_f32s(0.0); B];
        for b in 0..B {
            x_tail[b] = simd.partial_load_f32s(x_tails[b]);
        }
        for r in 0..R {
            let w = simd.partial_load_f32s(tails[r]);
            for b in 0..B {
                acc[b][r] = simd.mul_add_e_f32s(w, x_tail[b], acc[b][r]);
            }
        }
    }
    let mut out = [[0.0f32; R]; B];
    for b in 0..B {
        for r in 0..R {
            out[b][r] = simd.reduce_sum_f32s(acc[b][r]);
        }
    }
    out
}

/// The dot product of `a` and `b` (equal lengths).
#[inline(always)]
pub(crate) fn dot<S: Simd>(simd: S, a: &[f32], b: &[f32]) -> f32 {
    let [[d]] = dot_rows(simd, [a], [b]);
    d
}

/// Affine map of a batch: `y_b = W x_b + b` for the `x.len() / n_in` samples stored row
/// after row in `x` and `y`; `W` is row-major `[n_out, n_in]`. One sample goes through
/// blocks of eight rows (eight independent dependency chains); a batch through blocks of four
/// rows, each block read from memory once and reused, from L1, for every sample.
#[inline(always)]
pub(crate) fn affine<S: Simd>(
    simd: S,
    w: &[f32],
    b: &[f32],
    n_in: usize,
    x: &[f32],
    y: &mut [f32],
) {
    debug_assert_eq!(w.len(), n_in * b.len());
    debug_assert_eq!(x.len() / n_in, y.len() / b.len());
    if x.len() == n_in {
        affine_one::<S, 8>(simd, w, b, x, y);
    } else {
        affine_batch::<S, 4>(simd, w, b, n_in, x, y);
    }
}

/// [`affine`] of one sample in blocks of `R` rows, leftover rows one at a time.
#[inline(always)]
fn affine_one<S: Simd, const R: usize>(simd: S, w: &[f32], b: &[f32], x: &[f32], y: &mut [f32]) {
    let n_in = x.len();
    let mut w_blocks = w.chunks_exact(R * n_in);
    let mut y_blocks = y.chunks_exact_mut(R);
    let mut b_blocks = b.chunks_exact(R);
    for ((wb, yb), bb) in (&mut w_blocks).zip(&mut y_blocks).zip(&mut b_blocks) {
        let [d] = dot_rows(simd, block_rows::<R>(wb, n_in), [x]);
        add_bias(yb, bb, &d);
    }
    let rows = w_blocks.remainder().chunks_exact(n_in);
    for ((row, yr), br) in rows
        .zip(y_blocks.into_remainder())
        .zip(b_blocks.remainder())
    {
        let [[d]] = dot_rows(simd, [row], [x]);
        *yr = br + d;
    }
}

/// [`affine`] of a batch in blocks of `R` rows, leftover rows one at a time. Samples go
/// through a block two at a time: each load of a weight row then serves two samples, and the
/// `2R` accumulators are enough independent chains to keep both FMA units busy.
#[inline(always)]
fn affine_batch<S: Simd, const R: usize>(
    simd: S,
    w: &[f32],
    b: &[f32],
    n_in: usize,
    x: &[f32],
    y: &mut [f32],
) {
    let n_out = b.len();
    let mut w_blocks = w.chunks_exact(R * n_in);
    let mut i = 0;
    for wb in &mut w_blocks {
        let rows = block_rows::<R>(wb, n_in);
        let bias = &b[i..i + R];
        let mut x_pairs = x.chunks_exact(2 * n_in);
        let mut y_pairs = y.chunks_exact_mut(2 * n_out);
        for (xp, yp) in (&mut x_pairs).zip(&mut y_pairs) {
            let (x0, x1) = xp.split_at(n_in);
            let [d0, d1] = dot_rows(simd, rows, [x0, x1]);
            let (y0, y1) = yp.split_at_mut(n_out);
            for (yb, d) in [(y0, d0), (y1, d1)] {
                add_bias(&mut yb[i..i + R], bias, &d);
            }
        }
        let x_last = x_pairs.remainder();
        let y_last = y_pairs.into_remainder();
        if !x_last.is_empty() {
            let [d] = dot_rows(simd, rows, [x_last]);
            add_bias(&mut y_last[i..i + R], bias, &d);
        }
        i += R;
    }
    for (r, row) in w_blocks.remainder().chunks_exact(n_in).enumerate() {
        for (xb, yb) in x.chunks_exact(n_in).zip(y.chunks_exact_mut(n_out)) {
            let [[d]] = dot_rows(simd, [row], [xb]);
            yb[i + r] = b[i + r] + d;
        }
    }
}

/// `y = b + d`, element by element.
#[inline(always)]
fn add_bias(y: &mut [f32], b: &[f32], d: &[f32]) {
    for ((yr, br), dr) in y.iter_mut().zip(b).zip(d) {
        *yr = br + dr;
    }
}

/// The `R` rows of a block of `R · n_in` weights.
#[inline(always)]
pub(crate) fn block_rows<const R: usize>(block: &[f32], n_in: usize) -> [&[f32]; R] {
    let mut rows: [&[f32]; R] = [&[]; R];
    for (r, row) in rows.iter_mut().zip(block.chunks_exact(n_in)) {
        *r = row;
    }
    rows
}

/// `y += a x`.
#[inline(always)]
pub(crate) fn axpy(a: f32, x: &[f32], y: &mut [f32]) {
    debug_assert_eq!(x.len(), y.len());
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// `y_b += a_b[0] r_0 + a_b[1] r_1 + … + a_b[R−1] r_{R−1}` for `B` samples (∂L/∂x = Wᵀδ over
/// `R` rows of `W`): one pass over the rows and every `y_b`, each element taking the `R`
/// products in row order by fused multiply-adds, each load of a weight serving the `B`
/// samples. Eight rows, then four, give every element the very sums that passes of four rows
/// would (the same multiply-adds in the same order) in half the passes over `y`, and a sample
/// gets the same sums in a pass with others as alone.
#[inline(always)]
pub(crate) fn add_scaled_rows<S: Simd, const R: usize, const B: usize>(
    simd: S,
    a: [[f32; R]; B],
    rows: [&[f32]; R],
    y: [&mut [f32]; B],
) {
    // loops, not array `map`, for the reason given at `dot_rows`
    let mut av = [[simd.splat_f32s(0.0); R]; B];
    for b in 0..B {
        for r in 0..R {
            av[b][r] = simd.splat_f32s(a[b][r]);
        }
    }
    let n = S::as_simd_f32s(rows[0]).0.len();
    let mut y_heads: [&mut [S::f32s]; B] = [(); B].map(|()| &mut [][..]);
    let mut y_tails: [&mut [f32]; B] = [(); B].map(|()| &mut [][..]);
    for (b, yb) in y.into_iter().enumerate() {
        let (head, tail) = S::as_mut_simd_f32s(yb);
        y_heads[b] = &mut head[..n];
        y_tails[b] = tail;
    }
    let mut heads: [&[S::f32s]; R] = [&[]; R];
    let mut tails: [&[f32]; R] = [&[]; R];
    for r in 0..R {
        let (head, tail) = S::as_simd_f32s(rows[r]);
        heads[r] = &head[..n];
        tails[r] = tail;
    }
    for j in 0..n {
        let mut acc = [simd.splat_f32s(0.0); B];
        for b in 0..B {
            acc[b] = y_heads[b][j];
        }
        for r in 0..R {
            let w = heads[r][j];
            for b in 0..B {
                acc[b] = simd.mul_add_e_f32s(av[b][r], w, acc[b]);
            }
        }
        for b in 0..B {
            y_heads[b][j] = acc[b];
        }
    }
    // the leftover elements as one masked vector, in the same order of operations
    if !tails[0].is_empty() {
        let mut acc = [simd.splat_f32s(0.0); B];
        for b in 0..B {
            acc[b] = simd.partial_load_f32s(y_tails[b]);
        }
        for r in 0..R {
            let w = simd.partial_load_f32s(tails[r]);
            for b in 0..B {
                acc[b] = simd.mul_add_e_f32s(av[b][r], w, acc[b]);
            }
        }
        for b in 0..B {
            simd.partial_store_f32s(y_tails[b], acc[b]);
        }
    }
}

/// [`add_scaled_rows`] of `R` rows for every sample of a batch, two samples a pass:
/// `y_s += Σ_r δ_s[r] rows[r]`, `y` holding the samples' `∂L/∂x` row after row, sample `s`'s
/// coefficients `delta[s · stride + r]`. Each load of a weight serves two samples, and each
/// sample's sums are the ones it would get alone.
#[inline(always)]
pub(crate) fn add_scaled_rows_batch<S: Simd, const R: usize>(
    simd: S,
    delta: &[f32],
    stride: usize,
    rows: [&[f32]; R],
    y: &mut [f32],
) {
    let n = rows[0].len();
    let coefficients = |d: &[f32]| {
        let mut a = [0.0f32; R];
        a.copy_from_slice(&d[..R]);
        a
    };
    let mut y_pairs = y.chunks_exact_mut(2 * n);
    let mut d_pairs = delta.chunks(2 * stride);
    for (yp, dp) in (&mut y_pairs).zip(&mut d_pairs) {
        let (y0, y1) = yp.split_at_mut(n);
        let a = [coefficients(dp), coefficients(&dp[stride..])];
        add_scaled_rows(simd, a, rows, [y0, y1]);
    }
    let y_last = y_pairs.into_remainder();
    if let Some(d) = d_pairs.next().filter(|_| !y_last.is_empty()) {
        add_scaled_rows(simd, [coefficients(d)], rows, [y_last]);
    }
}

/// `row_r += c_r x` for four rows by fused multiply-adds: one sample's plain SGD step on four
/// rows of `W ← W − lr δ xᵀ` has `c_r = −lr δ_r`. With `DOT`, also returns each updated row's
/// dot product with `x_next` (the next input's pass through the stepped layer) in
/// [`dot_rows`]' order of operations, so bitwise [`affine`]'s; without, zeros.
#[inline(always)]
pub(crate) fn axpy4_rows<S: Simd, const DOT: bool>(
    simd: S,
    c: [f32; 4],
    x: &[f32],
    x_next: &[f32],
    rows: [&mut [f32]; 4],
) -> [f32; 4] {
    // loops, not array `map`, for the reason given at `dot_rows`
    let mut cv = [simd.splat_f32s(0.0); 4];
    for r in 0..4 {
        cv[r] = simd.splat_f32s(c[r]);
    }
    let (x_head, x_tail) = S::as_simd_f32s(x);
    let n = x_head.len();
    let (next_head, next_tail) = S::as_simd_f32s(x_next);
    let next_head = if DOT { &next_head[..n] } else { next_head };
    let [r0, r1, r2, r3] = rows;
    let (h0, t0) = S::as_mut_simd_f32s(r0);
    let (h1, t1) = S::as_mut_simd_f32s(r1);
    let (h2, t2) = S::as_mut_simd_f32s(r2);
    let (h3, t3) = S::as_mut_simd_f32s(r3);
    let heads = [&mut h0[..n], &mut h1[..n], &mut h2[..n], &mut h3[..n]];
    let mut acc = [simd.splat_f32s(0.0); 4];
    for j in 0..n {
        let xj = x_head[j];
        for r in 0..4 {
            let w = simd.mul_add_e_f32s(cv[r], xj, heads[r][j]);
            heads[r][j] = w;
            if DOT {
                acc[r] = simd.mul_add_e_f32s(w, next_head[j], acc[r]);
            }
        }
    }
    // the leftover elements as one masked vector, in the same order of operations
    if !x_tail.is_empty() {
        let xj = simd.partial_load_f32s(x_tail);
        let next = simd.partial_load_f32s(if DOT { next_tail } else { &[] });
        for (r, tail) in [t0, t1, t2, t3].into_iter().enumerate() {
            let w = simd.mul_add_e_f32s(cv[r], xj, simd.partial_load_f32s(tail));
            simd.partial_store_f32s(tail, w);
            if DOT {
                acc[r] = simd.mul_add_e_f32s(w, next, acc[r]);
            }
        }
    }
    let mut out = [0.0f32; 4];
    if DOT {
        for r in 0..4 {
            out[r] = simd.reduce_sum_f32s(acc[r]);
        }
    }
    out
}

/// A plain SGD step of a minibatch of `B` samples on four rows of `W ← W − lr Σ_b δ_b x_bᵀ`,
/// every weight read and written once for the whole batch: `row_r += rate · g_r`,
/// `rate = −lr`, `g_r = Σ_b δ_br x_b`, each element in the order of operations of forming the
/// gradient row and then stepping it ([`crate::Sgd`]'s update of a row): `g = 0`,
/// `g += δ_br x_bj` sample after sample, then `w += rate · g`, every product and sum rounded on
/// its own, so that the result is that of the row-by-row update bit for bit. `delta[b]` holds
/// sample `b`'s four `δ_br`, `x[b]` its input (as long as a row). With `DOT`, also returns each
/// updated row's dot product with `x_next`, as [`axpy4_rows`] does; without, zeros.
#[inline(always)]
pub(crate) fn sgd4_rows<S: Simd, const B: usize, const DOT: bool>(
    simd: S,
    rate: f32,
    delta: [[f32; 4]; B],
    x: [&[f32]; B],
    x_next: &[f32],
    rows: [&mut [f32]; 4],
) -> [f32; 4] {
    // loops, not array `map`, for the reason given at `dot_rows`
    let rate = simd.splat_f32s(rate);
    let zero = simd.splat_f32s(0.0);
    let mut dv = [[zero; 4]; B];
    let mut x_heads: [&[S::f32s]; B] = [&[]; B];
    let mut x_tails: [&[f32]; B] = [&[]; B];
    for b in 0..B {
        for r in 0..4 {
            dv[b][r] = simd.splat_f32s(delta[b][r]);
        }
        let (head, tail) = S::as_simd_f32s(x[b]);
        x_heads[b] = head;
        x_tails[b] = tail;
    }
    let n = x_heads[0].len();
    for head in &mut x_heads {
        *head = &head[..n];
    }
    let (next_head, next_tail) = S::as_simd_f32s(x_next);
    let next_head = if DOT { &next_head[..n] } else { next_head };
    let [r0, r1, r2, r3] = rows;
    let (h0, t0) = S::as_mut_simd_f32s(r0);
    let (h1, t1) = S::as_mut_simd_f32s(r1);
    let (h2, t2) = S::as_mut_simd_f32s(r2);
    let (h3, t3) = S::as_mut_simd_f32s(r3);
    let heads = [&mut h0[..n], &mut h1[..n], &mut h2[..n], &mut h3[..n]];
    let mut acc = [zero; 4];
    for j in 0..n {
        // loaded once for the four rows (a store to a row would force a reload)
        let mut xj = [zero; B];
        for b in 0..B {
            xj[b] = x_heads[b][j];
        }
        for r in 0..4 {
            let mut g = zero;
            for b in 0..B {
                g = simd.add_f32s(g, simd.mul_f32s(dv[b][r], xj[b]));
            }
            let w = simd.add_f32s(heads[r][j], simd.mul_f32s(rate, g));
            heads[r][j] = w;
            if DOT {
                acc[r] = simd.mul_add_e_f32s(w, next_head[j], acc[r]);
            }
        }
    }
    // the leftover elements as one masked vector, in the same order of operations
    if !t0.is_empty() {
        let mut xj = [zero; B];
        for b in 0..B {
            xj[b] = simd.partial_load_f32s(x_tails[b]);
        }
        let next = simd.partial_load_f32s(if DOT { next_tail } else { &[] });
        for (r, tail) in [t0, t1, t2, t3].into_iter().enumerate() {
            let mut g = zero;
            for b in 0..B {
                g = simd.add_f32s(g, simd.mul_f32s(dv[b][r], xj[b]));
            }
            let w = simd.add_f32s(simd.partial_load_f32s(tail), simd.mul_f32s(rate, g));
            simd.partial_store_f32s(tail, w);
            if DOT {
                acc[r] = simd.mul_add_e_f32s(w, next, acc[r]);
            }
        }
    }
    let mut out = [0.0f32; 4];
    if DOT {
        for r in 0..4 {
            out[r] = simd.reduce_sum_f32s(acc[r]);
        }
    }
    out
}

/// Flushes a subnormal value to zero (keeps zero, normal values, infinities and NaN).
///
/// x86 computes on subnormal operands through slow microcode assists; state that decays
/// geometrically (Adam moments, gradients of a saturated net) would otherwise slow an online
/// loop several-fold. This mirrors `torch.set_flush_denormal(True)` for the values it is
/// applied to.
#[inline(always)]
pub(crate) fn flush(x: f32) -> f32 {
    if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x }
}

/// tanh(x) rounds to ±1 in f32 beyond this magnitude; the rational form is clamped there.
const TANH_CLAMP: f32 = 7.998_811_7;
/// The odd numerator's coefficients α₁, α₃, …, α₁₃ (see [`tanh`]).
const TANH_P: [f32; 7] = [
    4.893_524_6e-3,
    6.372_619_3e-4,
    1.485_722_4e-5,
    5.122_297e-8,
    -8.604_672e-11,
    2.000_188e-13,
    -2.760_768_5e-16,
];
/// The even denominator's coefficients β₀, β₂, β₄, β₆ (see [`tanh`]).
const TANH_Q: [f32; 4] = [4.893_525e-3, 2.268_434_6e-3, 1.185_347e-4, 1.198_258_4e-6];

/// tanh of one value, within 6 ulp of the correctly rounded result (the kernels' test
/// measures it on a dense grid).
///
/// Eigen's single-precision rational approximation (`ptanh_float`, numerator of degree 13,
/// denominator of degree 6): `tanh(x) ≈ x·P(x²) / Q(x²)` on `|x| ≤ 7.9988`, with `P` of degree
/// 6 and `Q` of degree 3 in `x²` evaluated by Horner's rule in fused multiply-adds, so one
/// division and no exponential; the input is clamped to that range (beyond it the value rounds
/// to ±1). Odd by construction (`tanh(−x)` is `−tanh(x)` bit for bit, −0 stays −0); NaN stays
/// NaN. Branch-free, so a slice loop vectorises.
#[inline(always)]
pub(crate) fn tanh(x: f32) -> f32 {
    // `clamp` propagates NaN
    let c = x.clamp(-TANH_CLAMP, TANH_CLAMP);
    let t = c * c;
    let [p1, p3, p5, p7, p9, p11, p13] = TANH_P;
    let mut p = t.mul_add(p13, p11);
    for coefficient in [p9, p7, p5, p3, p1] {
        p = t.mul_add(p, coefficient);
    }
    let [q0, q2, q4, q6] = TANH_Q;
    let mut q = t.mul_add(q6, q4);
    for coefficient in [q2, q0] {
        q = t.mul_add(q, coefficient);
    }
    c * p / q
}

/// Applies [`tanh`] to every element.
#[inline(always)]
pub(crate) fn tanh_in_place(v: &mut [f32]) {
    for x in v.iter_mut() {
        *x = tanh(*x);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// Distance in units in the last place between an f32 and an f64 reference.
    fn ulps(got: f32, reference: f64) -> f64 {
        let r32 = reference as f32;
        let spacing = f64::from(f32::from_bits(r32.abs().to_bits() + 1) - r32.abs());
        (f64::from(got) - reference).abs() / spacing
    }

    /// tanh over a slice inside a pulp dispatch: the SIMD level the passes use, FMA where the
    /// CPU has it.
    struct TanhSlice<'a>(&'a mut [f32]);

    impl pulp::WithSimd for TanhSlice<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _simd: S) {
            tanh_in_place(self.0);
        }
    }

    #[test]
    fn tanh_is_within_six_ulp_of_f64_tanh_on_a_dense_grid_and_odd() {
        // every 6e-5 on [−12, 12], both sides of the clamp
        let grid: Vec<f32> = (-200_000..=200_000).map(|i| i as f32 * 6.0e-5).collect();
        let mut dispatched = grid.clone();
        pulp::Arch::new().dispatch(TanhSlice(&mut dispatched));
        let mut worst = 0.0f64;
        let mut worst_x = 0.0f32;
        for (&x, &yd) in grid.iter().zip(&dispatched) {
            let y = tanh(x);
            // mul_add rounds once on every level, so the levels agree bit for bit
            assert_eq!(y.to_bits(), yd.to_bits(), "x = {x}");
            assert_eq!(tanh(-x).to_bits(), (-y).to_bits(), "odd at x = {x}");
            assert!(y.abs() <= 1.0, "|tanh({x})| = {y} > 1");
            let e = ulps(y, f64::from(x).tanh());
            if e > worst {
                worst = e;
                worst_x = x;
            }
        }
        // the rational fit's error and the rounding of its twelve operations, worst here
        // 5.8 ulp (3.5e-7) near |x| = 7.15; the bound is 25 times inside the 1e-5 parity with
        // PyTorch that the nets are tested to
        assert!(worst <= 6.0, "tanh off by {worst} ulp at x = {worst_x}");
    }

    #[test]
    fn tanh_handles_tiny_huge_and_nan_inputs() {
        for &x in &[1e-30f32, -3e-12, 9.5, 50.0, -1e30, f32::INFINITY] {
            let e = ulps(tanh(x), f64::from(x).tanh());
            assert!(e <= 6.0, "x = {x}: {e} ulp");
        }
        assert!(tanh(f32::NAN).is_nan());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f32).to_bits());
    }

    #[test]
    fn affine_matches_f64_reference_for_ragged_sizes() {
        // 19 rows: two blocks of 8 and three leftover rows for one sample, four blocks of 4
        // and three leftover rows for a batch, whose samples go in pairs and one alone;
        // 19 inputs: two SIMD chunks and a tail.
        let (n_out, n_in) = (19, 19);
        let w: Vec<f32> = (0..n_out * n_in)
            .map(|k| ((k * 37 % 23) as f32 - 11.0) * 0.05)
            .collect();
        let b: Vec<f32> = (0..n_out).map(|k| k as f32 * 0.1 - 0.3).collect();
        for batch in [1, 2, 3] {
            let x: Vec<f32> = (0..batch * n_in)
                .map(|k| ((k * 13 % 7) as f32 - 3.0) * 0.25)
                .collect();
            let mut y = vec![0.0; batch * n_out];
            affine(pulp::Scalar::new(), &w, &b, n_in, &x, &mut y);
            let mut y_simd = vec![0.0; batch * n_out];
            pulp::Arch::new().dispatch(Matvec {
                w: &w,
                b: &b,
                n_in,
                x: &x,
                y: &mut y_simd,
            });
            for (a, s) in y.iter().zip(&y_simd) {
                assert!((a - s).abs() < 1e-5, "{a} vs {s}");
            }
            for s in 0..batch {
                for i in 0..n_out {
                    let reference: f64 = f64::from(b[i])
                        + (0..n_in)
                            .map(|j| f64::from(w[i * n_in + j]) * f64::from(x[s * n_in + j]))
                            .sum::<f64>();
                    let got = f64::from(y[s * n_out + i]);
                    assert!(
                        (got - reference).abs() < 1e-5,
                        "sample {s}, row {i}: {got} vs {reference}"
                    );
                }
            }
        }
    }

    struct Matvec<'a> {
        w: &'a [f32],
        b: &'a [f32],
        n_in: usize,
        x: &'a [f32],
        y: &'a mut [f32],
    }

    impl pulp::WithSimd for Matvec<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            affine(simd, self.w, self.b, self.n_in, self.x, self.y);
        }
    }

    /// `add_scaled_rows` of four rows, on 11-element rows (a SIMD chunk and a tail at every
    /// level).
    struct AddScaledRows<'a> {
        a: [f32; 4],
        rows: &'a [Vec<f32>],
        y: &'a mut [f32],
    }

    impl pulp::WithSimd for AddScaledRows<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            let rows: [&[f32]; 4] = std::array::from_fn(|r| &self.rows[r][..]);
            add_scaled_rows(simd, [self.a], rows, [self.y]);
        }
    }

    #[test]
    fn add_scaled_rows_adds_four_scaled_rows() {
        let rows: Vec<Vec<f32>> = (0..4)
            .map(|r| (0..11).map(|j| (r * 11 + j) as f32 * 0.5).collect())
            .collect();
        let a = [0.5f32, -1.0, 2.0, 0.25];
        for simd in [false, true] {
            let mut y = vec![1.0f32; 11];
            let pass = AddScaledRows {
                a,
                rows: &rows,
                y: &mut y,
            };
            if simd {
                pulp::Arch::new().dispatch(pass);
            } else {
                pulp::WithSimd::with_simd(pass, pulp::Scalar::new());
            }
            for j in 0..11 {
                let reference: f64 = 1.0
                    + (0..4)
                        .map(|r| f64::from(a[r]) * f64::from(rows[r][j]))
                        .sum::<f64>();
                assert!((f64::from(y[j]) - reference).abs() < 1e-5, "y[{j}]");
            }
        }
        let mut y1 = vec![1.0f32; 11];
        axpy(2.0, &rows[1], &mut y1);
        assert_eq!(y1[3], 1.0 + 2.0 * rows[1][3]);
    }

    /// Four 11-element rows (a SIMD chunk and a tail at every level) stepped for a batch of
    /// `x.len() / 11` samples, `axpy4_rows` for one sample, `sgd4_rows` for two to four, with
    /// the dot products of the updated rows with `x_next`.
    struct Step4Rows<'a> {
        rate: f32,
        delta: &'a [[f32; 4]],
        x: &'a [f32],
        x_next: &'a [f32],
        rows: &'a mut [Vec<f32>],
    }

    impl pulp::WithSimd for Step4Rows<'_> {
        type Output = [f32; 4];
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> [f32; 4] {
            let Self {
                rate,
                delta,
                x,
                x_next,
                rows,
            } = self;
            let [r0, r1, r2, r3] = rows else {
                return [f32::NAN; 4];
            };
            let rows = [&mut r0[..], &mut r1[..], &mut r2[..], &mut r3[..]];
            let xb = |b: usize| &x[b * 11..(b + 1) * 11];
            match delta.len() {
                1 => {
                    let c = delta[0].map(|d| rate * d);
                    axpy4_rows::<S, true>(simd, c, x, x_next, rows)
                }
                2 => {
                    let d = [delta[0], delta[1]];
                    sgd4_rows::<S, 2, true>(simd, rate, d, [xb(0), xb(1)], x_next, rows)
                }
                3 => {
                    let d = [delta[0], delta[1], delta[2]];
                    let x = [xb(0), xb(1), xb(2)];
                    sgd4_rows::<S, 3, true>(simd, rate, d, x, x_next, rows)
                }
                _ => {
                    let d = [delta[0], delta[1], delta[2], delta[3]];
                    let x = [xb(0), xb(1), xb(2), xb(3)];
                    sgd4_rows::<S, 4, true>(simd, rate, d, x, x_next, rows)
                }
            }
        }
    }

    #[test]
    fn one_sample_steps_by_fused_multiply_adds_and_a_batch_as_the_gradient_row_then_the_step() {
        let rows: Vec<Vec<f32>> = (0..4)
            .map(|r| {
                (0..11)
                    .map(|j| ((r * 11 + j) as f32 * 0.37).sin())
                    .collect()
            })
            .collect();
        let x_next: Vec<f32> = (0..11).map(|j| 0.75 - (j % 3) as f32 * 0.5).collect();
        let rate = -0.05f32;
        let bits =
            |v: &[Vec<f32>]| -> Vec<u32> { v.iter().flatten().map(|w| w.to_bits()).collect() };
        for batch in 1..=4 {
            let x: Vec<f32> = (0..batch * 11)
                .map(|k| ((k * 13 % 7) as f32 - 3.0) * 0.25)
                .collect();
            let delta: Vec<[f32; 4]> = (0..batch)
                .map(|b| std::array::from_fn(|r| ((b * 4 + r) as f32 * 0.7).cos()))
                .collect();
            // the same operations one element at a time: one sample's `w + (rate δ) x` by a
            // fused multiply-add where the level has FMA (f32::mul_add rounds once), a
            // product and a sum on the scalar level; a batch's gradient row `g = 0, g += δ x`
            // sample by sample, then `w + rate g`, on every level
            let expected = |fused: bool| {
                let mut expected = rows.clone();
                for (r, row) in expected.iter_mut().enumerate() {
                    for (j, w) in row.iter_mut().enumerate() {
                        let xbj = |b: usize| x[b * 11 + j];
                        if batch == 1 {
                            let c = rate * delta[0][r];
                            *w = if fused {
                                c.mul_add(xbj(0), *w)
                            } else {
                                c * xbj(0) + *w
                            };
                        } else {
                            let g = (0..batch).fold(0.0f32, |g, b| g + delta[b][r] * xbj(b));
                            *w += rate * g;
                        }
                    }
                }
                expected
            };
            let run = |simd: bool| {
                let mut updated = rows.clone();
                let pass = Step4Rows {
                    rate,
                    delta: &delta,
                    x: &x,
                    x_next: &x_next,
                    rows: &mut updated,
                };
                let dots = if simd {
                    pulp::Arch::new().dispatch(pass)
                } else {
                    pulp::WithSimd::with_simd(pass, pulp::Scalar::new())
                };
                (updated, dots)
            };
            let (scalar, _) = run(false);
            assert_eq!(
                bits(&scalar),
                bits(&expected(false)),
                "batch {batch}, scalar"
            );
            let (updated, dots) = run(true);
            #[cfg(target_arch = "x86_64")]
            if pulp::x86::V3::try_new().is_some() {
                assert_eq!(bits(&updated), bits(&expected(true)), "batch {batch}, AVX2");
            }
            for r in 0..4 {
                let reference: f64 = (0..11)
                    .map(|j| f64::from(updated[r][j]) * f64::from(x_next[j]))
                    .sum();
                assert!(
                    (f64::from(dots[r]) - reference).abs() < 1e-5,
                    "batch {batch}, row {r}"
                );
            }
        }
    }

    /// Eight rows in one pass and the same rows in two passes of four, on 19-element rows.
    struct EightAndTwoFours<'a> {
        a: [f32; 8],
        rows: &'a [Vec<f32>],
    }

    impl pulp::WithSimd for EightAndTwoFours<'_> {
        type Output = (Vec<f32>, Vec<f32>);
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> (Vec<f32>, Vec<f32>) {
            let rows: [&[f32]; 8] = std::array::from_fn(|r| &self.rows[r][..]);
            let mut once = vec![0.5f32; 19];
            add_scaled_rows(simd, [self.a], rows, [&mut once[..]]);
            let mut twice = vec![0.5f32; 19];
            for half in 0..2 {
                let a: [f32; 4] = std::array::from_fn(|r| self.a[4 * half + r]);
                let rows: [&[f32]; 4] = std::array::from_fn(|r| rows[4 * half + r]);
                add_scaled_rows(simd, [a], rows, [&mut twice[..]]);
            }
            (once, twice)
        }
    }

    #[test]
    fn eight_scaled_rows_in_one_pass_are_bitwise_two_passes_of_four() {
        let rows: Vec<Vec<f32>> = (0..8)
            .map(|r| {
                (0..19)
                    .map(|j| ((r * 19 + j) as f32 * 0.37).sin())
                    .collect()
            })
            .collect();
        let a = [0.3f32, -1.7, 2.2, 0.01, -0.6, 1.1, 3.3, -2.9];
        let (once, twice) = pulp::Arch::new().dispatch(EightAndTwoFours { a, rows: &rows });
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&once), bits(&twice));
        // and the sums are the rows' (the passes did add them)
        for j in 0..19 {
            let reference: f64 = 0.5
                + (0..8)
                    .map(|r| f64::from(a[r]) * f64::from(rows[r][j]))
                    .sum::<f64>();
            assert!((f64::from(once[j]) - reference).abs() < 1e-5, "y[{j}]");
        }
    }

    #[test]
    fn flush_zeroes_only_subnormals() {
        assert_eq!(flush(f32::MIN_POSITIVE / 2.0), 0.0);
        assert_eq!(flush(-f32::MIN_POSITIVE / 4.0), 0.0);
        assert_eq!(flush(f32::MIN_POSITIVE), f32::MIN_POSITIVE);
        assert_eq!(flush(-1.5), -1.5);
        assert!(flush(f32::NAN).is_nan());
    }
}
