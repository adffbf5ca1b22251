//! Reading a record CSV (a real rig's log, or [`RigRecord::write_csv`]'s file) back into a
//! [`RigRecord`], with errors that name the line and the column.
//!
//! The first non-blank line is the header; it names the columns, in any order, separated by
//! commas (surrounding blanks are ignored). The columns used are
//!
//! * `x_a_measured` or `x_a`: the measured road displacement \[m\] (our writer calls the
//!   measured one `x_a`, RIG.md §9; if both are present, `x_a_measured` is the measured one and
//!   `x_a` the command);
//! * `i_v`: the applied virtual current; `a_b`, `a_w`: the accelerations \[m/s²\];
//! * `t` \[s\], uniformly sampled, unless the sample rate is given by the caller.
//!
//! Other columns are allowed and ignored. Blank lines are skipped. The signals the file
//! cannot hold (rattle velocity, forces) are left empty and `saturated` is 0 (not known).

use std::path::Path;

use super::record::RigRecord;
use crate::error::{Error, Result};

/// Allowed deviation of one time step from the mean step, relative to the mean step. Text
/// timestamps carry round-off of about 1e-16 · t (far below this); a logger whose steps jitter
/// by more than 0.1 % is not uniformly sampled and must be resampled before the H1 estimate.
const STEP_TOLERANCE: f64 = 1e-3;

