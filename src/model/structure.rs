//! Which state each derivative depends on: the structure of the Jacobian.
//!
//! Read off the equations of [`Valve::derivatives`], one block per component.
//! The integrator uses it to evaluate finite-difference Jacobians by groups
//! of columns and to factor its iteration matrices sparse (`solver::sparse`):
//! the circuit is a chain (torque motor, pilot stage and spool between the two
//! lines, the actuator at the end of one, the relief valve at the end of the
//! other) with two short loops (spool, port B and port H through the metering
//! edges; armature, pilot chamber and spool), which eliminates with two fill
//! entries. An entry missing here would be
//! dropped from the Jacobian; a test checks the declared structure against
//! finite differences over many states of both valves.

use super::{Layout, Valve};

impl Valve {
    /// The `(row, col)` positions where `d der(x_row) / d x_col` may be nonzero,
    /// for both valve types (a superset for each).
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        use Layout as L;
        let l = &self.layout;
        let mut p = Vec::new();
        let mut row = |r: usize, cols: &[usize]| p.extend(cols.iter().map(|&c| (r, c)));
        let (b0, bn) = (l.brake_p, l.brake_p + l.nb);
        let (h0, hn) = (l.return_p, l.return_p + l.nr);
        // Torque motor (Eq 1-2); the prototype's feedback spring adds the spool position.
        row(L::THETA, &[L::OMEGA]);
        row(L::OMEGA, &[L::THETA, L::OMEGA, L::X_SPOOL]);
        // Pilot chamber (Eq 3-4): jet-pipe load flow and the spool's displacement flow.
        row(L::P_PILOT, &[L::THETA, L::P_PILOT, L::V_SPOOL]);
        // Spool (Eq 5-7, or Eq 17 for the prototype, which also feels the armature).
        row(L::X_SPOOL, &[L::V_SPOOL]);
        row(L::V_SPOOL, &[L::THETA, L::P_PILOT, L::X_SPOOL, L::V_SPOOL, b0, h0]);
        // Actuator (Eq 8-9): chamber pressure is the brake line's last node.
        row(L::Y_PISTON, &[L::V_PISTON]);
        row(L::V_PISTON, &[L::Y_PISTON, L::V_PISTON, bn]);
        // Relief valve (Eq 10-15): inlet is the return line's last node.
        row(L::X_RELIEF, &[L::V_RELIEF]);
        row(L::V_RELIEF, &[L::X_RELIEF, L::V_RELIEF, L::P_CONTROL, hn]);
        row(L::P_CONTROL, &[L::V_RELIEF, L::P_CONTROL, hn]);
        // Lines: node k between segments k-1 and k; segment k between nodes k and k+1.
        for (first_p, first_q, n) in [(l.brake_p, l.brake_q, l.nb), (l.return_p, l.return_q, l.nr)] {
            for k in 0..=n {
                let pk = first_p + k;
                // Each node's compliance depends on its own pressure (entrained air, `hydraulics/src/oil.rs`).
                row(pk, &[pk]);
                if k > 0 {
                    row(pk, &[first_q + k - 1]);
                }
                if k < n {
                    row(pk, &[first_q + k]);
                }
            }
            for k in 0..n {
                row(first_q + k, &[first_p + k, first_p + k + 1, first_q + k]);
            }
        }
        // Port B: metering edges P->B and B->H (Eq 6-7) on spool position, p_B and p_H.
        row(b0, &[L::X_SPOOL, b0, h0]);
        // Actuator chamber: piston displacement flow and leakage (Eq 8).
        row(bn, &[L::V_PISTON, bn]);
        // Port H: B->H edge and the jet nozzle flow (Eq 16).
        row(h0, &[L::X_SPOOL, b0, h0]);
        // Relief inlet: cone flow and the control-chamber flow (Eq 10, 14).
        row(hn, &[L::X_RELIEF, L::P_CONTROL, hn]);
        p.sort_unstable();
        p.dedup();
        p
    }
}

