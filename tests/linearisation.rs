//! The linearisation through the packaged FMU's C ABI: fmi2GetDirectionalDerivative with
//! states and state derivatives gives A = df/dx, B = df/du, C = dy/dx, D = dy/du at the
//! current state and inputs. Checked against finite differences of the model computed
//! in-process, against known structural entries, against the static characteristic (the
//! transfer function's DC gain), and for inactive line entries.

mod common;
#[macro_use]
mod harness;

use brake_pressure_servo_valve::interface::{self, Inputs, Parameters, StateVariable, ValveType, STATES, VARIABLES};
use brake_pressure_servo_valve::model::Valve;
use harness::{Inst, ERROR, OK};
use nalgebra::{Complex, DMatrix, DVector};

/// An FMU instance of the test support, with the calls of the linearisation.
struct Fmu(Inst);

impl Fmu {
    /// Instantiated and in initialization mode.
    fn new() -> Fmu {
        let fmu = Fmu(Inst::new().keep_all());
        fmu.ok(call!(fmi2SetupExperiment(fmu.0.c, 0, 0.0, 0.0, 0, 0.0)), "setup");
        fmu.ok(call!(fmi2EnterInitializationMode(fmu.0.c)), "enter initialization mode");
        fmu
    }

    /// Initialized in equilibrium at `current` (A), with lines of `segments` (brake, return)
    /// and power stage `valve` (1 TSBPSV, 2 prototype).
    fn at(current: f64, segments: (i32, i32), valve: i32) -> Fmu {
        let fmu = Fmu::new();
        let vrs = [common::vr("brake_line.segments"), common::vr("return_line.segments"), common::vr("valve")];
        let values = [segments.0, segments.1, valve];
        fmu.ok(call!(fmi2SetInteger(fmu.0.c, vrs.as_ptr(), 3, values.as_ptr())), "parameters");
        fmu.set("current", current);
        fmu.exit();
        fmu
    }

    fn exit(&self) {
        self.ok(call!(fmi2ExitInitializationMode(self.0.c)), "exit initialization mode");
    }

    fn step(&self, t: f64, h: f64) {
        self.ok(self.0.step(t, h), "step");
    }

    fn ok(&self, status: u32, what: &str) {
        assert_eq!(status, OK, "{what}: {:?}", self.0.messages());
    }

    fn set(&self, name: &str, value: f64) {
        self.ok(self.0.set(name, value), name);
    }

    fn get_vrs(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![f64::NAN; vrs.len()];
        self.ok(call!(fmi2GetReal(self.0.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())), "get");
        v
    }

    fn get(&self, name: &str) -> f64 {
        self.get_vrs(&[common::vr(name)])[0]
    }

    /// `d unknowns / d known` (seed 1), or the status of a refused call.
    fn try_column(&self, unknowns: &[u32], known: u32) -> Result<Vec<f64>, u32> {
        let mut d = vec![f64::NAN; unknowns.len()];
        let status = call!(fmi2GetDirectionalDerivative(
            self.0.c,
            unknowns.as_ptr(),
            unknowns.len(),
            &known,
            1,
            &1.0,
            d.as_mut_ptr()
        ));
        if status == OK {
            Ok(d)
        } else {
            Err(status)
        }
    }

    /// The matrix d unknowns / d knowns, one seed e_j per column.
    fn jacobian(&self, unknowns: &[u32], knowns: &[u32]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(unknowns.len(), knowns.len());
        for (j, &k) in knowns.iter().enumerate() {
            let column = self.try_column(unknowns, k).unwrap_or_else(|s| panic!("status {s}: {:?}", self.0.messages()));
            m.set_column(j, &DVector::from_vec(column));
        }
        m
    }
}

fn state_vrs() -> Vec<u32> {
    STATES.iter().map(|s| s.vr).collect()
}

fn derivative_vrs() -> Vec<u32> {
    STATES.iter().map(|s| s.derivative_vr).collect()
}

fn output_vrs() -> Vec<u32> {
    brake_pressure_servo_valve::interface::Outputs::VRS.to_vec()
}

fn input_vrs() -> Vec<u32> {
    Inputs::VRS.to_vec()
}

fn valve(segments: (i32, i32), power_stage: i32) -> Valve {
    let mut params = Parameters { valve: ValveType::try_from(power_stage).unwrap(), ..Parameters::default() };
    params.brake_line.segments = segments.0;
    params.return_line.segments = segments.1;
    Valve::new(params).unwrap()
}

