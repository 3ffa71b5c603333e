//! Dense LU with partial pivoting, in place on caller buffers, for the small KKT
//! systems of the active-set fast path ([`super::active_set`]).
//!
//! nalgebra's `LU` takes its matrix by value and keeps its permutation on the heap, so
//! every KKT solve allocated twice. This is the same algorithm in the same operation
//! order (pivot: the first entry of largest |a| in the column; multipliers scaled by the
//! reciprocal pivot; updates `a + (−u·l)`, nalgebra's `(−u·l) + a` up to the commuted sum; unit-lower then upper triangular solves), so
//! it gives nalgebra's bits (tested below) without allocating.

/// Solves `A x = b` in place: `a` is the `dim × dim` matrix in column-major order
/// (overwritten by its LU factors), `b` the right-hand side (overwritten by `x`),
/// `swaps` a scratch buffer of at least `dim` entries. Returns `false` when `U` has a
/// zero diagonal entry (`A` singular), as `nalgebra::LU::solve_mut` does.
pub(super) fn lu_solve(a: &mut [f64], dim: usize, b: &mut [f64], swaps: &mut [usize]) -> bool {
    debug_assert!(a.len() >= dim * dim && b.len() >= dim && swaps.len() >= dim);
    let (a, b) = (&mut a[..dim * dim], &mut b[..dim]);
    for i in 0..dim {
        // Column i from the diagonal down: the first entry of largest |a| is the pivot.
        let (mut piv, mut best) = (i, a[i * dim + i].abs());
        for (r, v) in a[i * dim + i + 1..(i + 1) * dim].iter().enumerate() {
            if v.abs() > best {
                (piv, best) = (i + 1 + r, v.abs());
            }
        }
        swaps[i] = i;
        let diag = a[i * dim + piv];
        if diag == 0.0 {
            continue;
        }
        let inv = 1.0 / diag;
        if piv != i {
            swaps[i] = piv;
            for c in 0..=i {
                a.swap(c * dim + i, c * dim + piv);
            }
        }
        for l in &mut a[i * dim + i + 1..(i + 1) * dim] {
            *l *= inv;
        }
        for k in i + 1..dim {
            let (left, right) = a.split_at_mut(k * dim);
            let col_i = &left[i * dim..(i + 1) * dim];
            let col_k = &mut right[..dim];
            if piv != i {
                col_k.swap(i, piv);
            }
            let u = col_k[i];
            for (x, &l) in col_k[i + 1..].iter_mut().zip(&col_i[i + 1..]) {
                *x += -u * l;
            }
        }
    }
    for (i, &p) in swaps[..dim].iter().enumerate() {
        b.swap(i, p);
    }
    for i in 0..dim.saturating_sub(1) {
        let coeff = b[i];
        let col = &a[i * dim..(i + 1) * dim];
        for (br, &l) in b[i + 1..].iter_mut().zip(&col[i + 1..]) {
            *br += -coeff * l;
        }
    }
    for i in (0..dim).rev() {
        let col = &a[i * dim..(i + 1) * dim];
        let diag = col[i];
        if diag == 0.0 {
            return false;
        }
        let coeff = b[i] / diag;
        b[i] = coeff;
        for (br, &u) in b[..i].iter_mut().zip(&col[..i]) {
            *br += -coeff * u;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn same_bits_as_nalgebra_lu() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..3000 {
            let dim = 1 + case % 12;
            // KKT-like: symmetric with a zero block, some exact zeros and ties.
            let mut m = DMatrix::from_fn(dim, dim, |_, _| next());
            if case % 3 == 0 {
                let k = dim / 2;
                for r in k..dim {
                    for c in k..dim {
                        m[(r, c)] = 0.0;
                    }
                }
                m = &m + m.transpose();
            }
            if case % 7 == 0 {
                m[(0, 0)] = 0.5;
                m[(dim - 1, 0)] = -0.5;
            }
            if case % 11 == 0 && dim > 1 {
                let c0 = m.column(0).into_owned();
                m.set_column(1, &c0); // singular
            }
            let b = DVector::from_fn(dim, |_, _| next());
            let mut want = b.clone();
            let ok_want = m.clone().lu().solve_mut(&mut want);
            let mut a = m.as_slice().to_vec();
            let mut got = b.as_slice().to_vec();
            let mut swaps = vec![0; dim];
            let ok_got = lu_solve(&mut a, dim, &mut got, &mut swaps);
            assert_eq!(ok_got, ok_want, "case {case}");
            if ok_want {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(want.as_slice()), "case {case}: {m}");
            }
        }
    }
}
