//! SVG figures of a pipeline run, drawn with `plotters` (SVG backend, no fonts needed).
//!
//! Reference: the figures of Lauwerys, Swevers & Sas (the paper reproduced by this crate),
//! numbered as in the paper, and `../shared/quartercar/TARGETS.md`: Fig. 2 (the feasible
//! working range of the active damper, here the rig's force map of RIG.md §3), Fig. 5 (the
//! 2 × 2 H1 estimate of G with the fitted model), Fig. 6 (output-uncertainty residuals,
//! envelopes and weights), Fig. 9 (the full and the reduced controller, `a_b → i_v` and
//! `a_w → i_v`), Fig. 10 (the linear prediction road → a_b) and Fig. 11 (H1 road → a_b on the
//! nonlinear rig), and one figure the paper does not have: μ_RP over frequency for the full
//! and the reduced controller. Every frequency axis is logarithmic in Hz; every magnitude is
//! in dB (`20 log10 |·|`); μ is drawn on a linear axis with the line μ = 1.
//!
//! Each figure is rendered to a `String` and written with [`crate::report::write_atomic`], so
//! an existing figure is never half-overwritten. Points that cannot be drawn (a frequency ≤ 0,
//! a zero or non-finite magnitude) are left out of their curve, never replaced.

use std::path::Path;

use nalgebra::DMatrix;
use num_complex::Complex64;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use robctl_lti::StateSpace;
use robctl_mu::MuSweep;
use robctl_sysid::FrfEstimate;

use crate::error::{Error, Result};
use crate::pipeline::{PipelineResult, UncertaintyWeights};
use crate::report::write_atomic;
use crate::rig::{ActiveDamper, DamperLaw, RigConfig};

/// The figure files of [`write_figures`], with their captions, in the order written (the
/// paper's numbering; the μ plot, which the paper does not have, after Fig. 9).
pub const FIGURES: [(&str, &str); 7] = [
    (
        "fig2_damper.svg",
        "Fig. 2: feasible working range of the rig's active damper. Force \
         F(v, i_v) = Fnom(v) + i_v·W(v) against rattle velocity v = v_d − v_w for virtual \
         currents i_v = −1, −0.5, 0, 0.5, 1; shaded: the envelope between i_v = −1 and +1; \
         dashed: the tuned passive damper; grey strip: the rattle velocities of the \
         identification record between their 0.1 % and 99.9 % quantiles (RIG.md §3). The paper's Fig. 2 is a simulation of its \
         two-valve damper over combinations of the valve currents i_b and i_p; the rig \
         models only the virtual current. Because F is affine in i_v with W(v) > 0, every \
         force inside the envelope is reached by exactly one i_v in [−1, 1]: the paper's \
         point that one current covers the whole working range holds by construction.",
    ),
    (
        "fig5_frf.svg",
        "Fig. 5: FRFs of G, the H1 estimate of the identification record (thin) and the \
         fitted parametric model (thick), from road displacement x_a (left) and virtual \
         current i_v (right) to body acceleration a_b (top) and wheel acceleration a_w \
         (bottom). The paper draws the measurement dotted and the model solid.",
    ),
    (
        "fig6_uncertainty.svg",
        "Fig. 6: multiplicative output uncertainty of a_b (left) and a_w (right): the \
         relative residual of the fit, the relative standard deviation σ/|G| of the H1 \
         estimate, the upper envelope of max(residual, 2σ/|G|) and the fitted weight |W| \
         (its order in the legend; the paper's are 12 and 4).",
    ),
    (
        "fig9_controller.svg",
        "Fig. 9: frequency response magnitude of the controller from μ-synthesis (full \
         order, solid) and of the reduced-order controller (dashed), from body acceleration \
         a_b (left) and wheel acceleration a_w (right) to the virtual current i_v; both in \
         continuous time, before the Tustin discretization.",
    ),
    (
        "fig_mu.svg",
        "μ over frequency (no figure of the paper): upper and lower bounds of μ_RP with the \
         full and the reduced controller, and the line μ = 1; robust performance holds \
         where the upper bound is below 1.",
    ),
    (
        "fig10_linear.svg",
        "Fig. 10: simulated road → a_b FRF from the identified model and the reduced \
         continuous controller, uncontrolled (open loop, i_v = 0) and controlled (closed \
         loop).",
    ),
    (
        "fig11_validation.svg",
        "Fig. 11: H1 estimate road → a_b on the nonlinear rig for the tuned passive damper, \
         the active damper in open loop (i_v = 0) and the active damper with the discrete \
         reduced controller.",
    ),
];

/// Line colours of the curves of a panel, in order (colour-blind-safe Okabe–Ito).
const COLORS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];

/// Points of the model curves: log-spaced over the data's frequency range.
const MODEL_POINTS: usize = 400;

/// How far below the largest value a dB axis reaches at most: deep notches of a residual
/// would otherwise squash the interesting range.
const DB_SPAN_MAX: f64 = 120.0;

/// The rattle-velocity range of Fig. 2, ±1 m/s: twice the range of RIG.md §3's envelope
/// table, so the narrowing of the envelope at high |v| shows.
const FIG2_V_MAX: f64 = 1.0;

/// Points of the force curves of Fig. 2 (odd, so that `v = 0` is one of them).
const FIG2_POINTS: usize = 401;

/// One curve of a [`Panel`]: `(x, y)` points and a legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The legend entry.
    pub label: String,
    /// `(x, y)`, on a frequency axis `(f [Hz], y)`; a point with a non-finite coordinate, or
    /// with `f ≤ 0` on a frequency axis, is not drawn.
    pub points: Vec<(f64, f64)>,
    /// Line width in pixels.
    pub width: u32,
    /// Colour index into a fixed palette; `None`: the curve's position in the panel.
    pub color: Option<usize>,
    /// Dashed instead of solid.
    pub dashed: bool,
}

