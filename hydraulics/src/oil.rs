//! The oil's compressibility: liquid with entrained air bubbles that hold the oil's vapour,
//! so that its compliance grows without bound as the pressure falls to the vapour pressure
//! and no volume can be driven below it (the valve's validation/MODEL.md, "Air release and cavitation").
//!
//! Per unit of a node's volume, with the gauge pressure `p` and `z = p + p_atm − p_v` the
//! air's partial pressure in the bubbles (absolute pressure less the vapour's):
//!
//! ```text
//! S(p) = (1 − α)·p/β + α·(1 − (z0/z)^(1/n)),    z0 = p_atm − p_v
//! c(p) = dS/dp = (1 − α)/β + α/(n·z)·(z0/z)^(1/n)
//! ```
//!
//! `S` is the oil volume (at the tank's pressure) a unit volume holds beyond what it holds at
//! 0 Pa gauge: the liquid's compression plus the bubbles' shrinking (`α`: air volume fraction
//! at atmospheric pressure, `n`: polytropic index). A node's rate is
//! `p' = (q_in − q_out)/(V·c(p))` and its stored volume `V·S(p)`. With `α = 0` both are the
//! constant-β law of the paper (`c = 1/β`).
//!
//! Below `z_f = 1 Pa` (the "minimum valid pressure" of Simscape's isothermal liquid) the
//! compliance goes on growing linearly with the slope it has there, so that pressures an
//! integrator might probe far below the vapour pressure still give a finite, positive
//! compliance, and `c` stays C¹. Above it the bubbles hold `α·z0/z_f` (500 node volumes at
//! α = 0.5 %, one at α = 10⁻⁵): a separating column's cavity grows at the vapour pressure.

/// Air partial pressure [Pa] where the gas law hands over to its linear continuation.
const FLOOR: f64 = 1.0;

/// What the law is made of: the oil's properties (SI, pressures absolute).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Properties {
    /// Bulk modulus of the air-free liquid `β` [Pa].
    pub beta: f64,
    /// Entrained air volume fraction at atmospheric pressure `α` [1].
    pub air_fraction: f64,
    /// Polytropic index `n` of the entrained air [1].
    pub polytropic_index: f64,
    /// Absolute pressure of the gauge reference [Pa].
    pub p_atm: f64,
    /// Absolute vapour pressure of the oil [Pa], below `p_atm`.
    pub p_vapour: f64,
}

/// The compressibility law, derived once from the oil's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oil {
    /// Liquid compliance `(1 − α)/β` [1/Pa].
    liquid: f64,
    /// Entrained air volume fraction at atmospheric pressure `α`.
    air: f64,
    /// `p_atm − p_v` [Pa]: gauge pressure + this = air partial pressure `z`.
    z0: f64,
    /// `1/n`; `isothermal` when `n = 1` (no power function needed).
    inv_n: f64,
    isothermal: bool,
    /// Floor `z_f` [Pa], gas compliance `c_f` there [1/Pa], its slope factor `(1 + 1/n)/z_f`
    /// and the gas term `α·(1 − (z0/z_f)^(1/n))` of `S` there.
    z_floor: f64,
    c_floor: f64,
    slope_floor: f64,
    s_floor: f64,
}

impl Oil {
    /// The law of the properties `p` (anything that converts into [`Properties`], such as a
    /// model's generated oil parameters); `p_vapour < p_atm` is the caller's to check.
    pub fn new(p: impl Into<Properties>) -> Oil {
        let p: Properties = p.into();
        let z0 = p.p_atm - p.p_vapour;
        let inv_n = 1.0 / p.polytropic_index;
        let isothermal = p.polytropic_index == 1.0;
        let z_floor = FLOOR;
        let g = (z0 / z_floor).powf(inv_n);
        Oil {
            liquid: (1.0 - p.air_fraction) / p.beta,
            air: p.air_fraction,
            z0,
            inv_n,
            isothermal,
            z_floor,
            c_floor: p.air_fraction * inv_n * g / z_floor,
            slope_floor: (1.0 + inv_n) / z_floor,
            s_floor: p.air_fraction * (1.0 - g),
        }
    }

