//! Keeps the measured numbers of VALIDATION.md and README.md equal to what the code gives.
//!
//! ```sh
//! cargo run --release --example validation -- check    # fail on any stale or unrecorded number
//! cargo run --release --example validation -- render   # rewrite the marked numbers in place
//! cargo run --release --example validation -- store    # copy heavy-run values into validation/ignored.json
//! cargo run --release --example validation -- status   # list the stored records and their fingerprints
//! ```
//!
//! VALIDATION.md marks a measured number as `NUMBER<!--v:KEY-->` (the comment is invisible
//! when rendered; a marker inside inline code is an example and is skipped). Tests record their values with `tests/measured/mod.rs`
//! (`measured::record(KEY, v)`), one JSON file per key under `target/validation/`. Values of
//! `#[ignore]`d heavy runs (recorded with `measured::record_ignored`) are committed in
//! `validation/ignored.json` by `store`, so that a clean clone can check them without the run.
//! A fresh value in `target/validation/` takes precedence over the committed store.
//!
//! Printed forms understood: an optional sign (`-`, `+` or `−` U+2212), digits with an
//! optional decimal point, an optional exponent `e-5`/`E+3` or `×10^-5`, and an optional
//! `%` (or ` %`) between the number and the marker (the recorded value is then the
//! percentage itself, as printed). The printed precision is half a unit of the last
//! printed digit: `3.99e-5` allows 5e-8, `0.4219` allows 5e-5, `48` allows 0.5. A bare `0`
//! means exactly zero (the tests' "bitwise" results). `render` writes the recorded value at
//! the same number of digits, in the same form and with the same minus sign.
//!
//! Stored records (`validation/ignored.json`'s key groups, the calibration and study
//! records, the frozen histories of `tests/data/`, `oracles/psc/static_fatigue.csv`) are
//! listed in `validation/records.json` with the command that regenerates each and the
//! physics fingerprint that made it ([`backfill_creep::fingerprint`]). `check` also fails
//! when a record's fingerprint is not the current one, or when a stored key or file
//! belongs to no record; `store` stamps the records whose keys it stores with the current
//! fingerprint and today's date; `status` lists every record.
use backfill_creep::fingerprint::{self, Manifest};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const MARK_OPEN: &str = "<!--v:";
const MARK_CLOSE: &str = "-->";

/// The documents whose marked numbers are checked: VALIDATION.md, and README.md, whose
/// measured numbers are marked the same way.
const DOCS: [&str; 2] = ["VALIDATION.md", "README.md"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn measured_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
        .join("validation")
}

fn store_path() -> PathBuf {
    root().join("validation").join("ignored.json")
}

fn records_path() -> PathBuf {
    root().join("validation").join("records.json")
}

/// Folders whose files are stored records (each file must be some record's), and the
/// file ending taken there.
const RECORD_FOLDERS: [(&str, &str); 3] = [
    ("validation", ""),
    ("tests/data", ".csv"),
    ("oracles/psc", ".csv"),
];

