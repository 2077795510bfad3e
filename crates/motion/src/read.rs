//! Readers of acceleration records: PEER `.AT2` files and plain text series (two columns
//! `time value`, or one column of values at a given step), and the units of their values.
//!
//! The AT2 reader finds NPTS and DT by keyword on the header lines, whatever their layout:
//! `NPTS=  4000, DT= .01000 SEC`, `NPTS=   4172  DT=   .0100 SEC,`, filter corners appended
//! after DT, or the older `4164    0.0100    NPTS, DT` where the values precede the keywords.
//! Lines may end in LF or CRLF; the last data line may be short or blank. The number of values
//! must equal NPTS.

use crate::error::{MotionError, ReadError};
use std::path::{Path, PathBuf};

/// Standard gravity, m/s² (the factor from g to m/s²).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Header lines searched for NPTS and DT before the data must begin.
const MAX_HEADER_LINES: usize = 10;

/// Units of the values of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Multiples of standard gravity, 9.80665 m/s² (PEER records).
    #[default]
    G,
    /// m/s².
    MetresPerSecondSquared,
    /// cm/s² (gal).
    CentimetresPerSecondSquared,
}

impl Units {
    /// The factor that turns a value in these units into m/s².
    pub fn to_si(self) -> f64 {
        match self {
            Units::G => STANDARD_GRAVITY,
            Units::MetresPerSecondSquared => 1.0,
            Units::CentimetresPerSecondSquared => 0.01,
        }
    }

    /// Parses `g`, `m/s2` (or `m/s^2`, `m/s²`) and `cm/s2` (or `cm/s^2`, `cm/s²`, `gal`).
    pub fn parse(s: &str) -> Option<Units> {
        match s.trim().to_ascii_lowercase().as_str() {
            "g" => Some(Units::G),
            "m/s2" | "m/s^2" | "m/s²" => Some(Units::MetresPerSecondSquared),
            "cm/s2" | "cm/s^2" | "cm/s²" | "gal" => Some(Units::CentimetresPerSecondSquared),
            _ => None,
        }
    }

    /// The name used in files and messages (`g`, `m/s2`, `cm/s2`).
    pub fn name(self) -> &'static str {
        match self {
            Units::G => "g",
            Units::MetresPerSecondSquared => "m/s2",
            Units::CentimetresPerSecondSquared => "cm/s2",
        }
    }
}

/// Layout of a record file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// PEER `.AT2`: header lines with NPTS and DT, then the values.
    At2,
    /// Text with two columns per line, time (s) and value.
    TwoColumn,
    /// Text with the values only (one or more per line, read in order) at step `dt` (s).
    OneColumn {
        /// Time step, s.
        dt: f64,
    },
}

impl Format {
    /// The format implied by a file name: `.AT2` (any case) is [`Format::At2`].
    pub fn from_extension(path: &Path) -> Option<Format> {
        path.extension()
            .and_then(|e| e.to_str())
            .filter(|e| e.eq_ignore_ascii_case("at2"))
            .map(|_| Format::At2)
    }
}

/// A uniformly sampled series as read from a file, in the file's units.
#[derive(Debug, Clone, PartialEq)]
pub struct RawSeries {
    /// Time step, s.
    pub dt: f64,
    /// The values, in the order of the file.
    pub values: Vec<f64>,
    /// Header lines (AT2) or comment lines (text), without line endings.
    pub header: Vec<String>,
    /// The file, as named by the caller.
    pub source: PathBuf,
}

/// An acceleration history at a uniform step, in m/s².
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerogram {
    /// Time step, s.
    pub dt: f64,
    /// Acceleration at `k · dt`, m/s².
    pub acceleration: Vec<f64>,
    /// Header or comment lines of the file it came from.
    pub header: Vec<String>,
    /// The file it came from (empty for a synthetic series).
    pub source: PathBuf,
}

impl Accelerogram {
    /// A synthetic accelerogram (m/s²) at step `dt` (s).
    pub fn new(dt: f64, acceleration: Vec<f64>) -> Self {
        Accelerogram {
            dt,
            acceleration,
            header: Vec::new(),
            source: PathBuf::new(),
        }
    }

    /// Converts a series read from a file, whose values are in `units`.
    pub fn from_raw(raw: RawSeries, units: Units) -> Self {
        let k = units.to_si();
        Accelerogram {
            dt: raw.dt,
            acceleration: raw.values.into_iter().map(|v| v * k).collect(),
            header: raw.header,
            source: raw.source,
        }
    }