#[cfg(test)]
mod tests {
    use crate::interface::{Inputs, Parameters, ValveType};
    use crate::model::tests::ramp40;
    use crate::model::Valve;
    use crate::simulation::Simulation;
    use crate::solver::{lu, sparse::Symbolic};

    /// States along the 40 mA step and ramp of a valve, every 20 ms, and the
    /// equilibria at a few currents and supply pressures.
    fn sample_states(p: &Parameters) -> Vec<(Vec<f64>, Inputs)> {
        let mut out = Vec::new();
        for ramp in [false, true] {
            let current = |t: f64| {
                if ramp {
                    ramp40(t)
                } else if t < 0.05 {
                    0.0
                } else {
                    0.04
                }
            };
            let mut sim = Simulation::<Valve>::new(p.clone()).unwrap();
            sim.initialize(0.0, Inputs { current: 0.0, p_supply: 15e6, F_load: 0.0, ..Inputs::default() }).unwrap();
            let t_end = if ramp { 4.5 } else { 0.6 };
            let dt = 0.02;
            for k in 1..=((t_end / dt) as usize) {
                let t = k as f64 * dt;
                sim.set_inputs(
                    Inputs { current: current(t), p_supply: 15e6, F_load: 0.0, ..Inputs::default() },
                    Inputs::ZERO,
                );
                sim.advance(t).unwrap();
                out.push((sim.state().to_vec(), sim.inputs()));
            }
        }
        let valve = Valve::new(p.clone()).unwrap();
        for (i, ps) in [(-0.04, 15e6), (0.0, 5e6), (0.002, 15e6), (0.02, 21e6), (0.04, 10e6)] {
            let u = Inputs { current: i, p_supply: ps, F_load: 0.0, ..Inputs::default() };
            out.push((valve.equilibrium(&u).unwrap(), u));
        }
        out
    }