impl Curve {
    /// A curve of width 2 with the panel's next colour.
    ///
    /// # Example
    /// ```
    /// let c = robctl_quartercar::figures::Curve::new("model", vec![(1.0, 0.0), (10.0, -20.0)]);
    /// assert_eq!((c.label.as_str(), c.points.len(), c.width), ("model", 2, 2));
    /// ```
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Curve {
            label: label.into(),
            points,
            width: 2,
            color: None,
            dashed: false,
        }
    }
}

/// A shaded region of a [`Panel`] between two curves, drawn under the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// The legend entry.
    pub label: String,
    /// The lower edge `(x, y)`, in increasing `x`.
    pub lower: Vec<(f64, f64)>,
    /// The upper edge `(x, y)`, in increasing `x`.
    pub upper: Vec<(f64, f64)>,
    /// Colour index into the palette of [`Curve::color`] (drawn light).
    pub color: usize,
}

/// The x axis of a [`Panel`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum XAxis {
    /// Logarithmic frequency in Hz, labelled "frequency \[Hz\]".
    FrequencyHz,
    /// Linear, with this label (and its unit).
    Linear(String),
}

/// Where a [`Panel`]'s legend sits, inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Top left corner.
    UpperLeft,
    /// Top right corner.
    UpperRight,
    /// Bottom left corner.
    LowerLeft,
    /// Bottom right corner.
    LowerRight,
}

/// One chart: a title, the axes and the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The panel's caption.
    pub title: String,
    /// The y-axis label (with its unit).
    pub y_label: String,
    /// The curves, drawn in order (the last on top).
    pub curves: Vec<Curve>,
    /// Fixed y range; `None`: from the data (dB axes limited to 120 dB below the maximum).
    pub y_range: Option<(f64, f64)>,
    /// The legend's corner.
    pub legend: Legend,
    /// The x axis.
    pub x_axis: XAxis,
    /// Shaded regions, drawn under the curves.
    pub bands: Vec<Band>,
}

impl Panel {
    /// A panel over a logarithmic frequency axis, y range from the data, legend lower left,
    /// no bands.
    ///
    /// # Example
    /// ```
    /// use robctl_quartercar::figures::{Curve, Panel, XAxis};
    /// let p = Panel::new("G", "|G| [dB]", vec![Curve::new("G", vec![(1.0, 0.0)])]);
    /// assert_eq!((p.x_axis, p.y_range, p.bands.len()), (XAxis::FrequencyHz, None, 0));
    /// ```
    pub fn new(title: impl Into<String>, y_label: impl Into<String>, curves: Vec<Curve>) -> Self {
        Panel {
            title: title.into(),
            y_label: y_label.into(),
            curves,
            y_range: None,
            legend: Legend::LowerLeft,
            x_axis: XAxis::FrequencyHz,
            bands: Vec::new(),
        }
    }
}

/// `20 log10 |z|` (−∞ for 0, which [`render`] leaves out).
fn db(z: f64) -> f64 {
    20.0 * z.abs().log10()
}

/// Whether a point can be drawn on `axis`: both coordinates finite, and `x > 0` on a
/// logarithmic axis.
fn can_draw(axis: &XAxis, (x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && (x > 0.0 || *axis != XAxis::FrequencyHz)
}

/// The drawable points of `pts` on `axis`.
fn drawable<'a>(
    axis: &'a XAxis,
    pts: &'a [(f64, f64)],
) -> impl DoubleEndedIterator<Item = (f64, f64)> + 'a {
    pts.iter().copied().filter(move |&p| can_draw(axis, p))
}

/// Every drawable point of a panel: its curves' and its bands' edges.
fn panel_points(p: &Panel) -> impl Iterator<Item = (f64, f64)> + '_ {
    let curves = p
        .curves
        .iter()
        .flat_map(move |c| drawable(&p.x_axis, &c.points));
    let bands = p
        .bands
        .iter()
        .flat_map(move |b| drawable(&p.x_axis, &b.lower).chain(drawable(&p.x_axis, &b.upper)));
    curves.chain(bands)
}

/// The x and y ranges of a panel: the data's, y padded; a frequency panel without points
/// gets 1–100 Hz, a linear one 0–1, and either 0–1 in y.
fn ranges(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in panel_points(p) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let log = p.x_axis == XAxis::FrequencyHz;
    let x = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else if x0.is_finite() && log {
        (x0 / 2.0, x0 * 2.0)
    } else if x0.is_finite() {
        (x0 - 1.0, x0 + 1.0)
    } else if log {
        (1.0, 100.0)
    } else {
        (0.0, 1.0)
    };
    let y = match p.y_range {
        Some(r) => r,
        None if y0.is_finite() => {
            let y0 = if p.y_label.contains("dB") {
                y0.max(y1 - DB_SPAN_MAX)
            } else {
                y0
            };
            let pad = ((y1 - y0) * 0.05).max(1e-3 * y1.abs().max(1.0));
            (y0 - pad, y1 + pad)
        }
        None => (0.0, 1.0),
    };
    (x, y)
}

