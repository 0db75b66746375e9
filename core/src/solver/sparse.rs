//! Sparse LU factorisation on a fixed structure, real and complex.
//!
//! The iteration matrices of the integrator, `c I - J`, have the structure of
//! the system's Jacobian plus the diagonal, and that structure never changes.
//! [`Symbolic::new`] does all structural work once: it orders the unknowns by
//! minimum degree on the symmetrised structure (leaves first, so a chain or a
//! tree of components, as in a lumped hydraulic circuit, eliminates with no
//! fill at all), computes the fill-in, assigns every entry of `L + U` a slot in
//! a flat value array and records every elimination update as a precomputed
//! slot triple. [`Symbolic::factor`] is then a straight loop over those triples
//! and [`Symbolic::solve`] one pass over each triangle: no search, no
//! indexing by row and column, no allocation.
//!
//! The pivots are the diagonal entries in the chosen order (static pivoting),
//! which is backward stable as long as the factors do not grow: the computed
//! solution of `A x = b` solves `(A + E) x = b` with `|E| <= c eps |L| |U|`
//! (Higham, *Accuracy and Stability of Numerical Algorithms*, Thm 9.4). The
//! factorisation therefore measures the growth row by row on vectors of the
//! unknowns' typical magnitudes `w`, `(|L| |U| w)_i / (|A| w)_i`, and fails
//! with [`Singular`] if it exceeds [`GROWTH_LIMIT`] or a pivot is zero or not
//! finite; the caller then falls back to dense LU with partial pivoting
//! ([`super::lu`]). Tiny pivots with large multipliers below them, which
//! partial pivoting would swap away, show up as exactly this growth.
//!
//! ```
//! use fmu_core::solver::sparse::Symbolic;
//!
//! // A tridiagonal 4 x 4 matrix: 4 I plus -1 next to the diagonal.
//! let mut pattern = Vec::new();
//! for i in 0..4usize {
//!     pattern.push((i, i));
//!     if i > 0 { pattern.push((i, i - 1)); pattern.push((i - 1, i)); }
//! }
//! let s = Symbolic::new(4, &pattern).unwrap();
//! assert_eq!(s.fill_in(), 0);                       // a chain eliminates without fill
//! let mut vals = vec![0.0; s.slots()];
//! for &(i, j) in &pattern {
//!     vals[s.slot(i, j).unwrap()] = if i == j { 4.0 } else { -1.0 };
//! }
//! let mut work = vec![0.0; 2 * 4];
//! s.factor(&mut vals, &[1.0; 4], &mut work).unwrap();
//! let mut b = [3.0, 2.0, 2.0, 3.0];                 // A (1, 1, 1, 1)
//! s.solve(&vals, &mut b);
//! for v in b { assert!((v - 1.0).abs() < 1e-14); }
//! ```

// `!(a <= b)` is meant: a NaN growth must fail the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use super::lu::Singular;
pub use super::scalar::Scalar;
use std::collections::HashMap;

/// Largest accepted growth `(|L| |U| w)_i / (|A| w)_i` of a factorisation:
/// a componentwise backward error of at most about `1e6 eps`, 2e-10, far
/// below what a simplified Newton iteration notices.
pub const GROWTH_LIMIT: f64 = 1e6;

/// The structure of a square sparse matrix and its LU factors, with the
/// elimination order and every update precomputed.
///
/// Plain data, derived from the pattern alone (so it need not be serialized:
/// the same pattern gives the same `Symbolic`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Symbolic {
    n: usize,
    /// Pivot sequence: `order[k]` is the unknown eliminated at step `k`.
    order: Vec<u32>,
    /// Slot of each diagonal entry, by unknown (the pivot of step `k` is slot `k`).
    diag: Vec<u32>,
    /// Per step `k`: the rows `i` of column `p = order[k]` below the pivot
    /// (eliminated later), `lower[lower_ptr[k]..lower_ptr[k + 1]]`; entry `a`
    /// of `lower` is slot `n + a`.
    lower_ptr: Vec<u32>,
    lower: Vec<u32>,
    /// Per step `k`: the slots of row `p` right of the pivot (columns eliminated later).
    upper_ptr: Vec<u32>,
    upper: Vec<u32>,
    /// Per step `k`: the rows `i` of column `p` above the pivot (eliminated
    /// earlier), for the back substitution; entry `c` is slot `n + lower.len() + c`.
    ucol_ptr: Vec<u32>,
    ucol: Vec<u32>,
    /// For step `k`, lower entry `a`, upper entry `b`: the slot updated by
    /// `l_a u_b`, row-major over `(a, b)`, all steps concatenated.
    update: Vec<u32>,
    /// Row and column of every slot (the symmetrised, filled structure), in slot order.
    slot_row: Vec<u32>,
    slot_col: Vec<u32>,
    /// Entries added by the elimination beyond the symmetrised pattern.
    fill: usize,
}

