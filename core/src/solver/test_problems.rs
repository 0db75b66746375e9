//! Standard test problems with published reference solutions, for the
//! solver's tests and the benchmark (`bench/`).
//!
//! Each problem can hide its analytic Jacobian (`analytic_jacobian: false`)
//! to exercise the finite-difference path.

use super::OdeSystem;

/// Robertson's chemical kinetics (Robertson 1966; Hairer & Wanner, *Solving
/// ODEs II*, IV.1; problem ROBER of the Bari *Test Set for IVP Solvers*):
///
/// ```text
/// x1' = -k1 x1 + k3 x2 x3
/// x2' =  k1 x1 - k2 x2^2 - k3 x2 x3
/// x3' =  k2 x2^2
/// ```
/// with `k1 = 0.04, k2 = 3e7, k3 = 1e4`, `x(0) = (1, 0, 0)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Robertson {
    /// Rate constant of `A -> B`.
    pub k1: f64,
    /// Rate constant of `2B -> B + C`.
    pub k2: f64,
    /// Rate constant of `B + C -> A + C`.
    pub k3: f64,
    /// Offer the analytic Jacobian.
    pub analytic_jacobian: bool,
}

impl Robertson {
    /// Initial state.
    pub const X0: [f64; 3] = [1.0, 0.0, 0.0];
    /// Reference solution at `t = 40`, as quoted from Hairer & Wanner,
    /// *Solving ODEs II* (independent tight-tolerance solutions agree to about
    /// 1e-13 relative).
    pub const REF_T40: [f64; 3] = [0.715_827_068_719_326_7, 9.185_534_764_557e-6, 0.284_163_745_745_863_6];
    /// Reference solution at `t = 1e11` (Bari *Test Set for IVP Solvers*,
    /// problem ROBER, `solut`: RADAU in extended precision, rtol = atol = 1.1e-18).
    pub const REF_T1E11: [f64; 3] = [0.208_334_014_970_125_5e-7, 0.833_336_077_033_471_3e-13, 0.999_999_979_166_505];

    /// The standard rate constants, with analytic Jacobian.
    pub fn new() -> Self {
        Robertson { k1: 0.04, k2: 3e7, k3: 1e4, analytic_jacobian: true }
    }
}

impl Default for Robertson {
    fn default() -> Self {
        Self::new()
    }
}

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let (a, b, c) = (self.k1 * x[0], self.k2 * x[1] * x[1], self.k3 * x[1] * x[2]);
        dx[0] = -a + c;
        dx[1] = a - b - c;
        dx[2] = b;
    }
    fn jacobian(&self, _t: f64, x: &[f64], jac: &mut [f64]) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        // Column-major: jac[i + 3 j] = d f_i / d x_j.
        jac[0] = -self.k1;
        jac[1] = self.k1;
        jac[2] = 0.0;
        jac[3] = self.k3 * x[2];
        jac[4] = -2.0 * self.k2 * x[1] - self.k3 * x[2];
        jac[5] = 2.0 * self.k2 * x[1];
        jac[6] = self.k3 * x[1];
        jac[7] = -self.k3 * x[1];
        jac[8] = 0.0;
        true
    }
}

/// Van der Pol's oscillator in Liénard-scaled form (Hairer & Wanner, *Solving
/// ODEs II*, IV.1; problem VDPOL of the Bari *Test Set for IVP Solvers*):
///
/// ```text
/// x1' = x2
/// x2' = ((1 - x1^2) x2 - x1) / eps
/// ```
/// With `eps = 1/mu^2` and time scaled by `mu` this is the classical
/// `y'' - mu (1 - y^2) y' + y = 0`; `eps = 1e-6` is `mu = 1000`, and the
/// Test Set integrates it over `[0, 2]` (`[0, 2000]` in unscaled time) from
/// `x(0) = (2, 0)`.
#[derive(Clone, Debug, PartialEq)]
pub struct VanDerPol {
    /// Stiffness parameter `eps = 1/mu^2`.
    pub eps: f64,
    /// Offer the analytic Jacobian.
    pub analytic_jacobian: bool,
}

