//! How the study's tables print a number (the report, the power and sweep sections).

/// A number with 4 significant digits (`–` for NaN).
pub fn g(x: f64) -> String {
    if x.is_nan() {
        return "–".into();
    }
    if x == 0.0 || x.is_infinite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let d = (3 - libm::floor(libm::log10(a)) as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.3e}")
    }
}
