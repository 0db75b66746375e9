//! The section's table: one row per problem and integrator, and the Markdown around it.

/// A step size as the table prints it.
pub fn fmt_h(h: f64) -> String {
    format!("{h:.3e}")
}

/// One row of the table; `extrapolated` marks its RHS count and times with `*`.
pub struct Row {
    pub problem: String,
    pub method: String,
    pub h: String,
    pub predicted: String,
    pub measured: String,
    pub err: String,
    pub rhs: String,
    /// Wall time in s.
    pub wall: f64,
    /// Simulated time in s.
    pub sim_time: f64,
    /// Wall time / Radau5's.
    pub ratio: f64,
    pub extrapolated: bool,
}

impl Row {
    /// Radau5 at rtol 1e-6 on `problem`: error in Pa, RHS evaluations, wall time in s and
    /// simulated time in s.
    pub fn radau(problem: String, err: f64, rhs: u64, wall: f64, sim_time: f64) -> Row {
        Row {
            problem,
            method: "Radau5, rtol 1e-6".into(),
            h: "adaptive".into(),
            predicted: "—".into(),
            measured: "—".into(),
            err: format!("{err:.3e}"),
            rhs: rhs.to_string(),
            wall,
            sim_time,
            ratio: 1.0,
            extrapolated: false,
        }
    }
}

/// What the comparison found: the table's rows, the notes below it and the RHS check.
#[derive(Default)]
pub struct Report {
    pub rows: Vec<Row>,
    pub notes: Vec<String>,
    pub order_check: String,
}

/// How the figures were found, for the section's opening paragraph.
pub struct Procedure {
    /// States sampled along the reference for the predicted limits.
    pub samples: usize,
    /// Relative resolution of the bisections.
    pub tol: f64,
    pub quick: bool,
    /// Run time of the whole benchmark in s.
    pub run_time: f64,
}

impl Report {
    /// The Markdown section on stdout.
    pub fn print(&self, how: &Procedure) {
        println!("## Fixed-step explicit integrators (forward Euler, RK4)\n");
        println!(
            "The same problems as the FMU benchmark (the 40 mA step at t = 0 from the equilibrium at 0 mA, 15 MPa supply, no load; the 40 mA ramp with the current extrapolated linearly within each 1 ms communication step), integrated with forward Euler and classical RK4 at a fixed step h, fitted to the communication step H as H / ceil(H / h), directly on the model's right-hand side (`Valve::derivatives`), in the same release build as Radau5 (through `Simulation`, rtol 1e-6). \
    Error of a run: max over the 1 ms communication points of |p_brake − p_brake_ref| [Pa], the reference being `Simulation` at rtol 1e-10 (for the single 3 s call: the final value only). \
    Predicted stability limit: the largest h with |R(hλ)| ≤ 1 for every eigenvalue λ of the central-difference Jacobian (eigenvalues by nalgebra's Schur decomposition of the nominal-scaled D⁻¹JD, D = diag(nominal); on the unscaled matrix it returns spurious eigenvalues with Re λ > 0) at {} states along the reference trajectory (R = 1 + z for Euler, 1 + z + z²/2 + z³/6 + z⁴/24 for RK4). \
    Measured stability limit: bisection in log h (to {:.0} %) over {}, stable meaning all states finite and the error below 1e5 Pa (1 % of the 10 MPa range), a run stopped at its first non-finite state or larger error. \
    Step h: the largest step that is stable and at most as far from the reference as Radau5 at rtol 1e-6 on the same problem, by bisection again below the stability limit (the 0.1 ms and 3 s rows use the step found for 1 ms). \
    Wall time: one run, or the best of up to 5 when a run is shorter than 1 s; Radau5: best of the repetitions in 1.5 s. RHS evaluations of Radau5 include its finite-difference Jacobians. Real-time factor: simulated time / wall time.{}\n",
            how.samples,
            how.tol * 100.0,
            if how.quick { "the first 0.3 s of each problem (`--quick`: every run in this table is over that window)" } else { "full runs" },
            if self.rows.iter().any(|r| r.extrapolated) { " Figures marked * are extrapolated, not measured (see the notes)." } else { "" }
        );
        println!("| problem | method | step h [s] (how found) | predicted stability limit [s] | measured stability limit [s] | p_brake error [Pa] | RHS evaluations | wall [ms] | real-time factor | wall / Radau5 |");
        println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|");
        for r in &self.rows {
            print_row(r);
        }
        println!();
        for n in &self.notes {
            println!("- {n}");
        }
        if !self.order_check.is_empty() {
            println!("- {}", self.order_check);
        }
        println!("- Run time of this benchmark: {:.0} s{}.", how.run_time, if how.quick { " (`--quick`)" } else { "" });
        println!();
    }
}

/// One row of the table on stdout.
fn print_row(r: &Row) {
    let mark = if r.extrapolated { "*" } else { "" };
    let rtf = r.sim_time / r.wall;
    let rtf = if rtf >= 10.0 {
        format!("{rtf:.0}")
    } else if rtf >= 1.0 {
        format!("{rtf:.2}")
    } else {
        format!("{rtf:.3}")
    };
    let ratio = if r.ratio >= 100.0 { format!("{:.0}", r.ratio) } else { format!("{:.1}", r.ratio) };
    println!(
        "| {} | {} | {} | {} | {} | {} | {}{mark} | {:.1}{mark} | {rtf}{mark} | {ratio}{mark} |",
        r.problem,
        r.method,
        r.h,
        r.predicted,
        r.measured,
        r.err,
        r.rhs,
        r.wall * 1e3,
    );
}