/// Parses record CSV `text` (module docs); `origin` names it in errors (the file name), `fs`
/// is the sample rate \[Hz\] (`None`: taken from the `t` column as the mean step, and snapped
/// to the nearest integer Hz if it is within round-off, 1e-9 relative, of one).
///
/// # Errors
/// [`Error::Data`] with the 1-based line number: a header without one of the needed columns
/// or with a repeated column, no `t` and no `fs`, a row with the wrong number of fields, a
/// field that is not a finite number (naming the column), fewer than 2 rows, a non-uniform or
/// non-increasing `t`; [`Error::Argument`] for an `fs` that is not finite and positive.
///
/// # Example
/// ```
/// use robctl_quartercar::rig::parse_record_csv;
/// let text = "t,x_a,i_v,a_b,a_w\n0,0,0.5,1,2\n1e-3,1e-6,0.25,1.5,2.5\n2e-3,0,0,0,0\n";
/// let rec = parse_record_csv(text, "rec.csv", None)?;
/// assert_eq!((rec.len(), rec.fs), (3, 1000.0));
/// assert_eq!(rec.x_a_measured[1], 1e-6);
/// let bad = "t,x_a,i_v,a_b,a_w\n0,0,0,0,0\n1e-3,0,0,oops,0\n";
/// let e = parse_record_csv(bad, "rec.csv", None).unwrap_err().to_string();
/// assert!(e.starts_with("rec.csv:3:") && e.contains("a_b"), "{e}");
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn parse_record_csv(text: &str, origin: &str, fs: Option<f64>) -> Result<RigRecord> {
    let err = |line: usize, why: String| Error::Data {
        path: origin.to_string(),
        line,
        why,
    };
    if let Some(f) = fs.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(Error::Argument {
            what: "sample rate".into(),
            why: format!("{f} Hz is not finite and positive"),
        });
    }
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let Some((header_line, header)) = lines.next() else {
        return Err(err(1, "empty file: no header".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(err(header_line, format!("column {n:?} appears twice")));
        }
    }
    let col = |n: &str| names.iter().position(|c| *c == n);
    let need = |n: &str| {
        col(n).ok_or_else(|| {
            err(
                header_line,
                format!("no column {n:?} in the header ({header})"),
            )
        })
    };
    let measured = match (col("x_a_measured"), col("x_a")) {
        (Some(m), _) | (None, Some(m)) => m,
        (None, None) => {
            return Err(err(
                header_line,
                format!("no column \"x_a_measured\" or \"x_a\" in the header ({header})"),
            ));
        }
    };
    let command = col("x_a").unwrap_or(measured);
    let (i_v, a_b, a_w) = (need("i_v")?, need("a_b")?, need("a_w")?);
    let t_col = col("t");
    if t_col.is_none() && fs.is_none() {
        return Err(err(
            header_line,
            "no column \"t\" and no sample rate given".into(),
        ));
    }

    let mut rec = RigRecord::default();
    let mut t_read = Vec::new();
    let mut line_of = Vec::new();
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(err(
                line,
                format!(
                    "{} fields, the header has {} columns",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        let num = |c: usize| -> Result<f64> {
            match fields[c].parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(err(
                    line,
                    format!(
                        "column {}: {:?} is not a finite number",
                        names[c], fields[c]
                    ),
                )),
            }
        };
        if let Some(c) = t_col {
            t_read.push(num(c)?);
        }
        rec.x_a.push(num(command)?);
        rec.x_a_measured.push(num(measured)?);
        rec.i_v.push(num(i_v)?);
        rec.a_b.push(num(a_b)?);
        rec.a_w.push(num(a_w)?);
        line_of.push(line);
    }
    let n = rec.x_a.len();
    if n < 2 {
        return Err(err(
            line_of.last().copied().unwrap_or(header_line),
            format!("{n} data rows, at least 2 are needed"),
        ));
    }
    rec.fs = match fs {
        Some(f) => f,
        None => {
            let dt = (t_read[n - 1] - t_read[0]) / (n - 1) as f64;
            if dt.is_nan() || dt <= 0.0 {
                return Err(err(
                    line_of[n - 1],
                    "column t: time does not increase".into(),
                ));
            }
            let f = 1.0 / dt;
            if (f - f.round()).abs() <= 1e-9 * f {
                f.round()
            } else {
                f
            }
        }
    };
    if t_col.is_some() {
        let dt = 1.0 / rec.fs;
        for k in 1..n {
            let step = t_read[k] - t_read[k - 1];
            if (step - dt).abs() > STEP_TOLERANCE * dt {
                return Err(err(
                    line_of[k],
                    format!(
                        "column t: step {step:e} s, expected {dt:e} s (uniform sampling at {} Hz)",
                        rec.fs
                    ),
                ));
            }
        }
        rec.t = t_read;
    } else {
        rec.t = (0..n).map(|k| k as f64 / rec.fs).collect();
    }
    Ok(rec)
}

/// Reads the record CSV file at `path` with [`parse_record_csv`].
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; the errors of [`parse_record_csv`], naming the
/// file.
///
/// # Example
/// ```
/// use robctl_quartercar::rig::{read_record_csv, Mode, Noise, Rig, RigConfig};
/// let rec = Rig::new(RigConfig::default())?.simulate(&[0.0, 1e-3, 0.0], Mode::Passive,
///                                                    Noise::Off)?;
/// let path = std::env::temp_dir().join(format!("csv_in_doc_{}.csv", std::process::id()));
/// rec.write_csv(&path)?;
/// let back = read_record_csv(&path, None)?;
/// std::fs::remove_file(&path).unwrap();
/// assert_eq!((back.fs, &back.a_b), (rec.fs, &rec.a_b));
/// assert!(read_record_csv("/no/such/file.csv", None).is_err());
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn read_record_csv(path: impl AsRef<Path>, fs: Option<f64>) -> Result<RigRecord> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|source| Error::Io {
        path: p.display().to_string(),
        source,
    })?;
    parse_record_csv(&text, &p.display().to_string(), fs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::{Mode, Noise, Rig, RigConfig};

    fn line_of(e: Error) -> (usize, String) {
        match e {
            Error::Data { line, why, .. } => (line, why),
            other => panic!("expected a data error, got {other}"),
        }
    }

    #[test]
    fn writer_output_reads_back_bit_exactly() {
        let rig = Rig::new(RigConfig::default()).unwrap();
        let x: Vec<f64> = (0..50).map(|k| 1e-3 * (k as f64 * 0.3).sin()).collect();
        let rec = rig.simulate(&x, Mode::Passive, Noise::Seeded(7)).unwrap();
        let back = parse_record_csv(&rec.to_csv_string(), "w.csv", None).unwrap();
        assert_eq!(back.fs, rec.fs);
        assert_eq!(back.t, rec.t);
        assert_eq!(back.x_a_measured, rec.x_a_measured);
        assert_eq!(back.x_a, rec.x_a_measured); // only one road column in the file
        assert_eq!(
            (&back.i_v, &back.a_b, &back.a_w),
            (&rec.i_v, &rec.a_b, &rec.a_w)
        );
    }

    #[test]
    fn malformed_row_names_line_and_column() {
        // Line 4 (after a blank line 3) has a non-number in i_v; columns reordered, extra one.
        let text = "a_w, i_v, t, x_a_measured, a_b, note\n1,2,0,0,0,x\n\n1,abc,1e-3,0,0,y\n";
        let (line, why) = line_of(parse_record_csv(text, "m.csv", None).unwrap_err());
        assert_eq!(line, 4);
        assert!(why.contains("i_v") && why.contains("abc"), "{why}");
        let short = "t,x_a,i_v,a_b,a_w\n0,0,0,0,0\n1e-3,0,0,0\n";
        let (line, why) = line_of(parse_record_csv(short, "m.csv", None).unwrap_err());
        assert_eq!(line, 3);
        assert!(why.contains("4 fields"), "{why}");
        let inf = "t,x_a,i_v,a_b,a_w\n0,0,0,inf,0\n";
        let (line, why) = line_of(parse_record_csv(inf, "m.csv", None).unwrap_err());
        assert_eq!((line, why.contains("a_b")), (2, true));
    }

    #[test]
    fn missing_column_and_missing_time_are_header_errors() {
        let text = "t,x_a,i_v,a_b\n0,0,0,0\n1e-3,0,0,0\n";
        let (line, why) = line_of(parse_record_csv(text, "h.csv", None).unwrap_err());
        assert_eq!(line, 1);
        assert!(why.contains("\"a_w\""), "{why}");
        let no_t = "x_a,i_v,a_b,a_w\n0,0,0,0\n1,1,1,1\n";
        let (line, why) = line_of(parse_record_csv(no_t, "h.csv", None).unwrap_err());
        assert!(line == 1 && why.contains("sample rate"), "{why}");
        let rec = parse_record_csv(no_t, "h.csv", Some(500.0)).unwrap();
        assert_eq!((rec.fs, rec.t[1]), (500.0, 1.0 / 500.0));
        let twice = "t,a_b,i_v,a_b,a_w,x_a\n";
        let (_, why) = line_of(parse_record_csv(twice, "h.csv", None).unwrap_err());
        assert!(why.contains("twice"), "{why}");
        assert!(parse_record_csv(no_t, "h.csv", Some(-1.0)).is_err());
        assert!(parse_record_csv("", "h.csv", None).is_err());
    }

    #[test]
    fn non_uniform_time_is_rejected_at_its_line() {
        let text = "t,x_a,i_v,a_b,a_w\n0,0,0,0,0\n1e-3,0,0,0,0\n2.5e-3,0,0,0,0\n3e-3,0,0,0,0\n";
        let (line, why) = line_of(parse_record_csv(text, "u.csv", None).unwrap_err());
        assert_eq!(line, 4);
        assert!(why.contains("column t"), "{why}");
        let one = "t,x_a,i_v,a_b,a_w\n0,0,0,0,0\n";
        let (_, why) = line_of(parse_record_csv(one, "u.csv", None).unwrap_err());
        assert!(why.contains("at least 2"), "{why}");
    }
}