    /// Reads a record file in `format` whose values are in `units`.
    pub fn read(path: &Path, format: Format, units: Units) -> Result<Self, MotionError> {
        Ok(Accelerogram::from_raw(read_series(path, format)?, units))
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.acceleration.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.acceleration.is_empty()
    }

    /// Duration `(n − 1) · dt` from the first to the last sample, s.
    pub fn duration(&self) -> f64 {
        self.acceleration.len().saturating_sub(1) as f64 * self.dt
    }
}

/// Reads a record file in `format`.
pub fn read_series(path: &Path, format: Format) -> Result<RawSeries, MotionError> {
    let bytes = std::fs::read(path).map_err(|e| ReadError {
        file: path.to_path_buf(),
        line: None,
        column: None,
        message: match e.kind() {
            std::io::ErrorKind::NotFound => "record file not found".to_string(),
            _ => format!("cannot read the record file: {e}"),
        },
    })?;
    // Headers may hold Latin-1 station names: decode leniently, the numbers are ASCII.
    let text = String::from_utf8_lossy(&bytes);
    Ok(parse_series(&text, path, format)?)
}

/// Parses the text of a record file in `format`; `source` names it in errors.
pub fn parse_series(text: &str, source: &Path, format: Format) -> Result<RawSeries, ReadError> {
    match format {
        Format::At2 => parse_at2(text, source),
        Format::TwoColumn => parse_two_column(text, source),
        Format::OneColumn { dt } => parse_one_column(text, source, dt),
    }
}

/// The lines of `text` without their LF or CRLF endings.
fn lines(text: &str) -> Vec<&str> {
    let mut v: Vec<&str> = text
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .collect();
    if v.last() == Some(&"") {
        v.pop();
    }
    v
}

/// Parses a number as written by Fortran or C: `-.1394908E-02`, `1.5D+00`, `4000`.
/// Infinite values and NaN are refused.
pub fn parse_number(token: &str) -> Option<f64> {
    let first = token.chars().next()?;
    if !(first.is_ascii_digit() || matches!(first, '+' | '-' | '.')) {
        return None;
    }
    let v: f64 = if token.contains(['d', 'D']) {
        token.replace(['d', 'D'], "E").parse().ok()?
    } else {
        token.parse().ok()?
    };
    v.is_finite().then_some(v)
}

