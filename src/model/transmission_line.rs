//! The brake line as a transmission line to the importer's brake (`load = port`;
//! validation/MODEL.md, "Brake port").
//!
//! A line of length `L` and bore `d` carries pressure waves at the speed `a = √(K/ρ)`,
//! `K` the oil's effective bulk modulus at the reference pressure `brake_line.p_wave`
//! (entrained air included, [`Oil::bulk_modulus`]). Its characteristic impedance is
//! `Zc = ρ·a/A` and its delay `T = L/a`. In the method of characteristics (Krus et al.
//! 1990; Hopsan's convention, `q` positive from the line into what it connects):
//!
//! - at the valve end, `p₁ = c₁ + Zc·q₁` with `c₁(t) = p₂(t − T) + Zc·q₂(t − T)`;
//! - at the brake end, `p₂ = c₂ + Zc·q₂` with `c₂(t) = p₁(t − T) + Zc·q₁(t − T)`.
//!
//! The importer's brake reports its inlet pressure `p` and the flow `q` it takes from the
//! line (`q = −q₂`), so the wave arriving at the valve is `c₁ = p − Zc·q` with `p`, `q`
//! taken `T` late, and the brake answers `p = c₂ − Zc·q` to the wave `c₂` the FMU sends.
//! The simulation holds the delay (the samples the importer set, interpolated at `t − T`,
//! and the waves sent, read `T` late): this module is the line's instantaneous part.
//!
//! Wall friction is the whole line's, with the lumped lines' law (laminar, blended into
//! Blasius), lumped at the valve end between the valve's port volume and the lossless line:
//! `p_B − R(q₁)·q₁ = c₁ + Zc·q₁`. `R/Zc` is 1.3 % laminar and about 3 % at the largest flows
//! of the paper's steps (Re ≈ 2900), where lumped losses are accurate (Krus 1994);
//! frequency-dependent friction is left out, as in the lumped lines.

use super::line::Line;
use super::oil::Oil;
use crate::interface::{BrakeLineParameters, OilParameters};

/// The brake line's transmission-line constants, derived once from the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TransmissionLine {
    /// Wave speed `a` [m/s].
    pub wave_speed: f64,
    /// Characteristic impedance `Zc = ρ·a/A` [Pa·s/m³].
    pub impedance: f64,
    /// Wave delay `T = L/a` [s].
    pub delay: f64,
    /// Laminar wall resistance of the whole line, lumped at the valve end [Pa·s/m³].
    pub resistance: f64,
    /// The whole line as one segment, for its friction law; and the oil's ρ and ν.
    friction: Line,
    rho: f64,
    nu: f64,
    /// The brake is at rest and takes no flow (the steady state the simulation starts in);
    /// otherwise the line answers the arriving wave.
    pub at_rest: bool,
}

impl TransmissionLine {
    /// The line of `line`'s length and bore, its wave speed from the oil at `line.p_wave`.
    pub fn new(line: &BrakeLineParameters, oil_params: &OilParameters, oil: &Oil) -> TransmissionLine {
        let area = std::f64::consts::FRAC_PI_4 * line.d * line.d;
        let wave_speed = (oil.bulk_modulus(line.p_wave) / oil_params.rho).sqrt();
        let mu = oil_params.rho * oil_params.nu;
        TransmissionLine {
            wave_speed,
            impedance: oil_params.rho * wave_speed / area,
            delay: line.L / wave_speed,
            resistance: 128.0 * mu * line.L / (std::f64::consts::PI * line.d.powi(4)),
            friction: Line::new(1, line.d, line.L, 0.0, 0.0),
            rho: oil_params.rho,
            nu: oil_params.nu,
            at_rest: false,
        }
    }

    /// The wave `c₁` arriving at the valve end from the brake's inlet pressure `p` and the
    /// flow `q` it takes, both as they were `T` ago.
    pub fn arriving_wave(&self, p: f64, q: f64) -> f64 {
        p - self.impedance * q
    }

    /// Flow `q₁` from the valve's port node at `p_b` into the line facing the wave `c₁`:
    /// `(p_b − c₁)/(Zc + R(q₁))`, with the resistance at the laminar estimate of `q₁` (the
    /// secant step's error is of the order of `(R/Zc)²`, below 0.1 %).
    pub fn flow_into_line(&self, p_b: f64, c1: f64) -> f64 {
        if self.at_rest {
            return 0.0;
        }
        let laminar = (p_b - c1) / (self.impedance + self.resistance);
        (p_b - c1) / (self.impedance + self.friction.friction_resistance(laminar, self.rho, self.nu))
    }