    /// `(z0/z)^(1/n)` for `z ≥ z_f`.
    #[inline]
    fn expansion(&self, z: f64) -> f64 {
        let r = self.z0 / z;
        if self.isothermal {
            r
        } else {
            r.powf(self.inv_n)
        }
    }

    /// Compliance `c(p) = dS/dp` [1/Pa] at gauge pressure `p`: `1/c` is the effective bulk modulus.
    #[inline]
    pub fn compliance(&self, p: f64) -> f64 {
        let z = p + self.z0;
        if z >= self.z_floor {
            self.liquid + self.air * self.inv_n * self.expansion(z) / z
        } else {
            self.liquid + self.c_floor * (1.0 + self.slope_floor * (self.z_floor - z))
        }
    }

    /// Effective bulk modulus `1/c(p)` [Pa] at gauge pressure `p`, what the pressure rates
    /// multiply by. Isothermal (`n = 1`): `z²/((1 − α)/β·z² + α·z0)`, one division.
    #[inline]
    pub fn bulk_modulus(&self, p: f64) -> f64 {
        let z = p + self.z0;
        if self.isothermal && z >= self.z_floor {
            let z2 = z * z;
            z2 / (self.liquid * z2 + self.air * self.z0)
        } else {
            1.0 / self.compliance(p)
        }
    }

    /// Stored volume per unit volume `S(p)` (`S(0) = 0`), whose derivative is [`Oil::compliance`].
    #[inline]
    pub fn stored(&self, p: f64) -> f64 {
        let z = p + self.z0;
        if z >= self.z_floor {
            self.liquid * p + self.air * (1.0 - self.expansion(z))
        } else {
            let d = self.z_floor - z;
            self.liquid * p + self.s_floor - self.c_floor * d * (1.0 + 0.5 * self.slope_floor * d)
        }
    }

    /// The gauge pressure `p` at which `S(p) = s` (`S` rises strictly where `β` is finite):
    /// the inverse of [`Oil::stored`], for a model whose state is a stored volume. Isothermal
    /// (`n = 1`) above the floor `L·z² + b·z − α·z0 = 0` (`L = (1 − α)/β`, `b = α − L·z0 − s`)
    /// in the cancellation-free form; otherwise Newton's method from above, where `S` is
    /// concave in `z` and the iterates fall monotonically; below the floor the quadratic of
    /// the continuation.
    pub fn pressure(&self, s: f64) -> f64 {
        let (l, a, z0) = (self.liquid, self.air, self.z0);
        if a == 0.0 {
            return s / l;
        }
        let s_floor_total = self.stored(self.z_floor - z0);
        if s >= s_floor_total {
            let z = if self.isothermal {
                let b = a - l * z0 - s;
                let root = (b * b + 4.0 * l * a * z0).sqrt();
                if b < 0.0 {
                    (root - b) / (2.0 * l)
                } else {
                    2.0 * a * z0 / (b + root)
                }
            } else {
                self.newton(s)
            };
            return z.max(self.z_floor) - z0;
        }
        // Below the floor S = L·p + s_f − c_f·d·(1 + d·slope/2), d = z_f − z: a quadratic in d.
        let k = 0.5 * self.c_floor * self.slope_floor;
        let rest = s - l * (self.z_floor - z0) - self.s_floor;
        let lin = l + self.c_floor;
        let d = -2.0 * rest / (lin + (lin * lin - 4.0 * k * rest).sqrt());
        self.z_floor - d - z0
    }

