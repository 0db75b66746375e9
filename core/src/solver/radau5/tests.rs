//! Radau5's coefficients against the Radau IIA tableau.

use super::*;

/// The Radau IIA Butcher matrix.
fn butcher() -> [[f64; 3]; 3] {
    let s6 = 6f64.sqrt();
    [
        [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
        [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ]
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

#[test]
fn coefficients_are_consistent() {
    let s6 = 6f64.sqrt();
    assert!((C1 - (4.0 - s6) / 10.0).abs() < 1e-16);
    assert!((C2 - (4.0 + s6) / 10.0).abs() < 1e-16);
    assert!((GAMMA - (3.0 + 3f64.powf(2.0 / 3.0) - 3f64.powf(1.0 / 3.0))).abs() < 1e-14);
    assert!((E1 - (-13.0 - 7.0 * s6) / 3.0).abs() < 1e-14);
    assert!((E2 - (-13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
    let a = butcher();
    // Row sums are the nodes.
    for (row, c) in a.iter().zip([C1, C2, 1.0]) {
        assert!((row.iter().sum::<f64>() - c).abs() < 1e-15);
    }
    // TI T = I.
    let id = mul(&TI, &T);
    for i in 0..3 {
        for j in 0..3 {
            assert!((id[i][j] - f64::from(u8::from(i == j))).abs() < 1e-14);
        }
    }
    // TI A^{-1} T = blockdiag(GAMMA, [[ALPHA, BETA], [-BETA, ALPHA]]), i.e.
    // A T Lambda = T.
    let lambda = [[GAMMA, 0.0, 0.0], [0.0, ALPHA, BETA], [0.0, -BETA, ALPHA]];
    let lhs = mul(&mul(&a, &T), &lambda);
    for i in 0..3 {
        for j in 0..3 {
            assert!((lhs[i][j] - T[i][j]).abs() < 1e-14, "({i},{j})");
        }
    }
}