impl VanDerPol {
    /// Initial state.
    pub const X0: [f64; 2] = [2.0, 0.0];
    /// Reference solution at `t = 2` for `eps = 1e-6` (`mu = 1000`), from the
    /// Bari *Test Set for IVP Solvers*, problem VDPOL, `solut`: RADAU in
    /// extended precision, rtol = atol = h0 = 1.1e-18.
    pub const REF_T2_MU1000: [f64; 2] = [0.170_616_773_217_048_3e1, -0.892_809_701_024_797_5];

    /// The oscillator with parameter `mu` (so `eps = 1/mu^2`), analytic Jacobian.
    pub fn with_mu(mu: f64) -> Self {
        VanDerPol { eps: 1.0 / (mu * mu), analytic_jacobian: true }
    }
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = ((1.0 - x[0] * x[0]) * x[1] - x[0]) / self.eps;
    }
    fn jacobian(&self, _t: f64, x: &[f64], jac: &mut [f64]) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        jac[0] = 0.0;
        jac[1] = (-2.0 * x[0] * x[1] - 1.0) / self.eps;
        jac[2] = 1.0;
        jac[3] = (1.0 - x[0] * x[0]) / self.eps;
        true
    }
}

/// A linear, non-autonomous problem with a closed-form solution: a damped
/// rotation plus a forced first-order lag,
///
/// ```text
/// x1' = -a x1 + w x2
/// x2' = -w x1 - a x2
/// x3' = -k (x3 - cos t)
/// ```
/// Stiff when `k` is large. See [`LinearTest::exact`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearTest {
    /// Damping `a` of the rotation.
    pub decay: f64,
    /// Angular frequency `w` of the rotation.
    pub omega: f64,
    /// Rate `k` of the lag (its eigenvalue is `-k`).
    pub rate: f64,
    /// Offer the analytic Jacobian.
    pub analytic_jacobian: bool,
}

impl LinearTest {
    /// A problem with the given `a`, `w`, `k` and analytic Jacobian.
    pub fn new(decay: f64, omega: f64, rate: f64) -> Self {
        LinearTest { decay, omega, rate, analytic_jacobian: true }
    }

    /// Exact solution at `t` from `x0` at time 0.
    pub fn exact(&self, t: f64, x0: &[f64; 3]) -> [f64; 3] {
        let (a, w, k) = (self.decay, self.omega, self.rate);
        let e = (-a * t).exp();
        let (s, c) = (w * t).sin_cos();
        // Particular solution of x3' = -k x3 + k cos t.
        let p = |t: f64| k * (k * t.cos() + t.sin()) / (k * k + 1.0);
        [e * (x0[0] * c + x0[1] * s), e * (-x0[0] * s + x0[1] * c), (x0[2] - p(0.0)) * (-k * t).exp() + p(t)]
    }
}

impl OdeSystem for LinearTest {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let (a, w, k) = (self.decay, self.omega, self.rate);
        dx[0] = -a * x[0] + w * x[1];
        dx[1] = -w * x[0] - a * x[1];
        dx[2] = -k * (x[2] - t.cos());
    }
    fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut [f64]) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        let (a, w, k) = (self.decay, self.omega, self.rate);
        jac.copy_from_slice(&[-a, -w, 0.0, w, -a, 0.0, 0.0, 0.0, -k]);
        true
    }
}

/// The one-dimensional Brusselator reaction-diffusion system with `n` grid
/// points (Hairer & Wanner, *Solving ODEs II*, IV.1, problem BRUSS), `2n`
/// states ordered `(u_1, v_1, u_2, v_2, ...)` so that the Jacobian is banded:
///
/// ```text
/// u_i' = 1 + u_i^2 v_i - 4 u_i + c (u_{i-1} - 2 u_i + u_{i+1})
/// v_i' = 3 u_i - u_i^2 v_i     + c (v_{i-1} - 2 v_i + v_{i+1})
/// ```
/// with `c = alpha (n + 1)^2`, boundary values `u = 1`, `v = 3`, and
/// `u_i(0) = 1 + sin(2 pi x_i)`, `v_i(0) = 3`, `x_i = i / (n + 1)`. The standard
/// `alpha = 1/50` on `[0, 10]`; stiffness grows with `alpha n^2`. With `n = 15`
/// it has the size of the valve model (30 states).
#[derive(Clone, Debug, PartialEq)]
pub struct Brusselator {
    /// Grid points (the system has `2 n` states).
    pub n: usize,
    /// Diffusion coefficient.
    pub alpha: f64,
    /// Offer the analytic Jacobian.
    pub analytic_jacobian: bool,
}