/// The position in the model's state vector of each entry of `STATES` (None: inactive).
fn indices(valve: &Valve) -> Vec<Option<usize>> {
    STATES.iter().map(|s: &StateVariable| valve.layout.index(s.group, s.element)).collect()
}

/// The FMU's state vector, read through fmi2GetReal.
fn state_of(fmu: &Fmu, valve: &Valve) -> Vec<f64> {
    let values = fmu.get_vrs(&state_vrs());
    let mut x = vec![f64::NAN; valve.dim()];
    for (i, v) in indices(valve).into_iter().zip(values) {
        match i {
            Some(i) => x[i] = v,
            None => assert_eq!(v, 0.0, "an inactive state reads 0"),
        }
    }
    assert!(x.iter().all(|v| v.is_finite()), "every active state was read");
    x
}

/// In-process reference: fourth-order central differences of the model's right-hand side
/// and outputs with respect to the states and inputs (A, B, C, D), with steps of 1e-4 of
/// the nominal magnitudes: another scheme and another step than the FMU's.
fn reference(valve: &Valve, x: &[f64], u: &Inputs) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = valve.dim();
    let nominal = valve.nominal();
    let eval = |x: &[f64], u: &Inputs| {
        let mut dx = vec![0.0; n];
        valve.derivatives(x, u, &mut dx);
        (DVector::from_vec(dx), DVector::from_row_slice(&valve.outputs(x, u).to_array()))
    };
    let fourth = |f: &dyn Fn(f64) -> (DVector<f64>, DVector<f64>), h: f64| {
        let (a1, b1) = f(h);
        let (a2, b2) = f(-h);
        let (a3, b3) = f(2.0 * h);
        let (a4, b4) = f(-2.0 * h);
        let d = |p1: &DVector<f64>, m1: &DVector<f64>, p2: &DVector<f64>, m2: &DVector<f64>| {
            (8.0 * (p1 - m1) - (p2 - m2)) / (12.0 * h)
        };
        (d(&a1, &a2, &a3, &a4), d(&b1, &b2, &b3, &b4))
    };
    let ny = interface::Outputs::LEN;
    let (mut a, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(ny, n));
    for j in 0..n {
        let h = 1e-4 * x[j].abs().max(nominal[j]);
        let (df, dy) = fourth(
            &|e| {
                let mut xe = x.to_vec();
                xe[j] += e;
                eval(&xe, u)
            },
            h,
        );
        a.set_column(j, &df);
        c.set_column(j, &dy);
    }
    let (mut b, mut d) = (DMatrix::zeros(n, Inputs::LEN), DMatrix::zeros(ny, Inputs::LEN));
    for (j, &vr) in Inputs::VRS.iter().enumerate() {
        let info = interface::variable(fmu_core::fmu::variable::BaseType::Real, vr).unwrap();
        let u0 = u.get(vr).unwrap();
        let h = 1e-4 * u0.abs().max(info.nominal.unwrap());
        let (df, dy) = fourth(
            &|e| {
                let mut ue = *u;
                *ue.get_mut(vr).unwrap() += e;
                eval(x, &ue)
            },
            h,
        );
        b.set_column(j, &df);
        d.set_column(j, &dy);
    }
    (a, b, c, d)
}

/// `diag(1/s) m diag(t)`: entries made dimensionless-like by the nominal magnitudes.
fn scaled(m: &DMatrix<f64>, rows: &[f64], columns: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * columns[j] / rows[i])
}

/// The first entry of `a` that differs from the finite-difference `reference` by more than
/// 4e-8 of itself plus 1e-28 of the matrix's largest entry, or is zero where the reference
/// is not (or the other way round). Measured over every configuration of these tests: the
/// zeros the same, 3.5e-9 the worst relative difference of the entries above 1e-9 of the
/// largest, 8.9e-30 of the largest the worst absolute difference of the others.
fn worst_entry(a: &DMatrix<f64>, reference: &DMatrix<f64>) -> Option<String> {
    let big = reference.amax();
    (0..a.nrows()).flat_map(|i| (0..a.ncols()).map(move |j| (i, j))).find_map(|(i, j)| {
        let (x, r) = (a[(i, j)], reference[(i, j)]);
        let wrong = (x == 0.0) != (r == 0.0) || (x - r).abs() > 4e-8 * r.abs() + 1e-28 * big;
        wrong.then(|| format!("entry ({i}, {j}): {x:e} against {r:e} (largest {big:e})"))
    })
}