    fn parameter_sets() -> Vec<Parameters> {
        let mut sets = Vec::new();
        for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
            for (nb, nr) in [(4, 4), (1, 1), (3, 16)] {
                let mut p = Parameters { valve, ..Parameters::default() };
                p.brake_line.segments = nb;
                p.return_line.segments = nr;
                sets.push(p);
            }
        }
        sets
    }

    #[test]
    fn no_derivative_depends_on_a_state_outside_the_declared_structure() {
        for p in parameter_sets() {
            let valve = Valve::new(p.clone()).unwrap();
            let n = valve.dim();
            let mut declared = vec![false; n * n];
            for (i, j) in valve.jacobian_pattern() {
                declared[i + j * n] = true;
            }
            let nominal = valve.nominal();
            let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
            let mut used = vec![false; n * n];
            for (x, u) in sample_states(&p) {
                valve.derivatives(&x, &u, &mut f0);
                for j in 0..n {
                    for scale in [1e-7, 1e-3] {
                        let mut xp = x.clone();
                        xp[j] += scale * x[j].abs().max(nominal[j]);
                        valve.derivatives(&xp, &u, &mut f1);
                        for i in 0..n {
                            if f1[i] != f0[i] {
                                used[i + j * n] = true;
                                assert!(
                                    declared[i + j * n],
                                    "{:?}, {} + {} segments: der({}) depends on {}, which the structure leaves out",
                                    p.valve,
                                    p.brake_line.segments,
                                    p.return_line.segments,
                                    valve.layout.name(i),
                                    valve.layout.name(j)
                                );
                            }
                        }
                    }
                }
            }
            // The structure is not padded: every declared entry is seen to matter
            // somewhere, except the cross terms one of the two valve types lacks.
            let unused: Vec<String> = (0..n * n)
                .filter(|&k| declared[k] && !used[k])
                .map(|k| format!("der({}) on {}", valve.layout.name(k % n), valve.layout.name(k / n)))
                .collect();
            assert!(unused.len() <= 2, "{:?}: declared but never seen: {unused:?}", p.valve);
        }
    }

    #[test]
    fn sparse_iteration_matrices_solve_like_dense_lu_or_refuse() {
        const GAMMA: f64 = 3.637_834_252_744_496;
        let mut refused = 0;
        let mut solved = 0;
        let mut worst = 0.0f64;
        let mut worst_dense = 0.0f64;
        for p in parameter_sets().into_iter().step_by(2) {
            let valve = Valve::new(p.clone()).unwrap();
            let n = valve.dim();
            let pattern = valve.jacobian_pattern();
            let s = Symbolic::new(n, &pattern).unwrap();
            // Almost a tree: the loops spool - port B - port H and armature - pilot -
            // spool cost two fill entries.
            assert!(s.fill_in() <= 2, "fill-in {}", s.fill_in());
            let nominal = valve.nominal();
            for (x, u) in sample_states(&p).into_iter().step_by(7) {
                // Central-difference Jacobian on the declared entries.
                let mut jac = vec![0.0; n * n];
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                for j in 0..n {
                    let d = 1e-6 * x[j].abs().max(nominal[j]);
                    let (mut xp, mut xm) = (x.clone(), x.clone());
                    xp[j] += d;
                    xm[j] -= d;
                    valve.derivatives(&xp, &u, &mut fp);
                    valve.derivatives(&xm, &u, &mut fm);
                    for &(i, jj) in &pattern {
                        if jj == j {
                            jac[i + j * n] = (fp[i] - fm[i]) / (2.0 * d);
                        }
                    }
                }
                for h in [1e-9, 1e-7, 1e-5, 1e-3, 1e-1, 10.0] {
                    let c = GAMMA / h;
                    let mut vals = vec![0.0; s.slots()];
                    for (i, j, slot) in s.entries() {
                        vals[slot] = -jac[i + j * n] + if i == j { c } else { 0.0 };
                    }
                    let mut dense: Vec<f64> = jac.iter().map(|v| -v).collect();
                    for i in 0..n {
                        dense[i * n + i] += c;
                    }
                    let mut piv = vec![0; n];
                    lu::factor(&mut dense, n, &mut piv).unwrap();
                    let weights: Vec<f64> = (0..n).map(|i| nominal[i] + x[i].abs()).collect();
                    if s.factor(&mut vals, &weights, &mut vec![0.0; 2 * n]).is_err() {
                        refused += 1;
                        continue;
                    }
                    solved += 1;
                    // Right-hand side on the states' scales divided by h (as the Newton residuals).
                    let b: Vec<f64> = (0..n).map(|i| nominal[i] * (1.0 + (i as f64 * 0.37).sin()) / h).collect();
                    let (mut xs, mut xd) = (b.clone(), b.clone());
                    s.solve(&vals, &mut xs);
                    lu::solve(&dense, n, &piv, &mut xd);
                    // Componentwise backward error max_i |M x - b|_i / (|M| |x| + |b|)_i.
                    let backward = |x: &[f64]| {
                        (0..n)
                            .map(|i| {
                                let (mut r, mut m) = (-b[i], b[i].abs());
                                for j in 0..n {
                                    let a = -jac[i + j * n] + if i == j { c } else { 0.0 };
                                    r += a * x[j];
                                    m += (a * x[j]).abs();
                                }
                                r.abs() / m
                            })
                            .fold(0.0, f64::max)
                    };
                    let (bs, bd) = (backward(&xs), backward(&xd));
                    worst = worst.max(bs);
                    worst_dense = worst_dense.max(bd);
                    // Far below what the simplified Newton iteration needs (about 1e-3); a wrong
                    // factorization gives order 1.
                    assert!(bs < 1e-10, "{:?}, h = {h}: backward error sparse {bs:e}, dense {bd:e}", p.valve);
                }
            }
        }
        eprintln!("sparse factorizations: {solved} accepted, {refused} refused (dense fallback); worst backward error {worst:e} (dense LU: {worst_dense:e})");
        assert!(solved > 10 * refused.max(1), "{solved} sparse factorizations, {refused} refused");
    }
}