impl Brusselator {
    /// The standard problem (`alpha = 1/50`) on `n` grid points, analytic Jacobian.
    pub fn new(n: usize) -> Self {
        Brusselator { n, alpha: 1.0 / 50.0, analytic_jacobian: true }
    }

    /// Initial state.
    pub fn initial(&self) -> Vec<f64> {
        let h = 1.0 / (self.n + 1) as f64;
        (1..=self.n).flat_map(|i| [1.0 + (2.0 * std::f64::consts::PI * i as f64 * h).sin(), 3.0]).collect()
    }

    fn c(&self) -> f64 {
        self.alpha * ((self.n + 1) as f64).powi(2)
    }
}

impl OdeSystem for Brusselator {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let (n, c) = (self.n, self.c());
        for i in 0..n {
            let (u, v) = (x[2 * i], x[2 * i + 1]);
            let (ul, vl) = if i == 0 { (1.0, 3.0) } else { (x[2 * i - 2], x[2 * i - 1]) };
            let (ur, vr) = if i + 1 == n { (1.0, 3.0) } else { (x[2 * i + 2], x[2 * i + 3]) };
            let uuv = u * u * v;
            dx[2 * i] = 1.0 + uuv - 4.0 * u + c * (ul - 2.0 * u + ur);
            dx[2 * i + 1] = 3.0 * u - uuv + c * (vl - 2.0 * v + vr);
        }
    }
    fn jacobian(&self, _t: f64, x: &[f64], jac: &mut [f64]) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        let (n, c) = (self.n, self.c());
        let m = 2 * n;
        jac.iter_mut().for_each(|v| *v = 0.0);
        let mut set = |row: usize, col: usize, v: f64| jac[row + col * m] = v;
        for i in 0..n {
            let (u, v) = (x[2 * i], x[2 * i + 1]);
            let (iu, iv) = (2 * i, 2 * i + 1);
            set(iu, iu, 2.0 * u * v - 4.0 - 2.0 * c);
            set(iu, iv, u * u);
            set(iv, iu, 3.0 - 2.0 * u * v);
            set(iv, iv, -u * u - 2.0 * c);
            if i > 0 {
                set(iu, iu - 2, c);
                set(iv, iv - 2, c);
            }
            if i + 1 < n {
                set(iu, iu + 2, c);
                set(iv, iv + 2, c);
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic Jacobians agree with central differences.
    fn check_jacobian<S: OdeSystem>(sys: &S, t: f64, x: &[f64]) {
        let n = sys.dim();
        let mut jac = vec![0.0; n * n];
        assert!(sys.jacobian(t, x, &mut jac));
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let d = 1e-7 * x[j].abs().max(1e-3);
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[j] += d;
            xm[j] -= d;
            sys.rhs(t, &xp, &mut fp);
            sys.rhs(t, &xm, &mut fm);
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * d);
                let tol = 1e-5 * (1.0 + jac[i + j * n].abs());
                assert!((fd - jac[i + j * n]).abs() < tol, "J[{i},{j}] = {} vs {fd}", jac[i + j * n]);
            }
        }
    }

    #[test]
    fn analytic_jacobians_are_right() {
        check_jacobian(&Robertson::new(), 0.0, &[0.7, 1e-5, 0.3]);
        check_jacobian(&VanDerPol::with_mu(10.0), 0.0, &[1.5, -0.7]);
        check_jacobian(&LinearTest::new(0.3, 2.0, 50.0), 0.4, &[1.0, -1.0, 0.5]);
        let b = Brusselator::new(4);
        check_jacobian(&b, 0.0, &b.initial());
    }

    #[test]
    fn linear_exact_solution_satisfies_the_ode() {
        let p = LinearTest::new(0.3, 2.0, 5.0);
        let x0 = [1.0, 0.5, 2.0];
        assert_eq!(p.exact(0.0, &x0), x0);
        let (t, d) = (0.7, 1e-6);
        let (xp, xm) = (p.exact(t + d, &x0), p.exact(t - d, &x0));
        let mut f = [0.0; 3];
        p.rhs(t, &p.exact(t, &x0), &mut f);
        for i in 0..3 {
            assert!(((xp[i] - xm[i]) / (2.0 * d) - f[i]).abs() < 1e-7);
        }
    }
}