/// A frequency tick label: `0.1`, `1`, `10`, `100`, … without trailing zeros.
fn hz_label(f: &f64) -> String {
    if *f >= 1.0 {
        format!("{f:.0}")
    } else {
        let s = format!("{f:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Draws `panels` in a `rows × cols` grid under `title` into an SVG of `size` pixels, and
/// returns the SVG text. `name` names the figure in errors.
///
/// # Errors
/// [`Error::Figure`] naming the figure if plotters fails (it does not for an SVG in memory
/// with valid ranges; the error is passed on, not hidden).
///
/// # Example
/// ```
/// use robctl_quartercar::figures::{render, Curve, Panel};
/// // |1/(1 + j f)| in dB over 0.1–100 Hz.
/// let pts: Vec<(f64, f64)> = (0..50)
///     .map(|k| 0.1 * 10f64.powf(k as f64 / 49.0 * 3.0))
///     .map(|f| (f, -10.0 * (1.0 + f * f).log10()))
///     .collect();
/// let panel = Panel::new("first-order lag", "|G| [dB]", vec![Curve::new("1/(1 + jf)", pts)]);
/// let svg = render("example", "A lag", &[panel], (1, 1), (640, 400))?;
/// assert!(svg.starts_with("<svg") && svg.contains("first-order lag") && svg.contains("<polyline"));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn render(
    name: &str,
    title: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
    size: (u32, u32),
) -> Result<String> {
    let err = |e: &dyn std::fmt::Display| Error::Figure {
        figure: name.to_string(),
        why: e.to_string(),
    };
    if rows * cols < panels.len() {
        return Err(Error::Figure {
            figure: name.to_string(),
            why: format!("{} panels do not fit a {rows} × {cols} grid", panels.len()),
        });
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| err(&e))?;
        for (area, panel) in root.split_evenly((rows, cols)).iter().zip(panels) {
            draw_panel(area, panel).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// One panel into its drawing area: the axes of its kind, then [`draw_contents`].
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let ((x0, x1), (y0, y1)) = ranges(p);
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&p.title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60);
    let grid = RGBColor(235, 235, 235);
    match &p.x_axis {
        XAxis::FrequencyHz => {
            let mut chart = builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            chart
                .configure_mesh()
                .x_desc("frequency [Hz]")
                .y_desc(p.y_label.as_str())
                .x_label_formatter(&hz_label)
                .light_line_style(grid)
                .draw()?;
            draw_contents(&mut chart, p, (y0, y1))
        }
        XAxis::Linear(label) => {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(label.as_str())
                .y_desc(p.y_label.as_str())
                .light_line_style(grid)
                .draw()?;
            draw_contents(&mut chart, p, (y0, y1))
        }
    }
}

/// The bands, the curves and the legend of a panel into its chart (either kind of x axis).
fn draw_contents<'a, DB, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    p: &Panel,
    (y0, y1): (f64, f64),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
{
    // Clamped to the y range: plotters does not clip lines to the plotting area.
    let clamp = |(x, y): (f64, f64)| (x, y.clamp(y0, y1));
    for b in &p.bands {
        let fill = COLORS[b.color % COLORS.len()].mix(0.15);
        let mut outline: Vec<(f64, f64)> = drawable(&p.x_axis, &b.lower).map(clamp).collect();
        outline.extend(drawable(&p.x_axis, &b.upper).rev().map(clamp));
        chart
            .draw_series(std::iter::once(Polygon::new(outline, fill.filled())))?
            .label(b.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], fill.filled()));
    }
    for (i, c) in p.curves.iter().enumerate() {
        let color = COLORS[c.color.unwrap_or(i) % COLORS.len()];
        let style = color.stroke_width(c.width);
        let pts: Vec<(f64, f64)> = drawable(&p.x_axis, &c.points).map(clamp).collect();
        if c.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, style))?
                .label(c.label.as_str())
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 4, style)
                });
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    let corner = match p.legend {
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
    };
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(corner)
        .draw()?;
    Ok(())
}

/// The magnitude in dB of entry `(i, j)` of each bin, against the bins' frequencies.
fn entry_db(freqs_hz: &[f64], h: &[DMatrix<Complex64>], i: usize, j: usize) -> Vec<(f64, f64)> {
    freqs_hz
        .iter()
        .zip(h)
        .filter_map(|(&f, m)| m.get((i, j)).map(|z| (f, db(z.norm()))))
        .collect()
}

/// `MODEL_POINTS` log-spaced frequencies in Hz over the positive part of `freqs_hz`.
fn log_grid_hz(freqs_hz: &[f64]) -> Vec<f64> {
    let pos = freqs_hz
        .iter()
        .copied()
        .filter(|f| *f > 0.0 && f.is_finite());
    let lo = pos.clone().fold(f64::INFINITY, f64::min);
    let hi = pos.fold(0.0, f64::max);
    if !(lo.is_finite() && hi > lo) {
        return Vec::new();
    }
    let n = MODEL_POINTS - 1;
    (0..=n)
        .map(|k| lo * (hi / lo).powf(k as f64 / n as f64))
        .collect()
}

/// The frequency response of `sys` at `freqs_hz` (a system of the continuous time base: ω in
/// rad/s).
fn response(sys: &StateSpace, freqs_hz: &[f64]) -> Result<Vec<DMatrix<Complex64>>> {
    if freqs_hz.is_empty() {
        return Ok(Vec::new());
    }
    let w: Vec<f64> = freqs_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    Ok(sys.freqresp(&w)?.responses().to_vec())
}

/// The `q` quantile of the finite values of `v` (nearest rank on the sorted values), or
/// `None` if there are none.
fn quantile(v: &[f64], q: f64) -> Option<f64> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let k = (q.clamp(0.0, 1.0) * (s.len() - 1) as f64).round() as usize;
    s.get(k).copied()
}