/// Files of the record folders, as paths from the root with `/` (the store and the
/// manifest themselves excepted; `tests/data` and `oracles/psc` not recursed into).
fn record_files() -> Result<Vec<String>, String> {
    fn walk(dir: &Path, rel: &str, ending: &str, out: &mut Vec<String>) -> Result<(), String> {
        let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for e in entries {
            let e = e.map_err(|e| format!("{}: {e}", dir.display()))?;
            let name = e.file_name().to_string_lossy().into_owned();
            let path = format!("{rel}/{name}");
            let ft = e.file_type().map_err(|e| format!("{path}: {e}"))?;
            if ft.is_dir() {
                if rel.starts_with("validation") {
                    walk(&e.path(), &path, ending, out)?;
                }
            } else if name.ends_with(ending) {
                out.push(path);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    for (folder, ending) in RECORD_FOLDERS {
        walk(&root().join(folder), folder, ending, &mut out)?;
    }
    out.retain(|p| p != "validation/ignored.json" && p != "validation/records.json");
    out.sort();
    Ok(out)
}

fn read_manifest() -> Result<Manifest, String> {
    let path = records_path();
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Manifest::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The records' problems: stale fingerprints, then coverage.
fn check_stored_records(fp: &fingerprint::Fingerprints) -> Result<Vec<String>, String> {
    let manifest = read_manifest()?;
    let stored: Vec<String> = read_store(&store_path())?.into_keys().collect();
    let mut problems = fingerprint::check_records(&manifest, fp);
    problems.extend(fingerprint::check_coverage(
        &manifest,
        &stored,
        &record_files()?,
    ));
    Ok(problems)
}

/// A recorded value: `None` when the test recorded a non-finite number.
#[derive(Clone, Copy, Debug)]
struct Recorded {
    value: Option<f64>,
    from_store: bool,
}

/// Values recorded by the last test runs, keyed by name, with the `ignored` flag.
fn read_measured(dir: &Path) -> Result<BTreeMap<String, (Option<f64>, bool)>, String> {
    let mut out = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(out);
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
        let key = v["key"]
            .as_str()
            .ok_or_else(|| format!("{}: no \"key\"", p.display()))?
            .to_string();
        let value = v["value"].as_f64();
        let ignored = v["ignored"].as_bool().unwrap_or(false);
        out.insert(key, (value, ignored));
    }
    Ok(out)
}

fn read_store(path: &Path) -> Result<BTreeMap<String, Option<f64>>, String> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(BTreeMap::new());
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let obj = v
        .as_object()
        .ok_or_else(|| format!("{}: not a JSON object", path.display()))?;
    Ok(obj.iter().map(|(k, v)| (k.clone(), v.as_f64())).collect())
}

fn all_values() -> Result<BTreeMap<String, Recorded>, String> {
    let mut out: BTreeMap<String, Recorded> = read_store(&store_path())?
        .into_iter()
        .map(|(k, value)| {
            (
                k,
                Recorded {
                    value,
                    from_store: true,
                },
            )
        })
        .collect();
    for (k, (value, _)) in read_measured(&measured_dir())? {
        out.insert(
            k,
            Recorded {
                value,
                from_store: false,
            },
        );
    }
    Ok(out)
}

/// A printed number: its value, the allowed difference, and how to print another value alike.
#[derive(Clone, Debug, PartialEq)]
struct Printed {
    value: f64,
    /// Digits after the decimal point of the mantissa.
    decimals: usize,
    /// `None`: plain; `Some(false)`: `e` exponent; `Some(true)`: `×10^` exponent.
    exponent: Option<bool>,
    unicode_minus: bool,
    exp_unicode_minus: bool,
    explicit_plus: bool,
    /// A bare `0`: exactly zero is required.
    exact_zero: bool,
}

impl Printed {
    fn half_unit(&self) -> f64 {
        if self.exact_zero {
            return 0.0;
        }
        let scale = match self.exponent {
            None => 1.0,
            Some(_) => {
                if self.value == 0.0 {
                    1.0
                } else {
                    // the exponent as printed: the value's, since the mantissa is in [1, 10)
                    10f64.powi(self.value.abs().log10().floor() as i32)
                }
            }
        };
        0.5 * scale * 10f64.powi(-(self.decimals as i32))
    }

    /// Whether `v` prints as this number at its precision.
    fn agrees(&self, v: f64) -> bool {
        if self.exact_zero {
            return v == 0.0;
        }
        let tol = self.half_unit();
        (v - self.value).abs() <= tol * (1.0 + 1e-9) + 1e-12 * self.value.abs()
    }

    fn format(&self, v: f64) -> String {
        let minus = if self.unicode_minus { "−" } else { "-" };
        let sign = if v < 0.0 {
            minus
        } else if self.explicit_plus {
            "+"
        } else {
            ""
        };
        let a = v.abs();
        match self.exponent {
            None => {
                if self.exact_zero {
                    // a bare integer: keep it bare
                    format!("{sign}{a:.0}")
                } else {
                    format!("{sign}{a:.*}", self.decimals)
                }
            }
            Some(times_ten) => {
                let s = format!("{a:.*e}", self.decimals);
                let (m, e) = s.split_once('e').expect("LowerExp has an e");
                let e = e.replace('-', if self.exp_unicode_minus { "−" } else { "-" });
                if times_ten {
                    format!("{sign}{m}×10^{e}")
                } else {
                    format!("{sign}{m}e{e}")
                }
            }
        }
    }
}

/// Parse a whole string as a printed number (no surrounding text).
fn parse_number(s: &str) -> Option<Printed> {
    let mut rest = s;
    let mut unicode_minus = false;
    let mut exp_unicode_minus = false;
    let mut explicit_plus = false;
    let mut negative = false;
    if let Some(r) = rest.strip_prefix('−') {
        rest = r;
        unicode_minus = true;
        negative = true;
    } else if let Some(r) = rest.strip_prefix('-') {
        rest = r;
        negative = true;
    } else if let Some(r) = rest.strip_prefix('+') {
        rest = r;
        explicit_plus = true;
    }
    let int_len = rest.chars().take_while(|c| c.is_ascii_digit()).count();
    if int_len == 0 {
        return None;
    }
    let int_part = &rest[..int_len];
    rest = &rest[int_len..];
    let mut frac_part = "";
    if let Some(r) = rest.strip_prefix('.') {
        let n = r.chars().take_while(|c| c.is_ascii_digit()).count();
        if n == 0 {
            return None;
        }
        frac_part = &r[..n];
        rest = &r[n..];
    }
    let mut exponent = None;
    let mut exp_value = 0i32;
    let exp_text = if let Some(r) = rest.strip_prefix('e').or_else(|| rest.strip_prefix('E')) {
        exponent = Some(false);
        Some(r)
    } else if let Some(r) = rest.strip_prefix("×10^") {
        exponent = Some(true);
        Some(r)
    } else {
        None
    };
    if let Some(mut r) = exp_text {
        let mut eneg = false;
        if let Some(x) = r.strip_prefix('−') {
            r = x;
            eneg = true;
            exp_unicode_minus = true;
        } else if let Some(x) = r.strip_prefix('-') {
            r = x;
            eneg = true;
        } else if let Some(x) = r.strip_prefix('+') {
            r = x;
        }
        if r.is_empty() || !r.chars().all(|c| c.is_ascii_digit()) {
            return None;
        }
        exp_value = r.parse::<i32>().ok()?;
        if eneg {
            exp_value = -exp_value;
        }
        rest = "";
    }
    if !rest.is_empty() {
        return None;
    }
    let mantissa: f64 = format!(
        "{int_part}.{}",
        if frac_part.is_empty() { "0" } else { frac_part }
    )
    .parse()
    .ok()?;
    let mut value = mantissa * 10f64.powi(exp_value);
    if exponent.is_some() {
        // exact decimal conversion of the whole literal
        value = format!(
            "{int_part}.{}e{exp_value}",
            if frac_part.is_empty() { "0" } else { frac_part }
        )
        .parse()
        .ok()?;
    }
    if negative {
        value = -value;
    }
    let exact_zero = exponent.is_none() && frac_part.is_empty() && value == 0.0;
    Some(Printed {
        value,
        decimals: frac_part.len(),
        exponent,
        unicode_minus,
        exp_unicode_minus,
        explicit_plus,
        exact_zero,
    })
}

fn number_char(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-' | '−' | '×' | '^')
}

/// The printed number that ends at byte `end` of `line` (just before a marker, after an
/// optional `%`): its byte range and parse.
fn number_before(line: &str, end: usize) -> Option<(usize, usize, Printed)> {
    let mut stop = end;
    let head = &line[..end];
    if let Some(h) = head.strip_suffix(" %") {
        stop = h.len();
    } else if let Some(h) = head.strip_suffix('%') {
        stop = h.len();
    }
    let head = &line[..stop];
    let mut start = stop;
    for (i, c) in head.char_indices().rev() {
        if number_char(c) {
            start = i;
        } else {
            break;
        }
    }
    // the leftmost start that parses the whole token and does not cut into a number
    let token = &line[start..stop];
    for (off, c) in token.char_indices() {
        let prev = token[..off].chars().next_back();
        if let Some(p) = prev {
            if p.is_ascii_digit() || p == '.' {
                continue;
            }
            if matches!(c, '+' | '-' | '−') && matches!(p, 'e' | 'E' | '^') {
                continue;
            }
        }
        // `A<!--v:a-->-B<!--v:b-->`: a range, not a negative B
        if matches!(c, '-' | '−') && line[..start + off].ends_with(MARK_CLOSE) {
            continue;
        }
        if let Some(parsed) = parse_number(&token[off..]) {
            return Some((start + off, stop, parsed));
        }
    }
    None
}

/// One marked number in VALIDATION.md.
#[derive(Debug)]
struct Mark {
    line: usize,
    row: String,
    key: String,
    /// Byte range of the number in the line.
    span: (usize, usize),
    printed: Option<Printed>,
}

/// The first cell of a table row (its `#`), or the start of the line.
fn row_label(line: &str) -> String {
    let t = line.trim();
    if let Some(r) = t.strip_prefix('|') {
        let cell = r.split('|').next().unwrap_or("").trim();
        let mut s: String = cell.chars().take(60).collect();
        if cell.chars().count() > 60 {
            s.push('…');
        }
        return s;
    }
    t.chars().take(40).collect()
}

fn marks(text: &str) -> Result<Vec<Mark>, String> {
    marks_in("VALIDATION.md", text)
}

/// The marked numbers of document `doc` (its name, for the messages) with text `text`.
fn marks_in(doc: &str, text: &str) -> Result<Vec<Mark>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(p) = line[from..].find(MARK_OPEN) {
            let open = from + p;
            let after = open + MARK_OPEN.len();
            let close = line[after..]
                .find(MARK_CLOSE)
                .ok_or_else(|| format!("{doc}:{}: unterminated marker", i + 1))?
                + after;
            let key = line[after..close].to_string();
            // a marker shown in inline code (`NUMBER<!--v:KEY-->`) is an example
            if line[..open].matches('`').count() % 2 == 1 {
                from = close + MARK_CLOSE.len();
                continue;
            }
            let (span, printed) = match number_before(line, open) {
                Some((s, e, p)) => ((s, e), Some(p)),
                None => ((open, open), None),
            };
            out.push(Mark {
                line: i + 1,
                row: row_label(line),
                key,
                span,
                printed,
            });
            from = close + MARK_CLOSE.len();
        }
    }
    Ok(out)
}