    /// The wave the valve end sends towards the brake, `p₁ + Zc·q₁ = c₁ + 2·Zc·q₁` (`p₁`
    /// the lossless line's end, behind the lumped resistance), which reaches it `T` later.
    pub fn leaving_wave(&self, p_b: f64, c1: f64) -> f64 {
        c1 + 2.0 * self.impedance * self.flow_into_line(p_b, c1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;

    #[test]
    fn friction_is_laminar_at_small_flows_and_blasius_at_large_ones() {
        let p = Parameters::default();
        let tl = TransmissionLine::new(&p.brake_line, &p.oil, &Oil::new(&p.oil));
        let r_small = tl.friction.friction_resistance(1e-7, 850.0, 1.4e-5);
        assert!((r_small / tl.resistance - 1.0).abs() < 1e-3, "{r_small} against {}", tl.resistance);
        // 1.9e-4 m3/s, the 40 mA step's largest flow: Re = 2930, Blasius f = 0.316 Re^-1/4.
        let q = 1.9e-4;
        let area = std::f64::consts::FRAC_PI_4 * 0.006 * 0.006;
        let (v, re) = (q / area, q / area * 0.006 / 1.4e-5);
        let blasius = 0.316 * re.powf(-0.25) * 1.5 / 0.006 * 0.5 * 850.0 * v * v / q;
        let r = tl.friction.friction_resistance(q, 850.0, 1.4e-5);
        assert!((r / blasius - 1.0).abs() < 0.06, "R = {r}, Blasius {blasius}");
        let q1 = tl.flow_into_line(3e6 + q * (tl.impedance + r), 3e6);
        assert!((q1 / q - 1.0).abs() < 1e-3, "secant flow {q1} against {q}");
    }

    #[test]
    fn table_3_line_has_the_delay_and_impedance_of_its_oil() {
        let p = Parameters::default();
        let oil = Oil::new(&p.oil);
        let tl = TransmissionLine::new(&p.brake_line, &p.oil, &oil);
        // At 5 MPa the 0.5 % entrained air is compressed to 0.1 % of its volume: K within
        // a few per cent of beta = 1.7 GPa, a = sqrt(K/rho) about 1.4 km/s.
        let k = tl.wave_speed * tl.wave_speed * p.oil.rho;
        assert!(k < p.oil.beta && k > 0.9 * p.oil.beta, "K = {k} Pa");
        let area = std::f64::consts::FRAC_PI_4 * 0.006 * 0.006;
        assert!((tl.impedance - 850.0 * tl.wave_speed / area).abs() < 1e-9 * tl.impedance);
        assert!((tl.delay - 1.5 / tl.wave_speed).abs() < 1e-15);
        assert!(tl.delay > 1.0e-3 && tl.delay < 1.15e-3, "T = {} s", tl.delay);
        // Laminar resistance, 128 mu L / (pi d^4), about 1 % of Zc.
        let r = 128.0 * 850.0 * 1.4e-5 * 1.5 / (std::f64::consts::PI * 0.006f64.powi(4));
        assert!((tl.resistance - r).abs() < 1e-9 * r);
        assert!(tl.resistance / tl.impedance > 0.005 && tl.resistance / tl.impedance < 0.03);
    }

    #[test]
    fn a_closed_brake_reflects_the_wave_and_a_matched_one_absorbs_it() {
        let p = Parameters::default();
        let tl = TransmissionLine::new(&p.brake_line, &p.oil, &Oil::new(&p.oil));
        let zc = tl.impedance;
        // A brake at 3 MPa taking no flow: c1 = 3 MPa; the valve end at 3 MPa sends 3 MPa.
        let c1 = tl.arriving_wave(3e6, 0.0);
        assert_eq!(c1, 3e6);
        assert_eq!(tl.flow_into_line(3e6, c1), 0.0);
        assert_eq!(tl.leaving_wave(3e6, c1), 3e6);
        // 1 MPa above the arriving wave drives (1 MPa)/(Zc + R) into the line, and the wave
        // sent rises by 2·Zc/(Zc + R) MPa.
        let q = tl.flow_into_line(4e6, c1);
        let r = tl.friction.friction_resistance(1e6 / (zc + tl.resistance), 850.0, 1.4e-5);
        assert!((q - 1e6 / (zc + r)).abs() < 1e-12 * q.abs());
        let w = tl.leaving_wave(4e6, c1);
        assert!((w - (3e6 + 2e6 * zc / (zc + r))).abs() < 1e-6);
        let rest = TransmissionLine { at_rest: true, ..tl };
        assert_eq!(rest.flow_into_line(4e6, c1), 0.0);
    }
}