/// The panel of Fig. 2 (see [`fig2_damper`]).
fn fig2_panel(rig: &RigConfig, rattle: &[f64]) -> Panel {
    let damper = ActiveDamper::from_config(rig);
    let n = FIG2_POINTS - 1;
    let v: Vec<f64> = (0..=n)
        .map(|k| FIG2_V_MAX * (2.0 * k as f64 / n as f64 - 1.0))
        .collect();
    let force =
        |i: f64| -> Vec<(f64, f64)> { v.iter().map(|&v| (v, damper.force(v, i))).collect() };
    let (lower, upper): (Vec<_>, Vec<_>) = v
        .iter()
        .map(|&v| {
            let (lo, _, hi) = damper.envelope(v);
            ((v, lo), (v, hi))
        })
        .unzip();
    let mut bands = vec![Band {
        label: "envelope, i_v ∈ [−1, 1]".into(),
        lower,
        upper,
        color: 0,
    }];
    if let (Some(v_lo), Some(v_hi)) = (quantile(rattle, 0.001), quantile(rattle, 0.999)) {
        // A vertical strip over the force range of the curves.
        let (f_lo, f_hi) = v.iter().fold((0.0f64, 0.0f64), |(a, b), &v| {
            let (lo, _, hi) = damper.envelope(v);
            (a.min(lo), b.max(hi))
        });
        bands.push(Band {
            label: "record: v from its 0.1 % to its 99.9 % quantile".into(),
            lower: vec![(v_lo, f_lo), (v_hi, f_lo)],
            upper: vec![(v_lo, f_hi), (v_hi, f_hi)],
            color: 5,
        });
    }
    let mut curves: Vec<Curve> = [-1.0, -0.5, 0.0, 0.5, 1.0]
        .iter()
        .map(|&i| Curve::new(format!("i_v = {i}"), force(i)))
        .collect();
    let c = rig.passive.c;
    curves.push(Curve {
        width: 1,
        color: Some(5),
        dashed: true,
        ..Curve::new(
            format!("passive, c = {c} N s/m"),
            v.iter().map(|&v| (v, c * v)).collect(),
        )
    });
    Panel {
        // Forces grow with v: the upper left corner is empty.
        legend: Legend::UpperLeft,
        x_axis: XAxis::Linear("rattle velocity v [m/s]".into()),
        bands,
        ..Panel::new("damper force F(v, i_v)", "force [N]", curves)
    }
}

/// Fig. 2: the feasible working range of the rig's active damper: the force map
/// `F(v, i_v) = Fnom(v) + i_v·W(v)` of RIG.md §3 over rattle velocities of ±1 m/s for
/// `i_v ∈ {−1, −0.5, 0, 0.5, 1}`, the envelope between `i_v = ±1` shaded, the passive damper
/// `c·v` of the rig, and (if `rattle` has finite values) the strip between the 0.1 % and
/// 99.9 % quantiles of the rattle velocity of a record (for example the identification
/// record's `v_rattle`).
///
/// # Errors
/// [`Error::Figure`].
///
/// # Example
/// ```
/// use robctl_quartercar::rig::RigConfig;
/// let svg = robctl_quartercar::figures::fig2_damper(&RigConfig::default(), &[-0.2, 0.0, 0.3])?;
/// assert!(svg.contains("i_v = -0.5") && svg.contains("rattle velocity") && svg.contains("<polyline"));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn fig2_damper(rig: &RigConfig, rattle: &[f64]) -> Result<String> {
    render(
        FIGURES[0].0,
        "Fig. 2: feasible working range of the active damper",
        &[fig2_panel(rig, rattle)],
        (1, 1),
        (900, 560),
    )
}

/// Fig. 5: the 2 × 2 H1 estimate `|H|` (outputs `[a_b, a_w]` × inputs `[x_a, i_v]`) with the
/// fitted model overlaid, one panel per entry (rows: outputs; columns: inputs, as in the
/// paper).
///
/// # Errors
/// The model's frequency response ([`Error::Lti`]) or [`Error::Figure`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_sysid::{frf::h1, FrfSettings};
/// // Two white inputs through a static 2 × 2 gain: the model is that gain.
/// let (u1, u2) = (robctl_sysid::signals::white_gaussian(8192, 1), robctl_sysid::signals::white_gaussian(8192, 2));
/// let y1: Vec<f64> = u1.iter().zip(&u2).map(|(a, b)| 2.0 * a - b).collect();
/// let y2: Vec<f64> = u1.iter().zip(&u2).map(|(a, b)| a + 0.5 * b).collect();
/// let est = h1(&[&u1[..], &u2[..]], &[&y1[..], &y2[..]], &FrfSettings::new(1000.0, 512))?;
/// let model = robctl_lti::StateSpace::new(dmatrix![-1e6], dmatrix![0.0, 0.0], dmatrix![0.0; 0.0],
///                                          dmatrix![2.0, -1.0; 1.0, 0.5])?;
/// let svg = robctl_quartercar::figures::fig5_frf(&est, &model)?;
/// assert!(svg.contains("x_a → a_b") && svg.contains("i_v → a_w"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fig5_frf(h1: &FrfEstimate, model: &StateSpace) -> Result<String> {
    let grid = log_grid_hz(&h1.freqs_hz);
    let fitted = response(model, &grid)?;
    let (outs, ins) = (["a_b", "a_w"], ["x_a", "i_v"]);
    let mut panels = Vec::new();
    for (i, out) in outs.iter().enumerate() {
        for (j, inp) in ins.iter().enumerate() {
            let curves = vec![
                Curve {
                    width: 1,
                    ..Curve::new("H1 estimate", entry_db(&h1.freqs_hz, &h1.h, i, j))
                },
                Curve::new("fitted model", entry_db(&grid, &fitted, i, j)),
            ];
            panels.push(Panel {
                // The x_a columns rise from low values, the i_v columns fall at the ends.
                legend: if j == 0 {
                    Legend::UpperLeft
                } else {
                    Legend::LowerLeft
                },
                ..Panel::new(format!("{inp} → {out}"), "|H| [dB]", curves)
            });
        }
    }
    render(
        FIGURES[1].0,
        "Fig. 5: H1 estimate of G and the fitted model",
        &panels,
        (2, 2),
        (1100, 800),
    )
}