#[cfg(test)]
fn check(text: &str, values: &BTreeMap<String, Recorded>) -> Result<Vec<String>, String> {
    check_in("VALIDATION.md", text, values)
}

/// [`check`] of document `doc`.
fn check_in(
    doc: &str,
    text: &str,
    values: &BTreeMap<String, Recorded>,
) -> Result<Vec<String>, String> {
    let mut problems = Vec::new();
    for m in marks_in(doc, text)? {
        let at = format!("{doc}:{} row {:?} key {}", m.line, m.row, m.key);
        let Some(p) = &m.printed else {
            problems.push(format!("{at}: no number before the marker"));
            continue;
        };
        match values.get(&m.key) {
            None => problems.push(format!(
                "{at}: printed {}, no recorded value (run the test that records it; heavy runs: see VALIDATION.md, How the numbers are checked)",
                p.format(p.value)
            )),
            Some(Recorded { value: None, .. }) => {
                problems.push(format!("{at}: recorded value is not finite"))
            }
            Some(Recorded {
                value: Some(v),
                from_store,
            }) => {
                if !p.agrees(*v) {
                    problems.push(format!(
                        "{at}: printed {} but {} {v:e} (prints as {}; allowed difference {:e})",
                        &text.lines().nth(m.line - 1).unwrap_or("")[m.span.0..m.span.1],
                        if *from_store {
                            "validation/ignored.json has"
                        } else {
                            "the tests recorded"
                        },
                        p.format(*v),
                        p.half_unit()
                    ));
                }
            }
        }
    }
    Ok(problems)
}