/// The linearisation through the FMU, in the model's state order (active states only).
struct Linear {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

fn linearise(fmu: &Fmu, valve: &Valve) -> Linear {
    let (states, derivatives, outputs, inputs) = (state_vrs(), derivative_vrs(), output_vrs(), input_vrs());
    let a_all = fmu.jacobian(&derivatives, &states);
    let b_all = fmu.jacobian(&derivatives, &inputs);
    let c_all = fmu.jacobian(&outputs, &states);
    let d = fmu.jacobian(&outputs, &inputs);
    let idx = indices(valve);
    for (k, i) in idx.iter().enumerate() {
        if i.is_none() {
            let name = STATES[k].name;
            assert!(a_all.row(k).iter().all(|&v| v == 0.0), "row of inactive {name} is zero");
            assert!(a_all.column(k).iter().all(|&v| v == 0.0), "column of inactive {name} is zero");
            assert!(b_all.row(k).iter().all(|&v| v == 0.0), "B row of inactive {name} is zero");
            assert!(c_all.column(k).iter().all(|&v| v == 0.0), "C column of inactive {name} is zero");
        }
    }
    let n = valve.dim();
    let (mut a, mut b, mut c) =
        (DMatrix::zeros(n, n), DMatrix::zeros(n, inputs.len()), DMatrix::zeros(outputs.len(), n));
    for (k, i) in idx.iter().enumerate() {
        let Some(i) = *i else { continue };
        for (l, j) in idx.iter().enumerate() {
            if let Some(j) = *j {
                a[(i, j)] = a_all[(k, l)];
            }
        }
        b.set_row(i, &b_all.row(k));
        c.set_column(i, &c_all.column(k));
    }
    Linear { a, b, c, d }
}

fn nominal_inputs() -> Vec<f64> {
    Inputs::VRS
        .iter()
        .map(|&vr| interface::variable(fmu_core::fmu::variable::BaseType::Real, vr).unwrap().nominal.unwrap())
        .collect()
}

fn nominal_outputs() -> Vec<f64> {
    interface::Outputs::VRS
        .iter()
        .map(|&vr| interface::variable(fmu_core::fmu::variable::BaseType::Real, vr).unwrap().nominal.unwrap())
        .collect()
}

/// The FMU's A, B, C, D match the in-process reference, are zero for inactive states, and
/// the equilibrium is stable.
fn check_linearisation(current: f64, segments: (i32, i32), power_stage: i32) -> (Fmu, Valve, Linear) {
    let fmu = Fmu::at(current, segments, power_stage);
    let valve = valve(segments, power_stage);
    let u = Inputs { current, ..Inputs::default() };
    let x = state_of(&fmu, &valve);
    let x_model = valve.equilibrium(&u).unwrap();
    let nominal = valve.nominal();
    for i in 0..valve.dim() {
        assert!(
            (x[i] - x_model[i]).abs() <= 1e-12 * nominal[i],
            "{}: FMU {} vs model {}",
            valve.layout.name(i),
            x[i],
            x_model[i]
        );
    }
    let lin = linearise(&fmu, &valve);
    let (a, b, c, d) = reference(&valve, &x, &u);
    let (nu, ny) = (nominal_inputs(), nominal_outputs());
    let errors = [
        ("A", worst_entry(&scaled(&lin.a, &nominal, &nominal), &scaled(&a, &nominal, &nominal))),
        ("B", worst_entry(&scaled(&lin.b, &nominal, &nu), &scaled(&b, &nominal, &nu))),
        ("C", worst_entry(&scaled(&lin.c, &ny, &nominal), &scaled(&c, &ny, &nominal))),
        ("D", worst_entry(&scaled(&lin.d, &ny, &nu), &scaled(&d, &ny, &nu))),
    ];
    for (name, e) in errors {
        assert!(e.is_none(), "{name} at {current} A, segments {segments:?}, valve {power_stage}: {}", e.unwrap());
    }
    // Stability: every eigenvalue of A (scaled: a similarity transform) in the left half plane.
    let eigenvalues = scaled(&lin.a, &nominal, &nominal).complex_eigenvalues();
    let worst = eigenvalues.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        worst < 0.0,
        "an eigenvalue with real part {worst} at {current} A, segments {segments:?}, valve {power_stage}"
    );
    (fmu, valve, lin)
}