/// Fig. 6: for `a_b` and `a_w`, the residual of the fit, the H1 estimate's relative standard
/// deviation, their upper envelope and the fitted weight `|W|`, one panel per output.
///
/// # Errors
/// A weight's frequency response ([`Error::Lti`]) or [`Error::Figure`].
///
/// # Example
/// ```no_run
/// // no_run: needs a pipeline run (seconds in release).
/// use robctl_quartercar::pipeline::{run, PipelineOptions};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let res = run(&Rig::new(RigConfig::default())?, &PipelineOptions::default(), |_| {})?;
/// let svg = robctl_quartercar::figures::fig6_uncertainty(&res.uncertainty)?;
/// assert!(svg.contains("uncertainty of a_b"));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn fig6_uncertainty(u: &UncertaintyWeights) -> Result<String> {
    let grid = log_grid_hz(&u.freqs_hz);
    let mut panels = Vec::new();
    for (i, out) in ["a_b", "a_w"].iter().enumerate() {
        let w = response(&u.weights[i].sys, &grid)?;
        let curve = |label: &str, v: &[f64]| {
            Curve::new(
                label,
                u.freqs_hz
                    .iter()
                    .zip(v)
                    .map(|(&f, &r)| (f, db(r)))
                    .collect(),
            )
        };
        let curves = vec![
            Curve {
                width: 1,
                ..curve("residual", &u.residual[i])
            },
            Curve {
                width: 1,
                ..curve("σ/|G| of the H1 estimate", &u.relative_std[i])
            },
            curve("envelope", &u.envelope[i]),
            Curve::new(
                format!("|W| (order {})", u.weights[i].order),
                entry_db(&grid, &w, 0, 0),
            ),
        ];
        panels.push(Panel::new(
            format!("uncertainty of {out}"),
            "magnitude [dB]",
            curves,
        ));
    }
    render(
        FIGURES[2].0,
        "Fig. 6: multiplicative output uncertainty",
        &panels,
        (1, 2),
        (1200, 500),
    )
}

/// The panels of Fig. 9 (see [`fig9_controller`]).
fn fig9_panels(
    k_full: &StateSpace,
    k_reduced: &StateSpace,
    freqs_hz: &[f64],
) -> Result<Vec<Panel>> {
    for (name, k) in [("full", k_full), ("reduced", k_reduced)] {
        if (k.ny(), k.nu()) != (1, 2) {
            return Err(Error::Argument {
                what: "fig9_controller".into(),
                why: format!(
                    "the {name} controller is {}×{}; a controller [a_b, a_w] → i_v is 1×2",
                    k.ny(),
                    k.nu()
                ),
            });
        }
    }
    let grid = log_grid_hz(freqs_hz);
    let (full, reduced) = (response(k_full, &grid)?, response(k_reduced, &grid)?);
    let panels = ["a_b", "a_w"]
        .iter()
        .enumerate()
        .map(|(j, inp)| {
            let curves = vec![
                Curve::new(
                    format!("μ-synthesis (order {})", k_full.nx()),
                    entry_db(&grid, &full, 0, j),
                ),
                // The paper draws the reduced controller dotted over the full one.
                Curve {
                    dashed: true,
                    ..Curve::new(
                        format!("reduced (order {})", k_reduced.nx()),
                        entry_db(&grid, &reduced, 0, j),
                    )
                },
            ];
            Panel::new(format!("{inp} → i_v"), "|K| [dB re 1/(m/s²)]", curves)
        })
        .collect();
    Ok(panels)
}

/// Fig. 9: `|K(jω)|` in dB of the full μ-synthesis controller and of the reduced one, from
/// each controller input (`a_b`, `a_w`) to the virtual current `i_v`, one panel per input,
/// on `MODEL_POINTS` log-spaced frequencies over the positive range of `freqs_hz` (for the
/// pipeline: the μ grid). Both controllers are `[a_b, a_w] → i_v` (1 × 2); the pipeline's are
/// continuous (`k_full`, `k_reduced`), before the Tustin discretization.
///
/// # Errors
/// [`Error::Argument`] if a controller is not 1 × 2; the frequency response's
/// ([`Error::Lti`], e.g. a pole on the imaginary axis) or [`Error::Figure`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // K = [1/(s + 1), 2]: a lag from a_b, a constant gain from a_w.
/// let k = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 0.0], dmatrix![1.0],
///                                      dmatrix![0.0, 2.0])?;
/// let svg = robctl_quartercar::figures::fig9_controller(&k, &k, &[0.01, 100.0])?;
/// assert!(svg.contains("a_b → i_v") && svg.contains("a_w → i_v") && svg.contains("order 1"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fig9_controller(
    k_full: &StateSpace,
    k_reduced: &StateSpace,
    freqs_hz: &[f64],
) -> Result<String> {
    render(
        FIGURES[3].0,
        "Fig. 9: μ-synthesis controller and reduced-order controller",
        &fig9_panels(k_full, k_reduced, freqs_hz)?,
        (1, 2),
        (1200, 500),
    )
}