    /// `z ≥ z_f` with `S(z − z0) = s` by Newton's method (polytropic air).
    fn newton(&self, s: f64) -> f64 {
        let mut z = (self.z0 + s / self.liquid).max(self.z_floor);
        for _ in 0..100 {
            let p = z - self.z0;
            let step = (self.stored(p) - s) / self.compliance(p);
            z = (z - step).max(self.z_floor);
            if step.abs() <= 1e-13 * z {
                break;
            }
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::{Oil, Properties};

    /// The valve's default oil (modelDescription/BrakePressureServoValve.xml, `oil.*`).
    const DEFAULT: Properties =
        Properties { beta: 1.7e9, air_fraction: 0.005, polytropic_index: 1.0, p_atm: 101325.0, p_vapour: 1000.0 };

    #[test]
    fn compliance_is_the_derivative_of_the_stored_volume_and_stays_finite_and_positive() {
        for (air, n) in [(0.005, 1.0), (0.01, 1.4), (0.0, 1.0)] {
            let mut p = DEFAULT;
            p.air_fraction = air;
            p.polytropic_index = n;
            let oil = Oil::new(p);
            assert_eq!(oil.stored(0.0), 0.0);
            for pg in [-2e5, -1e5, -9.9e4, 0.0, 6e5, 1e7] {
                let (b, c) = (oil.bulk_modulus(pg), oil.compliance(pg));
                assert!((b * c - 1.0).abs() < 1e-14, "{pg}: {b} {c}");
            }
            let mut last = f64::INFINITY;
            // Air partial pressure z from 10 MPa below zero to 1 GPa, denser near zero.
            let mut zs: Vec<f64> = (0..=400).map(|k| -1e7 * (1.0 - k as f64 / 400.0).powi(8)).collect();
            zs.extend((-60..=90).map(|k| 10f64.powf(k as f64 / 10.0)));
            for z in zs {
                let pg = z - oil.z0;
                let c = oil.compliance(pg);
                assert!(c.is_finite() && c >= 1.0 / p.beta * (1.0 - air) && c > 0.0, "c({pg}) = {c}");
                // Compliance falls as pressure rises (air: strictly).
                if air > 0.0 {
                    assert!(c <= last, "c not decreasing at {pg}");
                }
                last = c;
                let h = 1e-6 * z.abs().max(1e3);
                let numeric = (oil.stored(pg + h) - oil.stored(pg - h)) / (2.0 * h);
                assert!((numeric - c).abs() <= 1e-5 * c, "{air} {n}: S'({pg}) = {numeric}, c = {c}");
            }
            // Continuous with its derivative at the floor.
            let zf = oil.z_floor - oil.z0;
            let (a, b) = (oil.compliance(zf + 1e-9), oil.compliance(zf - 1e-9));
            assert!((a - b).abs() <= 1e-6 * a, "{a} {b}");
            let slope = |p: f64, h: f64| (oil.compliance(p + h) - oil.compliance(p - h)) / (2.0 * h);
            if air > 0.0 {
                let (above, below) = (slope(zf + 1e-5, 1e-6), slope(zf - 1e-5, 1e-6));
                assert!((above - below).abs() <= 1e-3 * above.abs(), "slopes {above} {below}");
            }
        }
    }

    #[test]
    fn without_air_the_law_is_the_constant_bulk_modulus() {
        let mut p = DEFAULT;
        p.air_fraction = 0.0;
        let oil = Oil::new(p);
        for pg in [-1e6, 0.0, 1e5, 1e7] {
            assert_eq!(oil.compliance(pg), 1.0 / p.beta);
            assert!((oil.stored(pg) - pg / p.beta).abs() <= 1e-15 * (1.0 + pg.abs() / p.beta));
        }
    }

    #[test]
    fn pressure_inverts_the_stored_volume() {
        for (air, n) in [(0.005, 1.0), (0.01, 1.4), (0.0, 1.0), (1e-5, 1.0)] {
            let oil = Oil::new(Properties { air_fraction: air, polytropic_index: n, ..DEFAULT });
            for pg in [-100_324.5, -1.2e5, -9.9e4, -5e4, 0.0, 1.0, 6e5, 3e6, 2e7] {
                let back = oil.pressure(oil.stored(pg));
                assert!((back - pg).abs() <= 1e-9 * pg.abs().max(1e3), "{air} {n}: p({pg}) = {back}");
            }
        }
    }
}
