//! Hydraulic line (brake line, return line) as `n` lumped segments.
//!
//! The paper lumps each line into the volumes of Eq 8 and 10. Here a line of
//! diameter `d` and length `L` is `n` segments, each with fluid inertia and wall
//! friction (a flow state), between `n + 1` pressure nodes with the segments'
//! compressibility (half a segment at each end node, whole segments inside).
//! The end nodes also hold the volumes of what the line connects (valve port,
//! actuator chamber, relief valve inlet). Wall friction is quasi-steady:
//! laminar `f = 64/Re` blended smoothly into Blasius `f = 0.316·Re^-¼`
//! (frequency-dependent friction is left out).

use super::oil::Oil;

/// Geometry and fluid data of one lumped line, derived once from the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Number of segments.
    pub segments: usize,
    /// Inner diameter [m].
    pub d: f64,
    /// Flow area [m²].
    pub area: f64,
    /// Length of one segment [m].
    pub l_seg: f64,
    /// Volume of each node [m³], `segments + 1` entries.
    pub node_volume: Vec<f64>,
    /// Reciprocals of the node volumes [1/m³] (the rates multiply by them).
    inv_node_volume: Vec<f64>,
}

/// What the friction law needs of the oil and the geometry, computed once per evaluation.
struct Friction {
    inv_area: f64,
    re_per_velocity: f64,
    drop_per_fre_velocity: f64,
}

/// f·Re at the mean velocity `v`: the larger of laminar 64 and Blasius 0.316·Re^¾, blended
/// by a 4-norm; (0.316·Re^¾)⁴ = 0.316⁴·Re³ needs no power function.
#[inline]
fn friction_re(v: f64, c: &Friction) -> f64 {
    let re = (v * v + 1e-12).sqrt() * c.re_per_velocity;
    const LAMINAR4: f64 = 64.0 * 64.0 * 64.0 * 64.0;
    const BLASIUS4: f64 = 0.316 * 0.316 * 0.316 * 0.316;
    (LAMINAR4 + BLASIUS4 * re * re * re).sqrt().sqrt()
}

impl Line {
    /// A line of `segments` segments; `v_start`, `v_end` are the volumes at its ends.
    pub fn new(segments: usize, d: f64, length: f64, v_start: f64, v_end: f64) -> Line {
        let area = std::f64::consts::FRAC_PI_4 * d * d;
        let l_seg = length / segments as f64;
        let v_seg = area * l_seg;
        let mut node_volume = vec![v_seg; segments + 1];
        node_volume[0] = v_start + 0.5 * v_seg;
        node_volume[segments] = v_end + 0.5 * v_seg;
        let inv_node_volume = node_volume.iter().map(|v| 1.0 / v).collect();
        Line { segments, d, area, l_seg, node_volume, inv_node_volume }
    }

    /// No segments: one node of volume `v` (the valve's port where the brake line is a
    /// transmission line, `load = port`).
    pub fn port_node(d: f64, v: f64) -> Line {
        let area = std::f64::consts::FRAC_PI_4 * d * d;
        Line { segments: 0, d, area, l_seg: 0.0, node_volume: vec![v], inv_node_volume: vec![1.0 / v] }
    }

    /// Volume of the line itself [m³].
    pub fn volume(&self) -> f64 {
        self.area * self.l_seg * self.segments as f64
    }

    /// Pressure drop of wall friction over one segment at flow `q` [Pa].
    pub fn friction(&self, q: f64, rho: f64, nu: f64) -> f64 {
        self.friction_drop(q, &self.friction_constants(rho, nu))
    }

    fn friction_constants(&self, rho: f64, nu: f64) -> Friction {
        Friction {
            inv_area: 1.0 / self.area,
            re_per_velocity: self.d / nu,
            drop_per_fre_velocity: rho * nu * self.l_seg / (2.0 * self.d * self.d),
        }
    }

    #[inline]
    fn friction_drop(&self, q: f64, c: &Friction) -> f64 {
        let v = q * c.inv_area;
        friction_re(v, c) * c.drop_per_fre_velocity * v
    }

    /// Wall friction over one segment per unit flow at flow `q` [Pa·s/m³]: the laminar
    /// `128·μ·l/(π·d⁴)` at small flows, more where the flow turns turbulent.
    pub fn friction_resistance(&self, q: f64, rho: f64, nu: f64) -> f64 {
        let c = self.friction_constants(rho, nu);
        friction_re(q * c.inv_area, &c) * c.drop_per_fre_velocity * c.inv_area
    }

