//! The largest step that passes a test, by bisection in log h.

use super::integrators::ExplicitRun;

/// Largest h (to a ratio of `1 + tol`) for which `test(h)` passes, by bisection in log(h),
/// bracketed from `h0` by factors of `grow`. Returns the passing run at that h, the
/// smallest failing h tried and the number of runs.
pub fn largest_passing(
    h0: f64,
    grow: f64,
    tol: f64,
    mut test: impl FnMut(f64) -> ExplicitRun,
) -> (ExplicitRun, f64, usize) {
    let mut runs = 0;
    let mut try_h = |h: f64, runs: &mut usize| {
        *runs += 1;
        test(h)
    };
    let first = try_h(h0, &mut runs);
    let (mut lo, mut hi) = if first.ok {
        let mut lo = first;
        loop {
            let h = lo.h * grow;
            let r = try_h(h, &mut runs);
            if !r.ok {
                break (lo, r.h);
            }
            lo = r;
        }
    } else {
        let mut hi = first.h;
        loop {
            let h = hi / grow;
            let r = try_h(h, &mut runs);
            if r.ok {
                break (r, hi);
            }
            hi = r.h;
            assert!(hi > 1e-12, "no passing step found");
        }
    };
    while hi / lo.h > 1.0 + tol {
        let h = (lo.h * hi).sqrt();
        let r = try_h(h, &mut runs);
        if r.h >= hi || r.h <= lo.h {
            break; // the fitted step cannot be refined further
        }
        if r.ok {
            lo = r;
        } else {
            hi = r.h;
        }
    }
    (lo, hi, runs)
}