/// Symmetrised adjacency of `pattern` (without the diagonal) as sorted sets.
fn symmetrised_adjacency(n: usize, pattern: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(i, j) in pattern {
        if i != j {
            adj[i].push(j);
            adj[j].push(i);
        }
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// An elimination order and the structure it fills.
struct Elimination {
    /// `order[k]`: the unknown eliminated at step `k`.
    order: Vec<u32>,
    /// `rank[p]`: the step at which unknown `p` is eliminated.
    rank: Vec<usize>,
    /// For every unknown, its neighbours at elimination time.
    filled: Vec<Vec<usize>>,
}

/// Minimum degree on the elimination graph of the symmetric adjacency `graph` (ties:
/// lowest index). The neighbours of the pivot become a clique; what is added is fill.
fn minimum_degree(mut graph: Vec<Vec<usize>>) -> Elimination {
    let n = graph.len();
    let mut eliminated = vec![false; n];
    let mut rank = vec![0usize; n];
    let mut order = Vec::with_capacity(n);
    let mut filled: Vec<Vec<usize>> = vec![Vec::new(); n];
    for k in 0..n {
        let p = (0..n).filter(|&v| !eliminated[v]).min_by_key(|&v| (graph[v].len(), v)).expect("an unknown is left");
        eliminated[p] = true;
        rank[p] = k;
        order.push(p as u32);
        let nbrs = std::mem::take(&mut graph[p]);
        for &a in &nbrs {
            let g = &mut graph[a];
            g.retain(|&v| v != p);
            for &b in &nbrs {
                if b != a {
                    if let Err(pos) = g.binary_search(&b) {
                        g.insert(pos, b);
                    }
                }
            }
        }
        filled[p] = nbrs;
    }
    Elimination { order, rank, filled }
}

/// The structure of the factors, step by step.
struct Triangles {
    /// L's column of step `k` (the rows below the pivot): `lower[lower_ptr[k]..lower_ptr[k + 1]]`.
    lower_ptr: Vec<u32>,
    lower: Vec<u32>,
    /// U's column of step `k` (the rows above the pivot): `ucol[ucol_ptr[k]..ucol_ptr[k + 1]]`.
    ucol_ptr: Vec<u32>,
    ucol: Vec<u32>,
    /// For every unknown, its later neighbours in elimination order.
    later_of: Vec<Vec<usize>>,
}

/// L's and U's columns from the filled structure, in the loop order of factor and solve.
fn triangles(el: &Elimination) -> Triangles {
    let n = el.order.len();
    let mut lower_ptr = vec![0u32];
    let mut lower = Vec::new();
    let mut ucol_ptr = vec![0u32];
    let mut ucol = Vec::new();
    let mut later_of: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &p in &el.order {
        let p = p as usize;
        // Later neighbours in elimination order (the loop order of factor and solve).
        let mut later: Vec<usize> = el.filled[p].clone();
        later.sort_by_key(|&v| el.rank[v]);
        lower.extend(later.iter().map(|&i| i as u32));
        lower_ptr.push(lower.len() as u32);
        later_of[p] = later;
    }
    // U's column p: the earlier unknowns that had p as a later neighbour.
    let mut earlier_of: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &q in &el.order {
        for &p in &later_of[q as usize] {
            earlier_of[p].push(q as usize);
        }
    }
    for &p in &el.order {
        ucol.extend(earlier_of[p as usize].iter().map(|&i| i as u32));
        ucol_ptr.push(ucol.len() as u32);
    }
    Triangles { lower_ptr, lower, ucol_ptr, ucol, later_of }
}

/// The slot of every entry, laid out for the solves: the pivots in elimination order,
/// then L column by column (step order), then U column by column, so that both
/// substitutions read the values front to back.
fn slot_map(
    order: &[u32],
    lower_ptr: &[u32],
    lower: &[u32],
    ucol_ptr: &[u32],
    ucol: &[u32],
) -> HashMap<(usize, usize), u32> {
    let n = order.len();
    let mut slot_of: HashMap<(usize, usize), u32> = HashMap::new();
    for (k, &p) in order.iter().enumerate() {
        slot_of.insert((p as usize, p as usize), k as u32);
    }
    for (k, &p) in order.iter().enumerate() {
        for a in lower_ptr[k]..lower_ptr[k + 1] {
            slot_of.insert((lower[a as usize] as usize, p as usize), (n + a as usize) as u32);
        }
    }
    for (k, &p) in order.iter().enumerate() {
        for c in ucol_ptr[k]..ucol_ptr[k + 1] {
            slot_of.insert((ucol[c as usize] as usize, p as usize), (n + lower.len() + c as usize) as u32);
        }
    }
    slot_of
}

impl Symbolic {
    /// The structure of an `n x n` matrix whose nonzeros may sit at the
    /// `(row, col)` positions of `pattern` (repeats allowed; the diagonal is
    /// always included). Fails if an index is out of range.
    pub fn new(n: usize, pattern: &[(usize, usize)]) -> Result<Symbolic, &'static str> {
        if pattern.iter().any(|&(i, j)| i >= n || j >= n) {
            return Err("sparsity pattern entry outside the matrix");
        }
        if n > u32::MAX as usize / 4 {
            return Err("matrix too large for a sparse pattern");
        }
        let adj = symmetrised_adjacency(n, pattern);
        let symmetric_entries: usize = n + adj.iter().map(Vec::len).sum::<usize>();
        let elimination = minimum_degree(adj);
        let Triangles { lower_ptr, lower, ucol_ptr, ucol, later_of } = triangles(&elimination);
        let Elimination { order, rank, .. } = elimination;
        let slot_of = slot_map(&order, &lower_ptr, &lower, &ucol_ptr, &ucol);
        let slots = slot_of.len();
        debug_assert_eq!(slots, n + lower.len() + ucol.len());
        let fill = slots - symmetric_entries;
        let diag: Vec<u32> = (0..n).map(|i| rank[i] as u32).collect();
        let mut upper_ptr = vec![0u32];
        let mut upper = Vec::new();
        let mut update = Vec::new();
        for &p in &order {
            let p = p as usize;
            let later = &later_of[p];
            upper.extend(later.iter().map(|&j| slot_of[&(p, j)]));
            upper_ptr.push(upper.len() as u32);
            for &i in later {
                for &j in later {
                    update.push(slot_of[&(i, j)]);
                }
            }
        }
        let (mut slot_row, mut slot_col) = (vec![0u32; slots], vec![0u32; slots]);
        for (&(i, j), &s) in &slot_of {
            slot_row[s as usize] = i as u32;
            slot_col[s as usize] = j as u32;
        }
        Ok(Symbolic {
            n,
            order,
            diag,
            lower_ptr,
            lower,
            upper_ptr,
            upper,
            ucol_ptr,
            ucol,
            update,
            slot_row,
            slot_col,
            fill,
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Length of the value array: entries of `L + U` (structure symmetrised and filled).
    pub fn slots(&self) -> usize {
        self.slot_row.len()
    }

    /// Entries the elimination adds to the symmetrised pattern.
    pub fn fill_in(&self) -> usize {
        self.fill
    }

    /// Slot of entry `(i, j)`, if it is part of the structure (a linear search:
    /// for filling values, not for loops).
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        self.entries().find(|&(r, c, _)| (r, c) == (i, j)).map(|(_, _, s)| s)
    }

    /// Every `(row, col, slot)` of the structure, in slot order.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.slot_row.iter().zip(&self.slot_col).enumerate().map(|(s, (&i, &j))| (i as usize, j as usize, s))
    }

    /// Slot of diagonal entry `i`.
    #[inline]
    pub fn diag_slot(&self, i: usize) -> usize {
        self.diag[i] as usize
    }

    /// Factor in place: `vals` (one value per slot) becomes `L` (unit lower,
    /// multipliers in the lower slots) and `U`, with the reciprocals of the
    /// pivots in the diagonal slots. `weights` are the typical
    /// magnitudes of the unknowns (`n` entries, > 0) for the growth test,
    /// `work` is scratch of `2 n`. Fails with [`Singular`] (naming the unknown)
    /// if a pivot is zero or not finite or the growth exceeds
    /// [`GROWTH_LIMIT`]; `vals` is then unspecified. Fails without doing
    /// anything if a length is wrong.
    pub fn factor<T: Scalar>(&self, vals: &mut [T], weights: &[f64], work: &mut [f64]) -> Result<(), Singular> {
        let n = self.n;
        if vals.len() != self.slots() || weights.len() != n || work.len() < 2 * n {
            return Err(Singular { column: 0 });
        }
        let (aw, luw) = work.split_at_mut(n);
        self.abs_times(vals, weights, aw);
        let mut upd = 0usize;
        for k in 0..n {
            let p = self.order[k] as usize;
            luw[p] = self.pivot(vals, k, weights[p])?;
            let lower = self.scale_lower(vals, k);
            for a in lower {
                self.update_row(vals, vals[a], k, upd);
                upd += self.lower_len(k);
            }
        }
        self.growth(vals, weights, aw, luw)
    }

    /// [`factor`](Self::factor) of two matrices of this structure at once (the real and
    /// the complex iteration matrix): one pass over the elimination's slot lists for both,
    /// each factor bit for bit as alone. `work` is scratch of `4 n`; each result is the one
    /// [`factor`](Self::factor) would give (a factor that fails goes on with unspecified
    /// values while the other is completed).
    pub fn factor_pair<T: Scalar, U: Scalar>(
        &self,
        va: &mut [T],
        vb: &mut [U],
        weights: &[f64],
        work: &mut [f64],
    ) -> (Result<(), Singular>, Result<(), Singular>) {
        let n = self.n;
        if va.len() != self.slots() || vb.len() != self.slots() || weights.len() != n || work.len() < 4 * n {
            return (Err(Singular { column: 0 }), Err(Singular { column: 0 }));
        }
        let (wa, wb) = work.split_at_mut(2 * n);
        let ((awa, luwa), (awb, luwb)) = (wa.split_at_mut(n), wb[..2 * n].split_at_mut(n));
        self.abs_times(va, weights, awa);
        self.abs_times(vb, weights, awb);
        let (mut ra, mut rb) = (Ok(()), Ok(()));
        let mut upd = 0usize;
        for k in 0..n {
            let p = self.order[k] as usize;
            match self.pivot(va, k, weights[p]) {
                Ok(v) => luwa[p] = v,
                Err(e) => ra = ra.and(Err(e)),
            }
            match self.pivot(vb, k, weights[p]) {
                Ok(v) => luwb[p] = v,
                Err(e) => rb = rb.and(Err(e)),
            }
            let lower = self.scale_lower(va, k);
            self.scale_lower(vb, k);
            for a in lower {
                self.update_row_pair(va, va[a], vb, vb[a], k, upd);
                upd += self.lower_len(k);
            }
        }
        let ra = ra.and_then(|_| self.growth(va, weights, awa, luwa));
        let rb = rb.and_then(|_| self.growth(vb, weights, awb, luwb));
        (ra, rb)
    }

    /// `aw = |A| w` before the factorisation overwrites `A`.
    fn abs_times<T: Scalar>(&self, vals: &[T], weights: &[f64], aw: &mut [f64]) {
        aw.iter_mut().for_each(|v| *v = 0.0);
        for ((v, &i), &j) in vals.iter().zip(&self.slot_row).zip(&self.slot_col) {
            aw[i as usize] += v.modulus() * weights[j as usize];
        }
    }

    /// The pivot of step `k`, replaced by its reciprocal (no later step reads an earlier
    /// pivot); returns `|u_pp| w_p`, which starts the growth sum of its row.
    #[inline]
    fn pivot<T: Scalar>(&self, vals: &mut [T], k: usize, weight: f64) -> Result<f64, Singular> {
        let d = vals[k];
        let m = d.modulus();
        if !(m > 0.0 && m.is_finite()) {
            return Err(Singular { column: self.order[k] as usize });
        }
        vals[k] = d.recip();
        Ok(m * weight)
    }

    /// Number of entries of L's column (and U's row) of step `k`.
    #[inline]
    fn lower_len(&self, k: usize) -> usize {
        (self.lower_ptr[k + 1] - self.lower_ptr[k]) as usize
    }

    /// Scale L's column of step `k` by the pivot's reciprocal; its slots.
    #[inline]
    fn scale_lower<T: Scalar>(&self, vals: &mut [T], k: usize) -> std::ops::Range<usize> {
        let n = self.n;
        let inv = vals[k];
        let (l0, l1) = (self.lower_ptr[k] as usize, self.lower_ptr[k + 1] as usize);
        for v in &mut vals[n + l0..n + l1] {
            *v *= inv;
        }
        n + l0..n + l1
    }

    /// Subtract `l` times U's row of step `k` from the slots `update[upd..]`.
    #[inline]
    fn update_row<T: Scalar>(&self, vals: &mut [T], l: T, k: usize, upd: usize) {
        let (u0, len) = (self.upper_ptr[k] as usize, self.lower_len(k));
        for (&u, &t) in self.upper[u0..u0 + len].iter().zip(&self.update[upd..upd + len]) {
            let u = vals[u as usize];
            vals[t as usize] -= l * u;
        }
    }

    /// [`update_row`](Self::update_row) of two matrices in one pass over the slots.
    #[inline]
    fn update_row_pair<T: Scalar, U: Scalar>(&self, va: &mut [T], la: T, vb: &mut [U], lb: U, k: usize, upd: usize) {
        let (u0, len) = (self.upper_ptr[k] as usize, self.lower_len(k));
        for (&u, &t) in self.upper[u0..u0 + len].iter().zip(&self.update[upd..upd + len]) {
            let (u, t) = (u as usize, t as usize);
            let (ua, ub) = (va[u], vb[u]);
            va[t] -= la * ua;
            vb[t] -= lb * ub;
        }
    }

    /// The growth test on the factors: `luw` starts as the pivots' `|u_pp| w_p`, becomes
    /// `|U| w`, then `|L| |U| w` (unit diagonal), step by step, against `aw = |A| w`.
    fn growth<T: Scalar>(&self, vals: &[T], weights: &[f64], aw: &[f64], luw: &mut [f64]) -> Result<(), Singular> {
        let n = self.n;
        for k in 0..n {
            let p = self.order[k] as usize;
            let (l0, l1) = (self.lower_ptr[k] as usize, self.lower_ptr[k + 1] as usize);
            let u0 = self.upper_ptr[k] as usize;
            let mut v = luw[p];
            for a in 0..(l1 - l0) {
                let j = self.lower[l0 + a] as usize;
                v += vals[self.upper[u0 + a] as usize].modulus() * weights[j];
            }
            luw[p] = v;
        }
        for k in 0..n {
            let p = self.order[k] as usize;
            let vp = luw[p];
            let (l0, l1) = (self.lower_ptr[k] as usize, self.lower_ptr[k + 1] as usize);
            for (&i, l) in self.lower[l0..l1].iter().zip(&vals[n + l0..n + l1]) {
                luw[i as usize] += l.modulus() * vp;
            }
        }
        for i in 0..n {
            if !(luw[i] <= GROWTH_LIMIT * aw[i]) {
                return Err(Singular { column: i });
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place with the factors from [`Symbolic::factor`].
    /// Does nothing if the lengths do not fit.
    pub fn solve<T: Scalar>(&self, vals: &[T], b: &mut [T]) {
        if vals.len() != self.slots() || b.len() != self.n {
            return;
        }
        // Forward substitution reads L front to back, back substitution U
        // back to front; the per-step list lengths are the only bookkeeping.
        let n = self.n;
        let (pivots, rest) = vals.split_at(n);
        let (l_vals, u_vals) = rest.split_at(self.lower.len());
        let mut a = 0usize;
        for (k, &p) in self.order.iter().enumerate() {
            let bp = b[p as usize];
            let end = self.lower_ptr[k + 1] as usize;
            for (&i, &l) in self.lower[a..end].iter().zip(&l_vals[a..end]) {
                b[i as usize] -= l * bp;
            }
            a = end;
        }
        let mut end = self.ucol.len();
        for (k, &p) in self.order.iter().enumerate().rev() {
            let p = p as usize;
            let bp = b[p] * pivots[k];
            b[p] = bp;
            let start = self.ucol_ptr[k] as usize;
            for (&i, &u) in self.ucol[start..end].iter().zip(&u_vals[start..end]) {
                b[i as usize] -= u * bp;
            }
            end = start;
        }
    }

    /// Solve two systems with the same structure at once, `A x = a` and
    /// `B y = b` (factors `va`, `vb` from [`Symbolic::factor`]): one pass over
    /// the structure, the two substitutions interleaved (each is a chain of
    /// dependent updates; side by side they overlap). Does nothing if a
    /// length does not fit.
    pub fn solve_pair<T: Scalar, U: Scalar>(&self, va: &[T], a: &mut [T], vb: &[U], b: &mut [U]) {
        let n = self.n;
        if va.len() != self.slots() || vb.len() != self.slots() || a.len() != n || b.len() != n {
            return;
        }
        let nl = self.lower.len();
        let (pa, la, ua) = (&va[..n], &va[n..n + nl], &va[n + nl..]);
        let (pb, lb, ub) = (&vb[..n], &vb[n..n + nl], &vb[n + nl..]);
        let mut start = 0usize;
        for (k, &p) in self.order.iter().enumerate() {
            let (ap, bp) = (a[p as usize], b[p as usize]);
            let end = self.lower_ptr[k + 1] as usize;
            for ((&i, &l), &m) in self.lower[start..end].iter().zip(&la[start..end]).zip(&lb[start..end]) {
                let i = i as usize;
                a[i] -= l * ap;
                b[i] -= m * bp;
            }
            start = end;
        }
        let mut end = self.ucol.len();
        for (k, &p) in self.order.iter().enumerate().rev() {
            let p = p as usize;
            let (ap, bp) = (a[p] * pa[k], b[p] * pb[k]);
            a[p] = ap;
            b[p] = bp;
            let start = self.ucol_ptr[k] as usize;
            for ((&i, &u), &w) in self.ucol[start..end].iter().zip(&ua[start..end]).zip(&ub[start..end]) {
                let i = i as usize;
                a[i] -= u * ap;
                b[i] -= w * bp;
            }
            end = start;
        }
    }
}

/// Columns of a sparse Jacobian that finite differences can estimate together:
/// no two columns of a group have a nonzero in the same row, so one perturbed
/// right-hand side gives all of them (Curtis, Powell & Reid 1974; greedy
/// colouring in column order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnGroups {
    group_ptr: Vec<u32>,
    cols: Vec<u32>,
    row_ptr: Vec<u32>,
    rows: Vec<u32>,
}

impl ColumnGroups {
    /// Group the columns of an `n x n` Jacobian with nonzeros at `pattern`'s
    /// `(row, col)` positions (indices must be below `n`; repeats allowed).
    pub fn new(n: usize, pattern: &[(usize, usize)]) -> ColumnGroups {
        let mut by_col: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &(i, j) in pattern {
            if i < n && j < n {
                by_col[j].push(i as u32);
            }
        }
        let mut row_ptr = vec![0u32];
        let mut rows = Vec::new();
        for c in by_col.iter_mut() {
            c.sort_unstable();
            c.dedup();
            rows.extend_from_slice(c);
            row_ptr.push(rows.len() as u32);
        }
        let mut used: Vec<Vec<bool>> = Vec::new();
        let mut members: Vec<Vec<u32>> = Vec::new();
        for (j, c) in by_col.iter().enumerate() {
            let g = used.iter().position(|u| c.iter().all(|&i| !u[i as usize]));
            let g = g.unwrap_or_else(|| {
                used.push(vec![false; n]);
                members.push(Vec::new());
                used.len() - 1
            });
            for &i in c {
                used[g][i as usize] = true;
            }
            members[g].push(j as u32);
        }
        let mut group_ptr = vec![0u32];
        let mut cols = Vec::new();
        for m in members {
            cols.extend(m);
            group_ptr.push(cols.len() as u32);
        }
        ColumnGroups { group_ptr, cols, row_ptr, rows }
    }

    /// Number of groups (right-hand sides per finite-difference Jacobian).
    pub fn len(&self) -> usize {
        self.group_ptr.len() - 1
    }

    /// No columns at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Columns of group `g`.
    pub fn group(&self, g: usize) -> impl Iterator<Item = usize> + '_ {
        self.cols[self.group_ptr[g] as usize..self.group_ptr[g + 1] as usize].iter().map(|&c| c as usize)
    }

    /// Rows of column `j` that may be nonzero.
    pub fn rows(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        self.rows[self.row_ptr[j] as usize..self.row_ptr[j + 1] as usize].iter().map(|&r| r as usize)
    }
}

#[cfg(test)]
mod tests;