/// μ over frequency (not a figure of the paper): the upper and lower bounds of μ_RP for the
/// full and the reduced controller, with the line μ = 1 (a lower bound that was not computed,
/// all zeros, is left out).
///
/// # Errors
/// [`Error::Figure`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_mu::{mu_sweep_frd, BlockStructure};
/// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
/// let w: Vec<f64> = (0..40).map(|k| 0.01 * 10f64.powf(k as f64 / 13.0)).collect();
/// let blk = BlockStructure::from_blk(&[[1, 1]])?;
/// let sw = mu_sweep_frd(&g.freqresp(&w)?, &blk)?;
/// let svg = robctl_quartercar::figures::fig_mu(&sw, &sw)?;
/// assert!(svg.contains("μ = 1") && svg.contains("<polyline"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fig_mu(full: &MuSweep, reduced: &MuSweep) -> Result<String> {
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    let mut curves = Vec::new();
    for (k, (name, sw)) in [("full K", full), ("reduced K", reduced)]
        .into_iter()
        .enumerate()
    {
        let up: Vec<(f64, f64)> = sw
            .freqs
            .iter()
            .zip(&sw.bounds)
            .map(|(&w, b)| (hz(w), b.upper))
            .collect();
        // Full and reduced nearly coincide when the reduction is good: the reduced is dashed.
        curves.push(Curve {
            color: Some(k),
            dashed: k == 1,
            ..Curve::new(format!("{name}: upper bound"), up)
        });
        if sw.bounds.iter().any(|b| b.lower > 0.0) {
            let lo = sw
                .freqs
                .iter()
                .zip(&sw.bounds)
                .map(|(&w, b)| (hz(w), b.lower))
                .collect();
            curves.push(Curve {
                width: 1,
                color: Some(k),
                dashed: k == 1,
                ..Curve::new(format!("{name}: lower bound"), lo)
            });
        }
    }
    let f: Vec<f64> = full
        .freqs
        .iter()
        .chain(&reduced.freqs)
        .map(|&w| hz(w))
        .filter(|f| *f > 0.0 && f.is_finite())
        .collect();
    let (lo, hi) = (
        f.iter().copied().fold(f64::INFINITY, f64::min),
        f.iter().copied().fold(0.0, f64::max),
    );
    if lo.is_finite() {
        curves.push(Curve {
            width: 1,
            color: Some(5),
            ..Curve::new("μ = 1", vec![(lo, 1.0), (hi, 1.0)])
        });
    }
    let axis = XAxis::FrequencyHz;
    let top = curves
        .iter()
        .flat_map(|c| drawable(&axis, &c.points))
        .map(|(_, y)| y)
        .fold(1.0, f64::max);
    let panel = Panel {
        // Head room above μ = 1 for the legend.
        y_range: Some((0.0, (1.1 * top).max(1.45))),
        legend: Legend::UpperRight,
        ..Panel::new("robust performance μ_RP", "μ", curves)
    };
    render(
        FIGURES[4].0,
        "μ over frequency",
        &[panel],
        (1, 1),
        (900, 520),
    )
}

/// Fig. 10: the linear prediction road → a_b (identified model, reduced continuous
/// controller) in open and closed loop, `open_loop[k]` and `closed_loop[k]` at `freqs_hz[k]`.
///
/// # Errors
/// [`Error::Argument`] if the lengths differ, or [`Error::Figure`].
///
/// # Example
/// ```
/// use num_complex::Complex64;
/// let f = [1.0, 2.0, 5.0, 10.0, 20.0];
/// let open: Vec<Complex64> = f.iter().map(|_| Complex64::new(1.0, 0.0)).collect();
/// let closed: Vec<Complex64> = f.iter().map(|x| Complex64::new(0.1 * x, 0.0)).collect();
/// let svg = robctl_quartercar::figures::fig10_linear(&f, &open, &closed)?;
/// assert!(svg.contains("closed loop") && svg.contains("<polyline"));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn fig10_linear(
    freqs_hz: &[f64],
    open_loop: &[Complex64],
    closed_loop: &[Complex64],
) -> Result<String> {
    if open_loop.len() != freqs_hz.len() || closed_loop.len() != freqs_hz.len() {
        return Err(Error::Argument {
            what: "fig10_linear".into(),
            why: format!(
                "{} frequencies, {} open-loop and {} closed-loop values",
                freqs_hz.len(),
                open_loop.len(),
                closed_loop.len()
            ),
        });
    }
    let curve = |label: &str, h: &[Complex64]| {
        Curve::new(
            label,
            freqs_hz
                .iter()
                .zip(h)
                .map(|(&f, z)| (f, db(z.norm())))
                .collect(),
        )
    };
    let curves = vec![
        curve("open loop", open_loop),
        curve("closed loop", closed_loop),
    ];
    let panel = Panel {
        legend: Legend::UpperLeft,
        ..Panel::new("linear prediction road → a_b", "|a_b / x_a| [dB]", curves)
    };
    render(
        FIGURES[5].0,
        "Fig. 10: linear simulated closed loop",
        &[panel],
        (1, 1),
        (900, 520),
    )
}