fn render(text: &str, values: &BTreeMap<String, Recorded>) -> Result<(String, usize), String> {
    let all = marks(text)?;
    let mut changed = 0;
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let mut line = line.to_string();
        // right to left so earlier spans stay valid
        for m in all.iter().rev().filter(|m| m.line == i + 1) {
            let (Some(p), Some(Recorded { value: Some(v), .. })) = (&m.printed, values.get(&m.key))
            else {
                continue;
            };
            let new = p.format(*v);
            if line[m.span.0..m.span.1] != new {
                line.replace_range(m.span.0..m.span.1, &new);
                changed += 1;
            }
        }
        out.push_str(&line);
    }
    Ok((out, changed))
}

/// Copy the heavy runs' values into the store, and stamp the records that own them with
/// the current fingerprint and today's date. Returns the number of values and the ids of
/// the records stamped.
fn store() -> Result<(usize, Vec<String>), String> {
    let mut st = read_store(&store_path())?;
    let mut keys = Vec::new();
    for (k, (v, ignored)) in read_measured(&measured_dir())? {
        if ignored {
            st.insert(k.clone(), v);
            keys.push(k);
        }
    }
    let n = keys.len();
    let obj: serde_json::Map<String, serde_json::Value> = st
        .into_iter()
        .map(|(k, v)| {
            (
                k,
                v.and_then(serde_json::Number::from_f64)
                    .map(serde_json::Value::Number)
                    .unwrap_or(serde_json::Value::Null),
            )
        })
        .collect();
    let path = store_path();
    std::fs::create_dir_all(path.parent().expect("store has a folder"))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let text =
        serde_json::to_string_pretty(&serde_json::Value::Object(obj)).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    if keys.is_empty() {
        return Ok((0, Vec::new()));
    }
    let mut manifest = read_manifest()?;
    let ids = manifest.stamp_keys(&keys, &fingerprint::current_both(), &fingerprint::today());
    let path = records_path();
    std::fs::write(&path, manifest.to_json()).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((n, ids))
}