#[test]
fn state_matrix_at_40_ma_matches_the_model_and_is_stable() {
    let (fmu, valve, lin) = check_linearisation(0.04, (4, 4), 1);
    assert_eq!(lin.a.nrows(), 28);
    // The outputs depend on nothing ModelStructure does not declare: the reference's C and
    // D are exactly zero outside the declared dependencies.
    let x = state_of(&fmu, &valve);
    let (_, _, c, d) = reference(&valve, &x, &Inputs { current: 0.04, ..Inputs::default() });
    let idx = indices(&valve);
    for (o, &vr) in interface::Outputs::VRS.iter().enumerate() {
        let v = VARIABLES.iter().find(|v| v.vr == vr).unwrap();
        for (k, s) in STATES.iter().enumerate() {
            if let Some(i) = idx[k] {
                if !v.depends_on.contains(&s.vr) {
                    assert_eq!(c[(o, i)], 0.0, "d {}/d {} is not declared", v.name, s.name);
                }
            }
        }
        for (j, &u) in Inputs::VRS.iter().enumerate() {
            if !v.depends_on.contains(&u) {
                assert_eq!(d[(o, j)], 0.0, "d {}/d input {j} is not declared", v.name);
            }
        }
    }
}

#[test]
fn other_line_lengths_and_the_prototype() {
    // Brake line of 7 segments: p[7] is the actuator chamber, p[8..16] are inactive.
    let (fmu, _, lin) = check_linearisation(0.02, (7, 2), 1);
    assert_eq!(lin.a.nrows(), 10 + 8 + 7 + 3 + 2);
    let p_brake = [common::vr("p_brake")];
    assert_eq!(fmu.try_column(&p_brake, common::vr("brake_line.p[7]")).unwrap(), [1.0]);
    assert_eq!(fmu.try_column(&p_brake, common::vr("brake_line.p[4]")).unwrap(), [0.0]);
    assert_eq!(fmu.try_column(&p_brake, common::vr("brake_line.p[8]")).unwrap(), [0.0]);
    assert_eq!(fmu.get("brake_line.p[8]"), 0.0);
    assert_eq!(fmu.get("der(return_line.q[3])"), 0.0);
    check_linearisation(0.0, (1, 16), 1);
    check_linearisation(0.04, (4, 4), 2);
}

#[test]
fn known_structural_entries() {
    let p = Parameters::default();
    let tm = &p.torque_motor;
    for current in [0.0, 0.04] {
        let fmu = Fmu::at(current, (4, 4), 1);
        let d = fmu.try_column(&[common::vr("der(spool.x)")], common::vr("spool.v")).unwrap()[0];
        assert!((d - 1.0).abs() <= 1e-8, "d der(spool.x)/d spool.v = {d}");
        // Eq 2: Ja·ω' = Kt·i + ..., through the magnetic saturation i/(1 + r^8)^(1/8),
        // r = i/(1.5 i_max), whose slope is (1 + r^8)^(-9/8): 1 at 0 mA, 0.9927 at 40 mA.
        let d = fmu.try_column(&[common::vr("der(torque_motor.omega)")], common::vr("current")).unwrap()[0];
        let r8 = (current / (1.5 * tm.i_max)).powi(8);
        let expected = tm.Kt / tm.Ja * (1.0 + r8).powf(-9.0 / 8.0);
        assert!((d / expected - 1.0).abs() <= 1e-6, "d der(omega)/d current at {current} A = {d}, expected {expected}");
        assert_eq!(fmu.get("torque_motor.Kt"), tm.Kt);
    }
}

/// Small-signal transfer function current -> p_brake, G(s) = C (sI - A)^-1 B + D.
fn transfer(lin: &Linear, s: Complex<f64>) -> Complex<f64> {
    let n = lin.a.nrows();
    let (o, u) = (0, 0); // p_brake, current
    assert_eq!(interface::Outputs::VRS[o], common::vr("p_brake"));
    assert_eq!(Inputs::VRS[u], common::vr("current"));
    let m: DMatrix<Complex<f64>> = DMatrix::from_fn(n, n, |i, j| {
        let diagonal = if i == j { s } else { Complex::new(0.0, 0.0) };
        diagonal - Complex::new(lin.a[(i, j)], 0.0)
    });
    let b: DVector<Complex<f64>> = DVector::from_fn(n, |i, _| Complex::new(lin.b[(i, u)], 0.0));
    let x = m.lu().solve(&b).expect("sI - A is regular");
    (0..n).map(|i| x[i] * lin.c[(o, i)]).sum::<Complex<f64>>() + lin.d[(o, u)]
}

