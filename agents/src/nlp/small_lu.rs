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
    let at = |r: usize, c: usize| r + c * dim;
    for i in 0..dim {
        let (mut piv, mut best) = (i, a[at(i, i)].abs());
        for r in i + 1..dim {
            let v = a[at(r, i)].abs();
            if v > best {
                (piv, best) = (r, v);
            }
        }
        swaps[i] = i;
        let diag = a[at(piv, i)];
        if diag == 0.0 {
            continue;
        }
        let inv = 1.0 / diag;
        if piv != i {
            swaps[i] = piv;
            for c in 0..=i {
                a.swap(at(i, c), at(piv, c));
            }
        }
        for r in i + 1..dim {
            a[at(r, i)] *= inv;
        }
        for k in i + 1..dim {
            if piv != i {
                a.swap(at(i, k), at(piv, k));
            }
            let u = a[at(i, k)];
            for r in i + 1..dim {
                a[at(r, k)] += -u * a[at(r, i)];
            }
        }
    }
    for (i, &p) in swaps[..dim].iter().enumerate() {
        b.swap(i, p);
    }
    for i in 0..dim.saturating_sub(1) {
        let coeff = b[i];
        for r in i + 1..dim {
            b[r] += -coeff * a[at(r, i)];
        }
    }
    for i in (0..dim).rev() {
        let diag = a[at(i, i)];
        if diag == 0.0 {
            return false;
        }
        let coeff = b[i] / diag;
        b[i] = coeff;
        for r in 0..i {
            b[r] += -coeff * a[at(r, i)];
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
