//! The report's PNGs, drawn with plotters' bitmap backend. Text goes through plotters'
//! `ab_glyph` renderer with a font compiled into the binary (`font/README.md`): no system
//! fonts are needed.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::data::{BagData, Footprint, ReportError, StateSample, TouchdownEvent};
use crate::replay::RecordedSetup;

/// The plots: file name, width, height (pixels).
pub const PLOTS: [(&str, u32, u32); 4] = [
    ("hip_feet.png", 1200, 1000),
    ("joints.png", 1200, 800),
    ("zmp.png", 1200, 600),
    ("margin.png", 1200, 500),
];

const FONT: &[u8] = include_bytes!("font/DejaVuSans-subset.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .map_err(|_| "the embedded font does not load".to_string())
    })
    .clone()
}

const LEFT: RGBColor = RGBColor(31, 119, 180);
const RIGHT: RGBColor = RGBColor(214, 39, 40);
const HIP: RGBColor = RGBColor(40, 40, 40);
const MODEL: RGBColor = RGBColor(44, 160, 44);
const JOINT_COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

struct Series {
    name: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

impl Series {
    fn new(name: impl Into<String>, colour: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            colour,
            points,
        }
    }
}

/// Runs of finite points (a NaN breaks the line instead of being bridged).
fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![];
    let mut cur = vec![];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn range_of(values: impl Iterator<Item = f64>, pad_fraction: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let span = (hi - lo).max(1e-3);
    let pad = span * pad_fraction;
    (lo - pad)..(hi + pad)
}

fn err(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |reason| ReportError::Output {
        path: path.to_path_buf(),
        reason: format!("cannot draw: {reason}"),
    }
}