/// Fig. 11: the H1 estimate road → a_b (entry (0, 0) of each bin) on the nonlinear rig for
/// the passive damper, the open-loop active damper and the controlled rig.
///
/// # Errors
/// [`Error::Figure`].
///
/// # Example
/// ```
/// use robctl_sysid::{frf::h1, FrfSettings};
/// let u = robctl_sysid::signals::white_gaussian(8192, 1);
/// let y: Vec<f64> = u.iter().map(|x| 0.5 * x).collect();
/// let est = h1(&[&u[..]], &[&y[..]], &FrfSettings::new(1000.0, 512))?;
/// let svg = robctl_quartercar::figures::fig11_validation(&est, &est, &est)?;
/// assert!(svg.contains("controlled") && svg.contains("<polyline"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fig11_validation(
    passive: &FrfEstimate,
    open_loop: &FrfEstimate,
    controlled: &FrfEstimate,
) -> Result<String> {
    let curve = |label: &str, e: &FrfEstimate| Curve::new(label, entry_db(&e.freqs_hz, &e.h, 0, 0));
    // The passive damper is the rig's `passive.c`, which a rig file may change: no number.
    let curves = vec![
        curve("tuned passive", passive),
        curve("open loop (i_v = 0)", open_loop),
        curve("controlled", controlled),
    ];
    let panel = Panel {
        legend: Legend::UpperLeft,
        ..Panel::new(
            "H1 road → a_b on the nonlinear rig",
            "|a_b / x_a| [dB]",
            curves,
        )
    };
    render(
        FIGURES[6].0,
        "Fig. 11: validation on the nonlinear rig",
        &[panel],
        (1, 1),
        (900, 520),
    )
}