    /// Rates of the line's states.
    ///
    /// `p` are the node pressures, `q` the segment flows (node `k` to `k + 1`);
    /// `q_in` enters node 0 and `q_out` leaves the last node. Writes `dp` and `dq`.
    /// Each node's bulk modulus is the oil's at its own pressure ([`Oil::bulk_modulus`]).
    // The arguments are the equation's quantities, each named as in MODEL.md.
    #[allow(clippy::too_many_arguments)]
    pub fn rates(
        &self,
        oil: &Oil,
        rho: f64,
        nu: f64,
        p: &[f64],
        q: &[f64],
        q_in: f64,
        q_out: f64,
        dp: &mut [f64],
        dq: &mut [f64],
    ) {
        let n = self.segments;
        let inv_inertance = self.area / (rho * self.l_seg);
        let c = self.friction_constants(rho, nu);
        for k in 0..n {
            dq[k] = (p[k] - p[k + 1] - self.friction_drop(q[k], &c)) * inv_inertance;
        }
        for k in 0..=n {
            let inflow = if k == 0 { q_in } else { q[k - 1] };
            let outflow = if k == n { q_out } else { q[k] };
            dp[k] = oil.bulk_modulus(p[k]) * self.inv_node_volume[k] * (inflow - outflow);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;

    /// The nodes share the line's volume (half a segment at each end) plus what the ends
    /// connect; friction is Hagen-Poiseuille's at small flows and Blasius' at large ones.
    #[test]
    fn the_nodes_hold_the_lines_volume_and_the_wall_friction_is_poiseuille_then_blasius() {
        let (d, length, v0, v1) = (6e-3, 2.0, 3e-6, 5e-6);
        let line = Line::new(4, d, length, v0, v1);
        let total: f64 = line.node_volume.iter().sum();
        let pipe = std::f64::consts::PI / 4.0 * d * d * length;
        assert!((total - (pipe + v0 + v1)).abs() < 1e-15, "{total} against {}", pipe + v0 + v1);
        assert!((line.volume() - pipe).abs() < 1e-18);
        assert!(
            (line.node_volume[1] - pipe / 4.0).abs() < 1e-18 && (line.node_volume[0] - v0 - pipe / 8.0).abs() < 1e-18
        );
        let (rho, nu) = (850.0, 1.4e-5);
        let mu = rho * nu;
        let q = 1e-8; // Re about 0.13
        let poiseuille = 128.0 * mu * line.l_seg * q / (std::f64::consts::PI * d.powi(4));
        assert!((line.friction(q, rho, nu) - poiseuille).abs() < 1e-6 * poiseuille, "laminar");
        assert!((line.friction_resistance(q, rho, nu) - poiseuille / q).abs() < 1e-6 * poiseuille / q);
        assert_eq!(line.friction(-q, rho, nu), -line.friction(q, rho, nu));
        let v = 1e5 * nu / d; // Re = 1e5
        let q = v * line.area;
        let blasius = 0.316 * 1e5f64.powf(-0.25) * line.l_seg / d * rho * v * v / 2.0;
        assert!(
            (line.friction(q, rho, nu) - blasius).abs() < 1e-5 * blasius,
            "{} against {blasius}",
            line.friction(q, rho, nu)
        );
    }

    /// Each segment's flow is driven by its pressure difference less friction over its
    /// inertance `ρ·l/A`; each node's pressure by its net inflow over its capacitance.
    #[test]
    fn segments_accelerate_by_their_pressure_drop_and_nodes_fill_by_their_net_inflow() {
        let params = Parameters::default();
        let oil = Oil::new(&params.oil);
        let (rho, nu) = (params.oil.rho, params.oil.nu);
        let line = Line::new(3, 6e-3, 1.5, 2e-6, 4e-6);
        let p = [5e6, 4.9e6, 4.95e6, 4.7e6];
        let q = [2e-5, -1e-5, 3e-5];
        let (q_in, q_out) = (2.5e-5, 1e-6);
        let (mut dp, mut dq) = ([0.0; 4], [0.0; 3]);
        line.rates(&oil, rho, nu, &p, &q, q_in, q_out, &mut dp, &mut dq);
        let inertance = rho * line.l_seg / line.area;
        for k in 0..3 {
            let expected = (p[k] - p[k + 1] - line.friction(q[k], rho, nu)) / inertance;
            assert!((dq[k] - expected).abs() < 1e-9 * expected.abs(), "segment {k}: {} against {expected}", dq[k]);
        }
        let inflows = [q_in, q[0], q[1], q[2]];
        let outflows = [q[0], q[1], q[2], q_out];
        for k in 0..4 {
            let expected = oil.bulk_modulus(p[k]) / line.node_volume[k] * (inflows[k] - outflows[k]);
            assert!((dp[k] - expected).abs() < 1e-9 * expected.abs(), "node {k}: {} against {expected}", dp[k]);
        }
    }
}