#[test]
fn transfer_function_gain_is_consistent_with_the_static_characteristic() {
    let (_, _, lin) = check_linearisation(0.04, (4, 4), 1);
    let g0 = transfer(&lin, Complex::new(0.0, 0.0));
    let g1 = transfer(&lin, Complex::new(0.0, 2.0 * std::f64::consts::PI));
    let p = |i: f64| Fmu::at(i, (4, 4), 1).get("p_brake");
    let slope = (p(0.041) - p(0.039)) / 0.002;
    assert!(g0.im.abs() <= 1e-12 * g0.re.abs());
    assert!((g0.re - slope).abs() <= 0.01 * slope, "G(0) = {} Pa/A, static slope {slope} Pa/A", g0.re);
    // 1 Hz is far below the valve's first mode (about 14 Hz): the gain is the DC gain.
    assert!((g1.norm() - g0.re).abs() <= 0.01 * g0.re, "|G(2 pi i)| = {} Pa/A, G(0) = {}", g1.norm(), g0.re);
}

#[test]
fn states_read_refuse_writes_and_stay_unchanged() {
    // In initialization mode the states are the equilibrium the FMU starts from.
    let fmu = Fmu::new();
    fmu.set("current", 0.04);
    let preview = fmu.get_vrs(&state_vrs());
    fmu.exit();
    let x = fmu.get_vrs(&state_vrs());
    assert_eq!(preview, x);
    assert!(fmu.get_vrs(&derivative_vrs()).iter().all(|d| d.abs() < 1e-6), "at rest: derivatives vanish");
    assert_eq!(fmu.get("p_brake"), fmu.get("brake_line.p[4]"));

    // States and derivatives cannot be set.
    for name in ["spool.x", "der(spool.x)", "brake_line.p[9]"] {
        let status = fmu.0.set(name, 0.0);
        assert_eq!(status, ERROR, "{name}");
    }
    // Unknowns: outputs and derivatives; knowns: inputs and states.
    let refused = [
        ("spool.x", "current"),
        ("current", "spool.x"),
        ("p_brake", "p_port_B"),
        ("der(spool.x)", "der(spool.v)"),
        ("p_brake", "spool.Mv"),
    ];
    for (unknown, known) in refused {
        assert_eq!(fmu.try_column(&[common::vr(unknown)], common::vr(known)), Err(ERROR), "d {unknown}/d {known}");
    }
    // A full A matrix leaves the state as it was, bit for bit.
    let _ = fmu.jacobian(&derivative_vrs(), &state_vrs());
    assert_eq!(fmu.get_vrs(&state_vrs()), x);

    // After a step the derivatives are those of the trajectory.
    fmu.set("current", 0.03);
    fmu.step(0.0, 0.01);
    let p0 = fmu.get("brake_line.p[4]");
    let rate = fmu.get("der(brake_line.p[4])");
    fmu.step(0.01, 1e-6);
    let slope = (fmu.get("brake_line.p[4]") - p0) / 1e-6;
    assert!((rate - slope).abs() <= 1e-2 * slope.abs(), "der(brake_line.p[4]) = {rate}, difference quotient {slope}");
}

#[test]
fn the_state_table_agrees_with_the_packaged_fmu_and_the_model() {
    let valve = valve((16, 16), 1);
    let nominal = valve.nominal();
    assert_eq!(STATES.len(), 76);
    assert_eq!(valve.dim(), 76, "all entries active for 16 segments");
    let mut seen = [false; 76];
    for (s, i) in STATES.iter().zip(indices(&valve)) {
        let i = i.expect("active");
        assert!(!seen[i], "{} maps to a taken index", s.name);
        seen[i] = true;
        assert_eq!(common::vr(s.name), s.vr, "{}", s.name);
        assert_eq!(common::vr(&format!("der({})", s.name)), s.derivative_vr);
        assert_eq!(s.nominal, nominal[i], "nominal of {}", s.name);
    }
    assert_eq!(STATES[14].name, "brake_line.p[4]");
    assert_eq!(valve.layout.name(valve.layout.index(STATES[14].group, STATES[14].element).unwrap()), "brake_line.p[4]");
}
