//! The campaign's figures of one rollout, as `cosim/campaign_run.py`'s `metrics` computes them
//! from the same samples: the stop (the first sample at or below `v_stop`), its distance and
//! time, the anti-skid efficiency (AIR1739: the mean achieved friction over the runway's peak,
//! trapezoidal over the controlled window, as `numpy.trapezoid`, its sum by numpy's pairwise
//! summation), the largest brake pressure and the share of samples with the wheel locked.

use serde::Deserialize;

use crate::antiskid::Gains;
use crate::rollout::{column, COLUMNS};

/// The slip above which the wheel counts as locked (`campaign_run.LOCKED_SLIP`).
pub const LOCKED_SLIP: f64 = 0.9;

/// What the efficiency needs besides the signals: the aircraft share on the wheel, the
/// gravity of the wheel model and the peak of the runway's mu-slip curve.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Efficiency {
    pub mass: f64,
    pub g: f64,
    pub mu_peak: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct Metrics {
    pub stop_distance: f64,
    pub stop_time: f64,
    pub antiskid_efficiency: f64,
    pub p_brake_max: f64,
    pub locked_fraction: f64,
}

/// The figures, or the failure of a run that did not stop within `t_max`.
pub fn metrics(
    samples: &[[f64; COLUMNS]],
    v_stop: f64,
    t_max: f64,
    e: &Efficiency,
    gains: &Gains,
) -> Result<Metrics, String> {
    let (t, v, x) = (column("time"), column("v"), column("x"));
    let Some(j) = samples.iter().position(|s| s[v] <= v_stop) else {
        let last = samples.last().ok_or("NotStopped: no samples")?;
        return Err(format!(
            "NotStopped: not stopped within t_max = {t_max:.1} s: {:.2} m/s after {:.1} m",
            last[v], last[x]
        ));
    };
    let upto = &samples[..=j];
    let p = column("p_brake");
    let slip = column("slip");
    Ok(Metrics {
        stop_distance: samples[j][x],
        stop_time: samples[j][t],
        antiskid_efficiency: efficiency(upto, e, gains),
        p_brake_max: upto.iter().map(|s| s[p]).fold(f64::NEG_INFINITY, |m, p| if p > m || p.is_nan() { p } else { m }),
        locked_fraction: upto.iter().filter(|s| s[slip] > LOCKED_SLIP).count() as f64 / upto.len() as f64,
    })
}

/// `campaign_run.antiskid_efficiency`: NaN when the window holds fewer than two samples.
fn efficiency(samples: &[[f64; COLUMNS]], e: &Efficiency, gains: &Gains) -> f64 {
    let (t, v, f) = (column("time"), column("v"), column("F_tyre"));
    let window: Vec<&[f64; COLUMNS]> =
        samples.iter().filter(|s| s[t] >= gains.t_pedal && s[v] >= gains.v_off).collect();
    if window.len() < 2 {
        return f64::NAN;
    }
    let mu: Vec<f64> = window.iter().map(|s| s[f] / (e.mass * e.g)).collect();
    let tw: Vec<f64> = window.iter().map(|s| s[t]).collect();
    let terms: Vec<f64> = (1..tw.len()).map(|k| (tw[k] - tw[k - 1]) * (mu[k] + mu[k - 1]) / 2.0).collect();
    pairwise_sum(&terms) / (tw[tw.len() - 1] - tw[0]) / e.mu_peak
}

/// numpy's sum of a contiguous float64 array (`np.add.reduce`, numpy 2.4): zero plus the
/// pairwise sum of all (`pairwise_sum_DOUBLE`: blocks of up to 128 summed in eight
/// interleaved partial sums, larger arrays halved at a multiple of eight). Checked against
/// `np.sum` of random arrays of 1 to 20000 elements, and through the campaign's rows
/// (`tests/python/test_rollout.py`).
pub fn pairwise_sum(a: &[f64]) -> f64 {
    0.0 + pairwise(a)
}

fn pairwise(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut res = 0.0;
        for x in a {
            res += x;
        }
        res
    } else if n <= 128 {
        let mut r = [0.0; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for (j, rj) in r.iter_mut().enumerate() {
                *rj += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for x in &a[i..] {
            res += x;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise(&a[..n2]) + pairwise(&a[n2..])
    }
}

#[cfg(test)]
mod tests {
    use super::pairwise_sum;

    #[test]
    fn pairwise_sum_groups_as_numpy() {
        // Below 8 elements a plain loop; 8 and more, eight partial sums: 1e16 + 1 is lost to
        // rounding in a plain loop (ulp 2) but the ones summed in pairs survive. numpy 2.4's
        // np.sum of this array is 6.0, a plain loop's 0.0.
        let a = [1e16, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1e16];
        assert_eq!(pairwise_sum(&a), 6.0);
        assert_eq!(a.iter().fold(0.0, |s, x| s + x), 0.0);
        assert_eq!(pairwise_sum(&a[..3]), 1e16);
        assert_eq!(pairwise_sum(&[]), 0.0);
    }
}
