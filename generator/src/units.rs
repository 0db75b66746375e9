//! Units: unit strings as SI base-unit exponents and a factor. Part of the build script (`build.rs`).

// ---------------------------------------------------------------------------------------
// Units: a unit string is parsed into SI base-unit exponents and a factor, so that
// UnitDefinitions are computed rather than typed in, and any display unit written with a
// prefix ("mA", "MPa", "mm") or built from known symbols ("L/min") needs no declaration.
// Syntax as in Modelica: factors joined by '.', an optional '/' followed by one factor or a
// parenthesised product, each factor a symbol with an optional integer exponent ("m3", "s-2").
// ---------------------------------------------------------------------------------------

/// Exponents of kg, m, s, A, K, mol, cd, rad (the attributes of FMI's BaseUnit).
pub(crate) const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Dims {
    pub(crate) exponents: [i32; 8],
    pub(crate) factor: f64,
    pub(crate) offset: f64,
}

pub(crate) fn symbol(s: &str) -> Option<Dims> {
    let d = |e: [i32; 8], factor: f64| Some(Dims { exponents: e, factor, offset: 0.0 });
    match s {
        "1" => d([0; 8], 1.0),
        "kg" => d([1, 0, 0, 0, 0, 0, 0, 0], 1.0),
        "g" => d([1, 0, 0, 0, 0, 0, 0, 0], 1e-3),
        "m" => d([0, 1, 0, 0, 0, 0, 0, 0], 1.0),
        "s" => d([0, 0, 1, 0, 0, 0, 0, 0], 1.0),
        "min" => d([0, 0, 1, 0, 0, 0, 0, 0], 60.0),
        "h" => d([0, 0, 1, 0, 0, 0, 0, 0], 3600.0),
        "A" => d([0, 0, 0, 1, 0, 0, 0, 0], 1.0),
        "K" => d([0, 0, 0, 0, 1, 0, 0, 0], 1.0),
        "degC" => Some(Dims { exponents: [0, 0, 0, 0, 1, 0, 0, 0], factor: 1.0, offset: 273.15 }),
        "mol" => d([0, 0, 0, 0, 0, 1, 0, 0], 1.0),
        "cd" => d([0, 0, 0, 0, 0, 0, 1, 0], 1.0),
        "rad" => d([0, 0, 0, 0, 0, 0, 0, 1], 1.0),
        "deg" => d([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::PI / 180.0),
        "rev" => d([0, 0, 0, 0, 0, 0, 0, 1], 2.0 * std::f64::consts::PI),
        "rpm" => d([0, 0, -1, 0, 0, 0, 0, 1], 2.0 * std::f64::consts::PI / 60.0),
        "Hz" => d([0, 0, -1, 0, 0, 0, 0, 0], 1.0),
        "N" => d([1, 1, -2, 0, 0, 0, 0, 0], 1.0),
        "Pa" => d([1, -1, -2, 0, 0, 0, 0, 0], 1.0),
        "bar" => d([1, -1, -2, 0, 0, 0, 0, 0], 1e5),
        "psi" => d([1, -1, -2, 0, 0, 0, 0, 0], 6894.757293168361),
        "J" => d([1, 2, -2, 0, 0, 0, 0, 0], 1.0),
        "W" => d([1, 2, -3, 0, 0, 0, 0, 0], 1.0),
        "V" => d([1, 2, -3, -1, 0, 0, 0, 0], 1.0),
        "Ohm" => d([1, 2, -3, -2, 0, 0, 0, 0], 1.0),
        "H" => d([1, 2, -2, -2, 0, 0, 0, 0], 1.0),
        "Wb" => d([1, 2, -2, -1, 0, 0, 0, 0], 1.0),
        "T" => d([1, 0, -2, -1, 0, 0, 0, 0], 1.0),
        "C" => d([0, 0, 1, 1, 0, 0, 0, 0], 1.0),
        "L" | "l" => d([0, 3, 0, 0, 0, 0, 0, 0], 1e-3),
        _ => None,
    }
}

pub(crate) fn prefix(p: &str) -> Option<f64> {
    Some(match p {
        "G" => 1e9,
        "M" => 1e6,
        "k" => 1e3,
        "c" => 1e-2,
        "m" => 1e-3,
        "u" => 1e-6,
        "n" => 1e-9,
        _ => return None,
    })
}

pub(crate) fn parse_factor(f: &str) -> Result<Dims, String> {
    let split = f.find(|c: char| c.is_ascii_digit() || c == '-').filter(|&i| i > 0).unwrap_or(f.len());
    let (sym, exp) = f.split_at(split);
    let exp: i32 = if exp.is_empty() { 1 } else { exp.parse().map_err(|_| format!("bad exponent in \"{f}\""))? };
    let base = symbol(sym)
        .or_else(|| {
            let mut chars = sym.chars();
            let p = chars.next()?;
            let rest = chars.as_str();
            let mut d = symbol(rest).filter(|d| d.offset == 0.0 && rest != "1" && rest != "kg")?;
            d.factor *= prefix(&p.to_string())?;
            Some(d)
        })
        .ok_or_else(|| format!("unknown unit symbol \"{sym}\""))?;
    if base.offset != 0.0 && (exp != 1) {
        return Err(format!("\"{sym}\" has an offset and cannot take an exponent"));
    }
    Ok(Dims { exponents: base.exponents.map(|e| e * exp), factor: base.factor.powi(exp), offset: base.offset })
}

pub(crate) fn product(s: &str) -> Result<Dims, String> {
    let mut acc = Dims { exponents: [0; 8], factor: 1.0, offset: 0.0 };
    let factors: Vec<&str> = s.split('.').collect();
    for f in &factors {
        if f.is_empty() {
            return Err("empty factor".into());
        }
        let d = parse_factor(f)?;
        if d.offset != 0.0 && factors.len() > 1 {
            return Err(format!("\"{f}\" has an offset and must stand alone"));
        }
        acc = Dims {
            exponents: std::array::from_fn(|i| acc.exponents[i] + d.exponents[i]),
            factor: acc.factor * d.factor,
            offset: d.offset,
        };
    }
    Ok(acc)
}

pub(crate) fn parse_unit(u: &str) -> Result<Dims, String> {
    if u.is_empty() || u.contains(char::is_whitespace) {
        return Err("a unit is a non-empty string without spaces".into());
    }
    let (num, den) = match u.split_once('/') {
        None => (u, None),
        Some((n, d)) => (n, Some(d)),
    };
    let mut dims = product(num)?;
    if let Some(d) = den {
        let inner = match d.strip_prefix('(').and_then(|d| d.strip_suffix(')')) {
            Some(inner) => inner,
            None if d.contains(['.', '/', '(', ')']) => {
                return Err("after '/' write one factor or a product in parentheses".into())
            }
            None => d,
        };
        let d = product(inner)?;
        if d.offset != 0.0 || dims.offset != 0.0 {
            return Err("a unit with an offset must stand alone".into());
        }
        dims = Dims {
            exponents: std::array::from_fn(|i| dims.exponents[i] - d.exponents[i]),
            factor: dims.factor / d.factor,
            offset: 0.0,
        };
    }
    Ok(dims)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponents in the order of [`BASE`] (kg, m, s, A, K, mol, cd, rad).
    fn exponents(u: &str) -> [i32; 8] {
        parse_unit(u).unwrap().exponents
    }

    #[test]
    fn derived_units_reduce_to_base_exponents() {
        assert_eq!(exponents("N.m/A"), [1, 2, -2, -1, 0, 0, 0, 0]);
        assert_eq!(exponents("m3/s"), [0, 3, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exponents("Pa"), [1, -1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exponents("kg/(m.s)"), [1, -1, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exponents("rad/s"), [0, 0, -1, 0, 0, 0, 0, 1]);
    }

    #[test]
    fn prefixes_and_offsets_are_factors_and_offsets() {
        let ma = parse_unit("mA").unwrap();
        assert_eq!((ma.exponents, ma.factor), ([0, 0, 0, 1, 0, 0, 0, 0], 1e-3));
        let mpa = parse_unit("MPa").unwrap();
        assert_eq!(mpa.factor, 1e6);
        assert_eq!(parse_unit("degC").unwrap().offset, 273.15);
        assert!(parse_unit("degC/s").is_err(), "an offset unit must stand alone");
    }

    #[test]
    fn malformed_units_are_refused() {
        for u in ["", "N m", "furlong", "m/s/s", "kg^x"] {
            assert!(parse_unit(u).is_err(), "{u:?}");
        }
    }
}
