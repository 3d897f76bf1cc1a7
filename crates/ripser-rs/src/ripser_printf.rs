//! Ripser's printf formatting: floating-point values printed exactly like C++ `std::ostream << x`
//! with the default flags (`%g` with 6 significant digits), which is how Ripser prints its output.
//! Only with the `cli` feature.

/// Formats `x` like C++ iostream's default floating-point output (`printf("%g")`, precision 6).
///
/// ```
/// use ripser_rs::ripser_printf::format_g6;
/// assert_eq!(format_g6(0.0875938), "0.0875938");
/// assert_eq!(format_g6(1.0), "1");
/// assert_eq!(format_g6(1234567.0), "1.23457e+06");
/// assert_eq!(format_g6(0.0001), "0.0001");
/// assert_eq!(format_g6(0.00001), "1e-05");
/// assert_eq!(format_g6(f64::INFINITY), "inf");
/// ```
pub fn format_g6(x: f64) -> String {
    format_g(x, 6)
}

/// `%g` formatting with `precision` significant digits (`precision >= 1`).
pub fn format_g(x: f64, precision: usize) -> String {
    let p = precision.max(1);
    if x.is_nan() {
        return if x.is_sign_negative() {
            "-nan".into()
        } else {
            "nan".into()
        };
    }
    if x.is_infinite() {
        return if x < 0.0 { "-inf".into() } else { "inf".into() };
    }
    if x == 0.0 {
        return if x.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    // Exponent after rounding to p significant digits (Rust's formatting is exactly rounded,
    // ties to even on the exact binary value, like glibc's printf).
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = match sci.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i32>().unwrap_or(0)),
        None => (sci.clone(), 0),
    };
    if exp < -4 || exp >= p as i32 {
        let m = strip_zeros(&mantissa);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", exp.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        strip_zeros(&format!("{:.*}", decimals, x))
    }
}

fn strip_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_printf_g() {
        // Reference strings are what glibc printf("%g") prints for these values.
        let cases: &[(f64, &str)] = &[
            (0.0, "0"),
            (1.0, "1"),
            (-1.5, "-1.5"),
            (100000.0, "100000"),
            (999999.0, "999999"),
            (999999.5, "1e+06"),
            (1000000.0, "1e+06"),
            (123456789.0, "1.23457e+08"),
            (0.0001, "0.0001"),
            (0.00012345678, "0.000123457"),
            (0.000099999, "9.9999e-05"),
            (1e-10, "1e-10"),
            (1e100, "1e+100"),
            (2.5, "2.5"),
            (0.1, "0.1"),
            (1.0 / 3.0, "0.333333"),
            (2.0 / 3.0, "0.666667"),
            (12.5, "12.5"),
            (1.23456e-5, "1.23456e-05"),
            (f64::from(0.807817f32), "0.807817"),
            (f64::from(1.27098f32), "1.27098"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for &(x, s) in cases {
            assert_eq!(format_g6(x), s, "value {x:e}");
        }
        assert_eq!(format_g(0.5, 1), "0.5");
        assert_eq!(format_g(12.0, 1), "1e+01");
        assert_eq!(format_g(123.456, 3), "123");
    }
}