fn run() -> Result<bool, String> {
    let cmd = std::env::args().nth(1).unwrap_or_default();
    match cmd.as_str() {
        "check" => {
            let values = all_values()?;
            let mut numbers_ok = true;
            for name in DOCS {
                let path = root().join(name);
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                let problems = check_in(name, &text, &values)?;
                let n = marks_in(name, &text)?.len();
                if problems.is_empty() {
                    println!("{name}: all {n} marked numbers agree with the recorded values");
                } else {
                    for p in &problems {
                        eprintln!("{p}");
                    }
                    eprintln!(
                        "{name}: {} of {n} marked numbers are stale or unrecorded (fix the row, or `-- render` after a full `cargo test`)",
                        problems.len()
                    );
                    numbers_ok = false;
                }
            }
            let fp = fingerprint::current_both();
            let stale = check_stored_records(&fp)?;
            let records_ok = if stale.is_empty() {
                println!(
                    "validation/records.json: every stored record was made by the current physics ({}), its fitted numbers by the current fit ({}) and its implicit equilibria by the current implicit solve ({})",
                    fp.physics, fp.fit, fp.implicit
                );
                true
            } else {
                for p in &stale {
                    eprintln!("{p}");
                }
                eprintln!(
                    "validation/records.json: {} problem(s) with the stored records (regenerate each stale record with its command; `-- store` stamps heavy-run values, a record of files gets a new stamp in the manifest when its files are committed)",
                    stale.len()
                );
                false
            };
            Ok(numbers_ok && records_ok)
        }
        "status" => {
            let manifest = read_manifest()?;
            let fp = fingerprint::current_both();
            for line in fingerprint::status_lines(&manifest, &fp, &fingerprint::today()) {
                println!("{line}");
            }
            let problems = check_stored_records(&fp)?;
            for p in &problems {
                eprintln!("{p}");
            }
            Ok(problems.is_empty())
        }
        "render" => {
            let values = all_values()?;
            let mut ok = true;
            for name in DOCS {
                let path = root().join(name);
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                let (new, changed) = render(&text, &values)?;
                std::fs::write(&path, &new).map_err(|e| format!("{}: {e}", path.display()))?;
                println!("{name}: {changed} numbers rewritten");
                let problems = check_in(name, &new, &values)?;
                for p in &problems {
                    eprintln!("{p}");
                }
                ok &= problems.is_empty();
            }
            Ok(ok)
        }
        "store" => {
            let (n, ids) = store()?;
            println!(
                "{}: {n} values from heavy runs stored",
                store_path().display()
            );
            if !ids.is_empty() {
                println!(
                    "{}: stamped {} with the current fingerprint",
                    records_path().display(),
                    ids.join(", ")
                );
            }
            Ok(true)
        }
        _ => Err("usage: validation (check | render | store | status)".into()),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("validation: {e}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vals(pairs: &[(&str, f64)]) -> BTreeMap<String, Recorded> {
        pairs
            .iter()
            .map(|(k, v)| {
                (
                    k.to_string(),
                    Recorded {
                        value: Some(*v),
                        from_store: false,
                    },
                )
            })
            .collect()
    }

    #[test]
    fn printed_forms_parse_with_their_precision() {
        let p = parse_number("−3.99e-5").unwrap();
        assert_eq!(p.value, -3.99e-5);
        assert!((p.half_unit() - 5e-8).abs() < 1e-20);
        assert!(p.unicode_minus);
        let p = parse_number("0.4219").unwrap();
        assert!((p.half_unit() - 5e-5).abs() < 1e-18);
        let p = parse_number("48").unwrap();
        assert_eq!(p.half_unit(), 0.5);
        let p = parse_number("1.2×10^−3").unwrap();
        assert_eq!(p.value, 1.2e-3);
        assert!((p.half_unit() - 5e-5).abs() < 1e-18);
        assert!(parse_number("0").unwrap().exact_zero);
        assert!(parse_number("1.").is_none());
        assert!(parse_number("e5").is_none());
    }

    #[test]
    fn the_number_is_found_before_its_marker() {
        let line = "| 5b | x | 8.50e-5 → 1.89e-5<!--v:a--> (×4.5<!--v:b-->) | 5.04-9.90<!--v:c--> | 48 %<!--v:d--> |";
        let ms = marks(line).unwrap();
        let got: Vec<f64> = ms
            .iter()
            .map(|m| m.printed.as_ref().unwrap().value)
            .collect();
        assert_eq!(got, vec![1.89e-5, 4.5, 9.90, 48.0]);
        assert_eq!(ms[0].row, "5b");
        assert!(
            marks("a `1<!--v:x-->` b").unwrap().is_empty(),
            "inline code is not a mark"
        );
    }

    #[test]
    fn check_flags_stale_and_missing_numbers() {
        let doc = "| 1 | 3.99e-5<!--v:a--> | 0<!--v:z--> | 2.5<!--v:m--> |\n";
        assert!(
            check(doc, &vals(&[("a", 3.994e-5), ("z", 0.0), ("m", 2.46)]))
                .unwrap()
                .is_empty()
        );
        let bad = check(doc, &vals(&[("a", 3.996e-5), ("z", 1e-300)])).unwrap();
        assert_eq!(bad.len(), 3, "{bad:?}");
    }

    #[test]
    fn render_keeps_the_printed_form() {
        let doc =
            "a −3.99e-5<!--v:a--> b 9.96e-5<!--v:b--> c 0.58 %<!--v:c--> d 1.2×10^−3<!--v:d-->\n";
        let (out, n) = render(
            doc,
            &vals(&[
                ("a", -4.0123e-5),
                ("b", 9.996e-5),
                ("c", 0.6049),
                ("d", 2.345e-4),
            ]),
        )
        .unwrap();
        assert_eq!(n, 4);
        assert_eq!(
            out,
            "a −4.01e-5<!--v:a--> b 1.00e-4<!--v:b--> c 0.60 %<!--v:c--> d 2.3×10^−4<!--v:d-->\n"
        );
        assert!(
            check(
                &out,
                &vals(&[
                    ("a", -4.0123e-5),
                    ("b", 9.996e-5),
                    ("c", 0.6049),
                    ("d", 2.345e-4)
                ])
            )
            .unwrap()
            .is_empty()
        );
    }
}
