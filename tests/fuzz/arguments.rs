//! Random arguments: value references, values, lists of them.

use super::world::World;
use crate::harness::*;

impl World<'_> {
    /// A value reference: mostly of a variable of `base`, sometimes unknown or of another type.
    pub fn vr(&mut self, base: Base) -> u32 {
        let r = &mut self.rng;
        match r.below(10) {
            0 => *r.pick(&[9999, u32::MAX, 86, 87, 1 << 31]),
            1 => r.next() as u32,
            2 => r.pick(variables()).vr,
            _ => {
                let of_base: Vec<&Var> = variables().iter().filter(|v| v.base == base).collect();
                if of_base.is_empty() {
                    r.below(100) as u32
                } else {
                    r.pick(&of_base).vr
                }
            }
        }
    }

    /// A Real value for `v` (or any): mostly plausible, sometimes out of range or nasty.
    pub fn real_value(&mut self, v: Option<&Var>) -> f64 {
        let r = &mut self.rng;
        match r.below(12) {
            0 => *r.pick(&NASTY),
            1 => f64::from_bits(r.next()),
            2 => match v.and_then(|v| v.min.zip(v.max)) {
                Some((lo, hi)) => {
                    if r.chance(0.5) {
                        lo - (hi - lo) * r.unit() - 1e-300
                    } else {
                        hi + (hi - lo) * r.unit() + 1e-300
                    }
                }
                None => r.range(-1e9, 1e9),
            },
            _ => match v {
                Some(v) if v.name == "current" => match r.below(6) {
                    0 => r.range(-1.0, 1.0),
                    1 => r.pick(&[0.05, -0.05, 0.0500001, 1.0, -1.0]).to_owned(),
                    _ => r.range(-0.06, 0.06),
                },
                Some(v) if v.name == "p_supply" => match r.below(5) {
                    0 => *r.pick(&[0.0, 35e6, 1.0, 1e5, 5e-324]),
                    _ => r.range(0.0, 35e6),
                },
                Some(v) if v.name == "F_load" => match r.below(5) {
                    0 => *r.pick(&[1e12, -1e12, 1e30, -1e30]),
                    _ => r.range(-2e4, 2e4),
                },
                Some(v) => match (v.min, v.max, v.start) {
                    (Some(lo), Some(hi), _) if r.chance(0.2) => r.range(lo, hi),
                    (_, _, Some(s)) if s != 0.0 => {
                        let x = s * r.log_range(0.5, 2.0);
                        let x = v.min.map_or(x, |m| x.max(m));
                        v.max.map_or(x, |m| x.min(m))
                    }
                    _ => r.range(-1.0, 1.0),
                },
                None => r.range(-10.0, 10.0),
            },
        }
    }

    pub fn int_value(&mut self, v: Option<&Var>) -> i32 {
        let r = &mut self.rng;
        match r.below(8) {
            0 => *r.pick(&[i32::MIN, i32::MAX, -1, 0, 3, 17, 1 << 20]),
            1 => r.next() as i32,
            _ => match v {
                Some(v) if v.name == "solver.max_steps" => *r.pick(&[1, 2, 3, 10, 100, 1000, 3000]),
                Some(v) if v.name.ends_with("segments") => 1 + r.below(5) as i32,
                Some(v) if v.name == "valve" => 1 + r.below(2) as i32,
                Some(v) => v.start.unwrap_or(1.0) as i32,
                None => r.below(5) as i32,
            },
        }
    }

    /// A list of value references of `base` and its length.
    pub fn vrs(&mut self, base: Base) -> Vec<u32> {
        let n = match self.rng.below(10) {
            0 => 0,
            1..=6 => 1,
            7 | 8 => 2 + self.rng.below(3),
            _ => 5 + self.rng.below(20),
        };
        (0..n).map(|_| self.vr(base)).collect()
    }

    pub fn null(&mut self, p: f64) -> bool {
        self.rng.chance(p)
    }
}