/// Whitespace- or comma-separated tokens of `line` with their 1-based character columns.
fn tokens(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    let mut col_of = Vec::with_capacity(line.len() + 1);
    let mut col = 0usize;
    for (i, c) in line.char_indices() {
        col += 1;
        while col_of.len() <= i {
            col_of.push(col);
        }
        let sep = c.is_whitespace() || c == ',' || c == ';';
        match (sep, start) {
            (true, Some(s)) => {
                out.push((col_of[s], &line[s..i]));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((col_of[s], &line[s..]));
    }
    out
}

/// Byte offset of `word` in `upper` as a whole word (not inside a longer word).
fn find_word(upper: &str, word: &str) -> Option<usize> {
    let b = upper.as_bytes();
    let mut from = 0;
    while let Some(k) = upper[from..].find(word) {
        let s = from + k;
        let e = s + word.len();
        let before_ok = s == 0 || !b[s - 1].is_ascii_alphanumeric();
        let after_ok = e >= b.len() || !b[e].is_ascii_alphanumeric();
        if before_ok && after_ok {
            return Some(s);
        }
        from = s + 1;
    }
    None
}

/// The number written right after a keyword ending at byte `end`: optional spaces, an optional
/// `=` or `:`, optional spaces, then the number.
fn value_after(line: &str, end: usize) -> Option<f64> {
    let rest = line[end..].trim_start();
    let rest = rest
        .strip_prefix('=')
        .or_else(|| rest.strip_prefix(':'))
        .unwrap_or(rest)
        .trim_start();
    let len = rest
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E')))
        .unwrap_or(rest.len());
    parse_number(&rest[..len])
}

/// NPTS and DT read from one header line, if the line names both.
#[derive(Debug, PartialEq)]
enum HeaderLine {
    /// Neither keyword.
    None,
    /// Both values.
    Found { npts: f64, dt: f64 },
    /// The line names NPTS or DT but their values cannot be read.
    Broken(String),
}

fn header_line(line: &str) -> HeaderLine {
    let upper = line.to_ascii_uppercase();
    let (Some(np), Some(dtk)) = (find_word(&upper, "NPTS"), find_word(&upper, "DT")) else {
        return match (find_word(&upper, "NPTS"), find_word(&upper, "DT")) {
            (Some(_), None) => HeaderLine::Broken("the header line gives NPTS but no DT".into()),
            _ => HeaderLine::None,
        };
    };
    let after = (value_after(line, np + 4), value_after(line, dtk + 2));
    if let (Some(npts), Some(dt)) = after {
        return HeaderLine::Found { npts, dt };
    }
    // The older NGA form `4164    0.0100    NPTS, DT`: the values precede the keywords, in the
    // keywords' order.
    let first_kw = np.min(dtk);
    let before: Vec<f64> = tokens(&line[..first_kw])
        .into_iter()
        .filter_map(|(_, t)| parse_number(t))
        .collect();
    if before.len() >= 2 {
        let (a, b) = (before[before.len() - 2], before[before.len() - 1]);
        let (npts, dt) = if np < dtk { (a, b) } else { (b, a) };
        return HeaderLine::Found { npts, dt };
    }
    HeaderLine::Broken(match after {
        (None, _) => "cannot read the value of NPTS on the header line".into(),
        _ => "cannot read the value of DT on the header line".into(),
    })
}

/// True when every token of the line is a number (a data line).
fn is_data_line(line: &str) -> bool {
    let t = tokens(line);
    !t.is_empty() && t.iter().all(|(_, s)| parse_number(s).is_some())
}

/// Parses a PEER `.AT2` record; `source` names it in errors. The values stay in the file's
/// units (g for PEER records).
pub fn parse_at2(text: &str, source: &Path) -> Result<RawSeries, ReadError> {
    let lines = lines(text);
    if lines.iter().all(|l| l.trim().is_empty()) {
        return Err(ReadError::at(
            source,
            1,
            "the file is empty (expected a PEER .AT2 record: header lines with NPTS and DT, then the values)",
        ));
    }
    let mut found = None;
    for (i, line) in lines.iter().enumerate().take(MAX_HEADER_LINES) {
        match header_line(line) {
            HeaderLine::Found { npts, dt } => {
                found = Some((i, npts, dt));
                break;
            }
            HeaderLine::Broken(m) => return Err(ReadError::at(source, i + 1, m)),
            HeaderLine::None => {
                if is_data_line(line) {
                    return Err(ReadError::at(
                        source,
                        i + 1,
                        "missing header: the values begin before a line with NPTS and DT \
                         (a PEER .AT2 record gives `NPTS= 4000, DT= .0100 SEC` on line 4)",
                    ));
                }
            }
        }
    }
    let Some((hline, npts, dt)) = found else {
        return Err(ReadError::at(
            source,
            lines.len().min(MAX_HEADER_LINES),
            format!(
                "missing header: no line with NPTS and DT in the first {} lines \
                 (a PEER .AT2 record gives `NPTS= 4000, DT= .0100 SEC` on line 4)",
                lines.len().min(MAX_HEADER_LINES)
            ),
        ));
    };
    let hl = hline + 1;
    if !(npts >= 1.0 && npts.fract() == 0.0 && npts < 1e9) {
        return Err(ReadError::at(
            source,
            hl,
            format!("NPTS must be a positive whole number, found {npts}"),
        ));
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(ReadError::at(
            source,
            hl,
            format!("DT must be > 0 s, found {dt}"),
        ));
    }
    let npts = npts as usize;
    // NPTS is not trusted for the allocation: a value takes at least two bytes of the text.
    let mut values = Vec::with_capacity(npts.min(text.len() / 2 + 1));
    let mut last_line = hl;
    for (i, line) in lines.iter().enumerate().skip(hline + 1) {
        for (col, tok) in tokens(line) {
            let Some(v) = parse_number(tok) else {
                return Err(ReadError::at(
                    source,
                    i + 1,
                    format!("`{tok}` is not a number (expected acceleration values after the header on line {hl})"),
                )
                .column(col));
            };
            if values.len() == npts {
                return Err(ReadError::at(
                    source,
                    i + 1,
                    format!(
                        "NPTS mismatch: the header on line {hl} gives NPTS = {npts}, but this line holds value {}",
                        npts + 1
                    ),
                )
                .column(col));
            }
            values.push(v);
            last_line = i + 1;
        }
    }
    if values.len() != npts {
        return Err(ReadError::at(
            source,
            last_line,
            format!(
                "NPTS mismatch: the header on line {hl} gives NPTS = {npts}, but the file holds {} values (the last on line {last_line})",
                values.len()
            ),
        ));
    }
    Ok(RawSeries {
        dt,
        values,
        header: lines[..=hline].iter().map(|s| s.to_string()).collect(),
        source: source.to_path_buf(),
    })
}

/// The content of a text line without its `#` comment, and the comment.
fn split_comment(line: &str) -> (&str, Option<&str>) {
    match line.find('#') {
        Some(k) => (&line[..k], Some(line[k + 1..].trim())),
        None => (line, None),
    }
}

/// Parses a two-column text series `time value` (whitespace, comma or semicolon separated;
/// `#` starts a comment; one non-numeric column-title line is allowed before the data). The
/// times must be evenly spaced (to 5 % of the step, which tolerates rounded printing); the
/// series starts at its first sample whatever its time.
pub fn parse_two_column(text: &str, source: &Path) -> Result<RawSeries, ReadError> {
    let mut header = Vec::new();
    let mut rows: Vec<(usize, f64, f64)> = Vec::new();
    let mut titled = false;
    for (i, line) in lines(text).iter().enumerate() {
        let (content, comment) = split_comment(line);
        if let Some(c) = comment {
            header.push(c.to_string());
        }
        let t = tokens(content);
        if t.is_empty() {
            continue;
        }
        let nums: Vec<Option<f64>> = t.iter().map(|(_, s)| parse_number(s)).collect();
        if rows.is_empty() && !titled && nums.iter().all(|n| n.is_none()) {
            titled = true;
            header.push(content.trim().to_string());
            continue;
        }
        if t.len() != 2 {
            return Err(ReadError::at(
                source,
                i + 1,
                format!(
                    "expected two columns (time, value), found {} value(s)",
                    t.len()
                ),
            ));
        }
        for (k, n) in nums.iter().enumerate() {
            if n.is_none() {
                return Err(ReadError::at(
                    source,
                    i + 1,
                    format!(
                        "`{}` is not a number (expected {})",
                        t[k].1,
                        if k == 0 { "a time in s" } else { "a value" }
                    ),
                )
                .column(t[k].0));
            }
        }
        rows.push((i + 1, nums[0].unwrap_or(0.0), nums[1].unwrap_or(0.0)));
    }
    if rows.is_empty() {
        return Err(ReadError::at(
            source,
            1,
            "the file holds no data (expected lines of two columns: time, value)",
        ));
    }
    if rows.len() < 2 {
        return Err(ReadError::at(
            source,
            rows[0].0,
            "a two-column series needs at least two rows to define its time step",
        ));
    }
    let (t0, tn) = (rows[0].1, rows[rows.len() - 1].1);
    let dt = (tn - t0) / (rows.len() - 1) as f64;
    if !(dt > 0.0 && dt.is_finite() && (tn - t0).is_finite()) {
        return Err(ReadError::at(
            source,
            rows[rows.len() - 1].0,
            format!("the time span from {t0} s to {tn} s is too large to give a finite time step"),
        ));
    }
    for w in rows.windows(2) {
        if w[1].1 <= w[0].1 {
            return Err(ReadError::at(
                source,
                w[1].0,
                format!(
                    "times must increase: {} s follows {} s on line {}",
                    w[1].1, w[0].1, w[0].0
                ),
            ));
        }
    }
    // A gap or a jump shows as a step far from the first one; small irregularities (rounded
    // printing) as a drift from the uniform grid of the mean step.
    let first_step = rows[1].1 - rows[0].1;
    for w in rows.windows(2) {
        let step = w[1].1 - w[0].1;
        if (step - first_step).abs() > 0.5 * first_step {
            return Err(ReadError::at(
                source,
                w[1].0,
                format!(
                    "the times are not evenly spaced: a step of {step} s here, {first_step} s at the start (resample the series first)"
                ),
            ));
        }
    }
    for (k, r) in rows.iter().enumerate() {
        let expected = t0 + k as f64 * dt;
        if (r.1 - expected).abs() > 0.05 * dt {
            return Err(ReadError::at(
                source,
                r.0,
                format!(
                    "the times are not evenly spaced: t = {} s here, {expected:.6} s expected for a uniform step of {dt:.6} s (resample the series first)",
                    r.1
                ),
            ));
        }
    }
    Ok(RawSeries {
        dt,
        values: rows.into_iter().map(|r| r.2).collect(),
        header,
        source: source.to_path_buf(),
    })
}

/// Parses a one-column text series at step `dt` (s): one or more values per line, read in
/// order; `#` starts a comment.
pub fn parse_one_column(text: &str, source: &Path, dt: f64) -> Result<RawSeries, ReadError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(ReadError {
            file: source.to_path_buf(),
            line: None,
            column: None,
            message: format!("the time step of a one-column series must be > 0 s, found {dt}"),
        });
    }
    let mut header = Vec::new();
    let mut values = Vec::new();
    for (i, line) in lines(text).iter().enumerate() {
        let (content, comment) = split_comment(line);
        if let Some(c) = comment {
            header.push(c.to_string());
        }
        for (col, tok) in tokens(content) {
            match parse_number(tok) {
                Some(v) => values.push(v),
                None => {
                    return Err(ReadError::at(
                        source,
                        i + 1,
                        format!("`{tok}` is not a number (expected the values of the series)"),
                    )
                    .column(col));
                }
            }
        }
    }
    if values.is_empty() {
        return Err(ReadError::at(
            source,
            1,
            "the file holds no data (expected the values of the series)",
        ));
    }
    Ok(RawSeries {
        dt,
        values,
        header,
        source: source.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at2(line4: &str, data: &str) -> String {
        format!(
            "PEER NGA STRONG MOTION DATABASE RECORD\nX, 1/1/2000, Y, 0\nACCELERATION TIME SERIES IN UNITS OF G\n{line4}\n{data}"
        )
    }

    #[test]
    fn all_header_forms_give_npts_and_dt() {
        let data = "  .1E-02 -.2E-02   .3E-02\n";
        for line4 in [
            "NPTS=     3, DT= .01000 SEC",
            "NPTS=      3, DT=   .0100 SEC,                ",
            "NPTS=      3  DT=   .0100 SEC,",
            "NPTS=      3  DT=   .0100 SEC",
            "NPTS=      3  DT=   .0100 SEC,   4 POLE @    33.00000 HZ,  -5 POLE @      .07000",
            "3    0.0100    NPTS, DT",
            "npts = 3; dt = 0.01 s",
        ] {
            let r = parse_at2(&at2(line4, data), Path::new("x.AT2")).unwrap();
            assert_eq!(r.values, vec![0.001, -0.002, 0.003], "{line4}");
            assert_eq!(r.dt, 0.01, "{line4}");
            assert_eq!(r.header.len(), 4);
        }
    }

    #[test]
    fn crlf_and_blank_last_lines_are_read() {
        let text = at2("NPTS= 6, DT= .005 SEC", "1 2 3 4 5\n6\n     \n").replace('\n', "\r\n");
        let r = parse_at2(&text, Path::new("x.AT2")).unwrap();
        assert_eq!(r.values.len(), 6);
        assert_eq!(r.dt, 0.005);
    }

    #[test]
    fn fortran_numbers_parse() {
        assert_eq!(parse_number("-.1394908E-02"), Some(-0.001394908));
        assert_eq!(parse_number("1.5D+00"), Some(1.5));
        assert_eq!(parse_number("nan"), None);
        assert_eq!(parse_number("inf"), None);
        assert_eq!(parse_number("abc"), None);
    }

    #[test]
    fn words_are_whole() {
        assert_eq!(find_word("WIDTH DT=1", "DT"), Some(6));
        assert_eq!(find_word("NPTSX", "NPTS"), None);
    }

    #[test]
    fn units_convert() {
        assert_eq!(Units::G.to_si(), 9.80665);
        assert_eq!(
            Units::parse("cm/s^2"),
            Some(Units::CentimetresPerSecondSquared)
        );
        assert_eq!(Units::parse("m/s2").unwrap().to_si(), 1.0);
        assert_eq!(Units::parse("ft"), None);
    }

    #[test]
    fn two_column_reads_time_and_value() {
        let t = "# a comment\ntime, acc\n0.0, 1\n0.01, 2 # trailing\n0.02 3\n";
        let r = parse_two_column(t, Path::new("a.txt")).unwrap();
        assert_eq!(r.values, vec![1.0, 2.0, 3.0]);
        assert!((r.dt - 0.01).abs() < 1e-15);
        let e = parse_two_column("0 1\n0.01 2\n0.05 3\n", Path::new("a.txt")).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        let e = parse_two_column("0 1\n0.01\n", Path::new("a.txt")).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
    }

    #[test]
    fn one_column_reads_values() {
        let r = parse_one_column("# dt 0.02\n1\n2 3\n\n4\n", Path::new("a.txt"), 0.02).unwrap();
        assert_eq!(r.values, vec![1.0, 2.0, 3.0, 4.0]);
        let e = parse_one_column("1\n2\nx\n", Path::new("a.txt"), 0.02).unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(1)));
        assert!(parse_one_column("1\n", Path::new("a.txt"), 0.0).is_err());
    }
}