/// One time-series panel; `vlines` are (t, colour) markers.
fn panel(
    area: &Area,
    title: &str,
    y_desc: &str,
    series: &[Series],
    vlines: &[(f64, RGBColor)],
    x_range: Range<f64>,
) -> Result<(), String> {
    let y_range = range_of(
        series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        0.08,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range, y_range.clone())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for &(t, c) in vlines {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(t, y_range.start), (t, y_range.end)],
                c.mix(0.6).stroke_width(2),
            )))
            .map_err(|e| e.to_string())?;
    }
    draw_series(&mut chart, series)?;
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws each series as 1-px polylines, repeated one pixel right and one pixel down, which
/// reads as a 2-px line (plotters draws wider lines as polygons, and those spike across the
/// picture on near-vertical segments, e.g. a margin that jumps within one tick).
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    series: &[Series],
) -> Result<(), String> {
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let xr = chart.x_range();
    let yr = chart.y_range();
    let dx = (xr.end - xr.start) / f64::from(w.max(1));
    let dy = (yr.end - yr.start) / f64::from(h.max(1));
    for s in series {
        let style = s.colour.stroke_width(1);
        let mut labelled = false;
        for seg in segments(&s.points) {
            for (ox, oy) in [(0.0, 0.0), (dx, 0.0), (0.0, -dy)] {
                let anno = chart
                    .draw_series(LineSeries::new(
                        seg.iter().map(|&(x, y)| (x + ox, y + oy)),
                        style,
                    ))
                    .map_err(|e| e.to_string())?;
                if !labelled {
                    let c = s.colour;
                    anno.label(s.name.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                    labelled = true;
                }
            }
        }
    }
    Ok(())
}

fn touchdown_lines(events: &[TouchdownEvent]) -> Vec<(f64, RGBColor)> {
    events
        .iter()
        .map(|e| (e.t_s, if e.foot == "left" { LEFT } else { RIGHT }))
        .collect()
}

fn t_range(states: &[StateSample]) -> Range<f64> {
    let a = states.first().map_or(0.0, |s| s.t);
    let b = states.last().map_or(1.0, |s| s.t);
    a..b.max(a + 1e-3)
}

fn hip_feet(path: &Path, d: &BagData, events: &[TouchdownEvent]) -> Result<(), String> {
    let (w, h) = (PLOTS[0].1, PLOTS[0].2);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((3, 1));
    let st = &d.states;
    let lines = touchdown_lines(events);
    for (axis, area) in panels.iter().enumerate() {
        let name = ["x", "y", "z"][axis];
        let series = [
            Series::new(
                "hip (base_link)",
                HIP,
                st.iter().map(|s| (s.t, s.hip[axis])).collect(),
            ),
            Series::new(
                "left sole",
                LEFT,
                st.iter().map(|s| (s.t, s.feet[0][axis])).collect(),
            ),
            Series::new(
                "right sole",
                RIGHT,
                st.iter().map(|s| (s.t, s.feet[1][axis])).collect(),
            ),
        ];
        panel(
            area,
            &format!("Cartesian targets, {name} (odom); touchdowns marked"),
            &format!("{name} (m)"),
            &series,
            &lines,
            t_range(st),
        )?;
    }
    root.present().map_err(|e| e.to_string())
}

fn joints(path: &Path, d: &BagData, setup: &RecordedSetup) -> Result<(), String> {
    let (w, h) = (PLOTS[1].1, PLOTS[1].2);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((2, 1));
    let x_range = range_of(d.joints.iter().map(|j| j.0), 0.0);
    for (side, area) in panels.iter().enumerate() {
        let leg = &setup.model.legs[side];
        let series: Vec<Series> = leg
            .joints
            .iter()
            .enumerate()
            .map(|(k, &j)| {
                let name = setup.model.joints[j].name.to_string();
                // The trajectory's own joint order (normally the model's).
                let col = d.joint_names.iter().position(|n| *n == name).unwrap_or(j);
                Series::new(
                    name,
                    JOINT_COLOURS[k % JOINT_COLOURS.len()],
                    d.joints
                        .iter()
                        .map(|(t, q)| (*t, q.get(col).copied().unwrap_or(f64::NAN)))
                        .collect(),
                )
            })
            .collect();
        panel(
            area,
            &format!(
                "Joint angles, {} leg (first point of each joint_trajectory window)",
                ["left", "right"][side]
            ),
            "angle (rad)",
            &series,
            &[],
            x_range.clone(),
        )?;
    }
    root.present().map_err(|e| e.to_string())
}

fn zmp(path: &Path, d: &BagData, prints: &[Footprint]) -> Result<(), String> {
    let (w, h) = (PLOTS[2].1, PLOTS[2].2);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let st = &d.states;
    let xs = prints
        .iter()
        .flat_map(|f| [f.rect[0], f.rect[1]])
        .chain(st.iter().flat_map(|s| [s.zmp_measured[0], s.zmp_model[0]]));
    let ys = prints
        .iter()
        .flat_map(|f| [f.rect[2], f.rect[3]])
        .chain(st.iter().flat_map(|s| [s.zmp_measured[1], s.zmp_model[1]]));
    let (mut xr, mut yr) = (range_of(xs, 0.05), range_of(ys, 0.1));
    // Equal scale on both axes: widen the narrower range to the plot area's aspect.
    let (caption, xl, yl, margin) = (32.0, 45.0, 70.0, 10.0);
    let pw = f64::from(w) - yl - 2.0 * margin;
    let ph = f64::from(h) - caption - xl - 2.0 * margin;
    let scale = ((xr.end - xr.start) / pw).max((yr.end - yr.start) / ph);
    let widen = |r: &Range<f64>, px: f64| {
        let c = 0.5 * (r.start + r.end);
        (c - 0.5 * scale * px)..(c + 0.5 * scale * px)
    };
    xr = widen(&xr, pw);
    yr = widen(&yr, ph);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "ZMP over the support polygons (sole rectangles from the URDF at the foot targets)",
            (FAMILY, 20),
        )
        .margin(margin as u32)
        .x_label_area_size(xl as u32)
        .y_label_area_size(yl as u32)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("x (m, odom)")
        .y_desc("y (m, odom)")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for f in prints {
        let c = if f.side == 0 { LEFT } else { RIGHT };
        let [x0, x1, y0, y1] = f.rect;
        chart
            .draw_series([
                Rectangle::new([(x0, y0), (x1, y1)], c.mix(0.08).filled()),
                Rectangle::new([(x0, y0), (x1, y1)], c.stroke_width(1)),
            ])
            .map_err(|e| e.to_string())?;
    }
    let series = [
        Series::new(
            "measured ZMP (centre of pressure, sensors live)",
            HIP,
            st.iter()
                .map(|s| (s.zmp_measured[0], s.zmp_measured[1]))
                .collect(),
        ),
        Series::new(
            "model ZMP (Eq. 2-3)",
            MODEL,
            st.iter()
                .map(|s| (s.zmp_model[0], s.zmp_model[1]))
                .collect(),
        ),
    ];
    draw_series(&mut chart, &series)?;
    for (side, c) in [(0, LEFT), (1, RIGHT)] {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(|e| e.to_string())?
            .label(format!("{} sole footprints", ["left", "right"][side]))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.mix(0.4).filled())
            });
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn margin(path: &Path, d: &BagData, events: &[TouchdownEvent]) -> Result<(), String> {
    let (w, h) = (PLOTS[3].1, PLOTS[3].2);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let st = &d.states;
    let mm = 1000.0;
    let series = [
        Series::new(
            "measured (sensors live)",
            HIP,
            st.iter()
                .map(|s| (s.t, if s.live { s.margin * mm } else { f64::NAN }))
                .collect(),
        ),
        Series::new(
            "model ZMP",
            MODEL,
            st.iter().map(|s| (s.t, s.model_margin * mm)).collect(),
        ),
        Series::new(
            "support polygon edge",
            RGBColor(150, 150, 150),
            vec![(t_range(st).start, 0.0), (t_range(st).end, 0.0)],
        ),
    ];
    panel(
        &root,
        "Stability margin (positive inside the support polygon); touchdowns: blue left, red right",
        "margin (mm)",
        &series,
        &touchdown_lines(events),
        t_range(st),
    )?;
    root.present().map_err(|e| e.to_string())
}

/// Draws every plot of [`PLOTS`] into `out`.
pub(super) fn draw_all(
    out: &Path,
    setup: &RecordedSetup,
    d: &BagData,
    events: &[TouchdownEvent],
    prints: &[Footprint],
) -> Result<Vec<PathBuf>, ReportError> {
    register_font().map_err(err(out))?;
    let mut files = Vec::new();
    for (name, _, _) in PLOTS {
        let p = out.join(name);
        let r = match name {
            "hip_feet.png" => hip_feet(&p, d, events),
            "joints.png" => joints(&p, d, setup),
            "zmp.png" => zmp(&p, d, prints),
            _ => margin(&p, d, events),
        };
        r.map_err(err(&p))?;
        files.push(p);
    }
    Ok(files)
}