/// Writes the figures of [`FIGURES`] of the run `res` on the rig `rig` into `dir` (created if
/// missing), each atomically, and returns `(file name, caption)` of each, for the report's
/// links. `rig` is the rig the run was made on: Fig. 2 draws its damper.
///
/// # Errors
/// [`Error::Io`] if the folder cannot be created or a file written; a figure's own error.
///
/// # Example
/// ```no_run
/// // no_run: needs a pipeline run (seconds in release).
/// use robctl_quartercar::pipeline::{run, PipelineOptions};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let res = run(&rig, &PipelineOptions::default(), |_| {})?;
/// let dir = std::path::Path::new("out");
/// let figs = robctl_quartercar::figures::write_figures(dir, rig.config(), &res)?;
/// assert!(figs.iter().all(|(file, _)| dir.join(file).exists()));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_figures(
    dir: &Path,
    rig: &RigConfig,
    res: &PipelineResult,
) -> Result<Vec<(String, String)>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let (cl, d) = (&res.closed_loop, &res.design);
    let mu_grid_hz: Vec<f64> = d
        .sweep_full
        .freqs
        .iter()
        .map(|w| w / (2.0 * std::f64::consts::PI))
        .collect();
    let svgs = [
        fig2_damper(rig, &res.identification_record.v_rattle)?,
        fig5_frf(&res.identified.h1, &res.identified.fit.model)?,
        fig6_uncertainty(&res.uncertainty)?,
        fig9_controller(&d.k_full, &d.k_reduced, &mu_grid_hz)?,
        fig_mu(&d.sweep_full, &d.sweep_reduced)?,
        fig10_linear(
            &cl.h_closed_loop.freqs_hz,
            &cl.h_linear_open_loop,
            &cl.h_linear_closed_loop,
        )?,
        fig11_validation(
            &res.validation.h_passive,
            &res.validation.h_open_loop,
            &cl.h_closed_loop,
        )?,
    ];
    let mut out = Vec::new();
    for ((file, caption), svg) in FIGURES.iter().zip(svgs) {
        write_atomic(&dir.join(file), &svg)?;
        out.push((file.to_string(), caption.to_string()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A resonance `1/(1 − f² + 0.1 j f)` sampled in dB: synthetic data with a known shape.
    fn resonance() -> Vec<(f64, f64)> {
        (0..200)
            .map(|k| 0.1 * 10f64.powf(k as f64 / 199.0 * 2.0))
            .map(|f| (f, db(Complex64::new(1.0 - f * f, 0.1 * f).inv().norm())))
            .collect()
    }

    #[test]
    fn renders_title_and_lines_from_synthetic_data() {
        let panel = Panel::new(
            "synthetic resonance",
            "|G| [dB]",
            vec![Curve::new("G", resonance())],
        );
        let svg = render("test.svg", "Test figure", &[panel], (1, 1), (600, 400)).unwrap();
        assert!(svg.contains("Test figure") && svg.contains("synthetic resonance"));
        assert!(svg.contains("<polyline") || svg.contains("<path"));
        assert!(svg.contains("frequency [Hz]"));
        // The curve itself, not only the legend's 2-point sample: a line with all 200 points.
        assert_eq!(longest_polyline(&svg), Some(200));
    }

    #[test]
    fn axis_ranges_follow_the_data_and_skip_undrawable_points() {
        let mut pts = resonance();
        pts.push((0.0, 5.0)); // DC: no place on a log axis
        pts.push((1.0, f64::NEG_INFINITY)); // a zero magnitude
        let panel = Panel::new("", "[dB]", vec![Curve::new("G", pts)]);
        let ((x0, x1), (y0, y1)) = ranges(&panel);
        assert!(
            (x0 - 0.1).abs() < 1e-12 && (x1 - 10.0).abs() < 1e-9,
            "{x0} {x1}"
        );
        // Peak 1/(2ζ) with 2ζ = 0.1 → 20 dB near f = 1; the padding is 5 % of the span.
        let peak = resonance()
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(y1 > peak && y1 < peak + 0.1 * (peak - y0));
        // The far end: |G| = 1/|1 − 100 + j| ≈ −39.9 dB at 10 Hz, inside the 120 dB span, so
        // the axis reaches below it (by the 5 % padding).
        assert!(y0 < -39.9);
    }

    #[test]
    fn too_many_panels_is_an_error_naming_the_figure() {
        let p = Panel::new("a", "b", Vec::new());
        let e = render("figX.svg", "t", &[p.clone(), p], (1, 1), (100, 100)).unwrap_err();
        assert!(e.to_string().contains("figX.svg"));
    }

    #[test]
    fn fig10_rejects_mismatched_lengths() {
        let one = [Complex64::new(1.0, 0.0)];
        assert!(fig10_linear(&[1.0, 2.0], &one, &one).is_err());
    }

    /// The number of points of the longest polyline of an SVG (the curves, not the legend's
    /// 2-point samples).
    fn longest_polyline(svg: &str) -> Option<usize> {
        svg.split("<polyline")
            .skip(1)
            .filter_map(|el| el.split("points=\"").nth(1)?.split('"').next())
            .map(|pts| pts.split_whitespace().count())
            .max()
    }

    #[test]
    fn linear_axis_draws_negative_x() {
        // A line through negative and positive x: a log axis would drop half of it.
        let pts: Vec<(f64, f64)> = (-50..=50).map(|k| (k as f64 / 50.0, k as f64)).collect();
        let panel = Panel {
            x_axis: XAxis::Linear("v [m/s]".into()),
            ..Panel::new("line", "F [N]", vec![Curve::new("F", pts)])
        };
        let ((x0, x1), _) = ranges(&panel);
        assert_eq!((x0, x1), (-1.0, 1.0));
        let svg = render("lin.svg", "t", &[panel], (1, 1), (600, 400)).unwrap();
        assert!(svg.contains("v [m/s]") && !svg.contains("frequency [Hz]"));
        assert_eq!(longest_polyline(&svg), Some(101));
    }

    #[test]
    fn fig2_curves_lie_in_the_envelope_and_one_current_covers_it() {
        let cfg = RigConfig::default();
        let d = ActiveDamper::from_config(&cfg);
        let p = fig2_panel(&cfg, &[]);
        // No record: the envelope only, no strip of rattle velocities.
        assert_eq!(p.bands.len(), 1);
        let (lo, hi) = (&p.bands[0].lower, &p.bands[0].upper);
        assert_eq!(
            (lo.len(), lo[0].0, lo[FIG2_POINTS - 1].0),
            (FIG2_POINTS, -1.0, 1.0)
        );
        // The five i_v curves, then the passive line.
        assert_eq!(p.curves.len(), 6);
        for c in &p.curves[..5] {
            for (k, &(v, f)) in c.points.iter().enumerate() {
                assert_eq!(v, lo[k].0);
                // F − F_min = (i + 1)·W ≥ 0 up to the rounding of two additions.
                let tol = 4.0 * f64::EPSILON * (lo[k].1.abs() + hi[k].1.abs());
                assert!(
                    lo[k].1 - tol <= f && f <= hi[k].1 + tol,
                    "{}: v = {v}",
                    c.label
                );
            }
        }
        // i_v = ±1 are the envelope's edges.
        assert_eq!(p.curves[0].points, *lo);
        assert_eq!(p.curves[4].points, *hi);
        // The caption's claim: any force of the envelope is F(v, i) of exactly one i in
        // [−1, 1], i = (F − Fnom)/W, because W > 0 over the plotted range.
        for (k, &(v, f_lo)) in lo.iter().enumerate() {
            let w = d.half_range(v);
            assert!(w > 0.0, "W({v}) = {w}");
            for s in [0.1, 0.37, 0.9] {
                let f = f_lo + s * (hi[k].1 - f_lo);
                let i = (f - d.nominal(v)) / w;
                assert!((-1.0..=1.0).contains(&i));
                assert!((d.force(v, i) - f).abs() <= 1e-12 * f.abs().max(w));
            }
        }
    }

    #[test]
    fn fig2_strip_spans_the_record_quantiles() {
        let cfg = RigConfig::default();
        // 0, 0.001, …, 1 m/s and a NaN, which is ignored.
        let mut v: Vec<f64> = (0..=1000).map(|k| k as f64 / 1000.0).collect();
        v.push(f64::NAN);
        let p = fig2_panel(&cfg, &v);
        let strip = &p.bands[1];
        // Nearest rank of 1001 values: the 0.1 % quantile is the second, 99.9 % the 1000th.
        assert_eq!((strip.lower[0].0, strip.lower[1].0), (0.001, 0.999));
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[f64::NAN, 2.0], 0.0), Some(2.0));
    }

    #[test]
    fn fig9_panels_are_the_controller_entries() {
        use nalgebra::dmatrix;
        // K = [1/(s + 1), 2]: |K_1| = 1/√(1 + ω²), |K_2| = 2 at every frequency.
        let k = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![1.0, 0.0],
            dmatrix![1.0],
            dmatrix![0.0, 2.0],
        )
        .unwrap();
        let panels = fig9_panels(&k, &k, &[0.01, 100.0]).unwrap();
        assert_eq!(panels.len(), 2);
        assert_eq!(panels[0].title, "a_b → i_v");
        for (f, y) in &panels[0].curves[0].points {
            let w = 2.0 * std::f64::consts::PI * f;
            assert!(
                (y + 10.0 * (1.0 + w * w).log10()).abs() < 1e-9,
                "{f} Hz: {y}"
            );
        }
        assert!(
            panels[1].curves[1]
                .points
                .iter()
                .all(|(_, y)| (y - 20.0 * 2f64.log10()).abs() < 1e-12)
        );
        assert_eq!(panels[0].curves[0].points.len(), MODEL_POINTS);
        // A 2 × 2 "controller" is refused, naming what it is.
        let g = StateSpace::gain(dmatrix![1.0, 0.0; 0.0, 1.0]).unwrap();
        let e = fig9_panels(&k, &g, &[1.0, 10.0]).unwrap_err();
        assert!(e.to_string().contains("reduced controller is 2×2"), "{e}");
    }
}
