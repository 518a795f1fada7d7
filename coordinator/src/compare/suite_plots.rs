//! The comparison over problems as figures (SVG, plotters): a Nemenyi
//! critical-difference diagram per indicator (Demšar 2006, Fig. 1: the
//! algorithms on the axis of Friedman average ranks, rank 1 the best at the
//! left, the CD as a bar, and thick lines joining groups of algorithms
//! whose ranks differ by less than the CD), and boxplots per problem (box:
//! quartiles; line: median; whiskers: the most extreme values within 1.5
//! IQR of the box; dots: values beyond).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::quantile;
use super::report::Report;
use super::suite::{IndicatorTable, Suite};
use crate::run::plots::range;

type DrawResult<'a> = Result<(), Box<dyn std::error::Error + 'a>>;

fn fail(path: &Path) -> impl Fn(Box<dyn std::error::Error + '_>) -> String + '_ {
    move |e| format!("{}: cannot draw: {e}", path.display())
}

/// The colour of an algorithm (as the other comparison figures; others grey).
fn colour(algorithm: &str) -> RGBColor {
    match algorithm {
        "ga" => RGBColor(31, 119, 180),
        "moga" => RGBColor(214, 39, 40),
        "pymoo-nsga2" => RGBColor(255, 127, 14),
        "nsga2" => RGBColor(44, 160, 44),
        _ => RGBColor(100, 100, 100),
    }
}

/// Maximal groups (first and last index into `sorted` ranks, ascending) of
/// consecutive algorithms whose ranks differ by less than `cd`, of two or more.
pub(super) fn cliques(sorted: &[f64], cd: f64) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for i in 0..sorted.len() {
        let mut j = i;
        while j + 1 < sorted.len() && sorted[j + 1] - sorted[i] < cd {
            j += 1;
        }
        if j > i && out.last().is_none_or(|&(_, last)| j > last) {
            out.push((i, j));
        }
    }
    out
}

/// The CD diagram of `table` (which has a Friedman test and a CD).
pub(super) fn cd_svg(path: &Path, suite: &Suite, table: &IndicatorTable) -> Result<(), String> {
    let (Some(f), Some(cd)) = (&table.friedman, table.nemenyi_cd) else {
        return Err(format!("{}: no Friedman test to draw", path.display()));
    };
    let k = f.k;
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| f.average_ranks[a].total_cmp(&f.average_ranks[b]));
    let sorted: Vec<f64> = order.iter().map(|&i| f.average_ranks[i]).collect();
    let groups = cliques(&sorted, cd);
    // Room for the longest label at either side (about 8 px a character at 14 px).
    let longest = (0..k)
        .map(|i| format!("{} ({:.2})", suite.algorithms[i], f.average_ranks[i]).len())
        .max()
        .unwrap_or(0) as i32;
    let left = 150i32.max(50 + 8 * longest);
    let (right, axis_y) = (left + 500, 90i32);
    let width = right + 46 + 8 * longest;
    let height = axis_y + 40 + 14 * groups.len() as i32 + 28 * k.div_ceil(2) as i32 + 30;
    let x_of =
        |rank: f64| left + ((rank - 1.0) / (k as f64 - 1.0) * f64::from(right - left)) as i32;
    let root = SVGBackend::new(path, (width as u32, height as u32)).into_drawing_area();
    let draw = || -> DrawResult<'_> {
        root.fill(&WHITE)?;
        let font = ("sans-serif", 14).into_font();
        let small = ("sans-serif", 12).into_font();
        root.draw(&Text::new(
            format!(
                "{}: Friedman average ranks over {} problems; Nemenyi CD = {cd:.3} (alpha {})",
                table.label, f.n, suite.alpha
            ),
            (20, 12),
            font.clone(),
        ))?;
        // The axis with a tick per rank.
        root.draw(&PathElement::new([(left, axis_y), (right, axis_y)], BLACK))?;
        for r in 1..=k {
            let x = x_of(r as f64);
            root.draw(&PathElement::new([(x, axis_y), (x, axis_y - 6)], BLACK))?;
            root.draw(&Text::new(
                r.to_string(),
                (x - 4, axis_y - 22),
                small.clone(),
            ))?;
        }
        // The CD bar, from rank 1.
        let cd_end = x_of(1.0 + cd).min(right + 100);
        root.draw(&PathElement::new(
            [(x_of(1.0), 45), (cd_end, 45)],
            BLACK.stroke_width(2),
        ))?;
        for x in [x_of(1.0), cd_end] {
            root.draw(&PathElement::new([(x, 40), (x, 50)], BLACK))?;
        }
        root.draw(&Text::new(
            format!("CD = {cd:.3}"),
            (cd_end + 8, 38),
            small.clone(),
        ))?;
        // Groups not significantly different: thick lines under the axis.
        for (g, &(i, j)) in groups.iter().enumerate() {
            let y = axis_y + 12 + 14 * g as i32;
            root.draw(&PathElement::new(
                [(x_of(sorted[i]) - 4, y), (x_of(sorted[j]) + 4, y)],
                BLACK.stroke_width(4),
            ))?;
        }
        // Every algorithm: a line from its rank down to its label, the
        // better half to the left, the rest to the right.
        let top = axis_y + 24 + 14 * groups.len() as i32;
        let half = k.div_ceil(2);
        for (pos, &i) in order.iter().enumerate() {
            let name = &suite.algorithms[i];
            let x = x_of(f.average_ranks[i]);
            let c = colour(name);
            let (y, end, label_x) = if pos < half {
                let y = top + 28 * pos as i32;
                (y, left - 30, left - 36 - 8 * longest)
            } else {
                let y = top + 28 * (k - 1 - pos) as i32;
                (y, right + 30, right + 36)
            };
            root.draw(&PathElement::new(
                [(x, axis_y), (x, y), (end, y)],
                c.stroke_width(2),
            ))?;
            let label = format!("{name} ({:.2})", f.average_ranks[i]);
            root.draw(&Text::new(label, (label_x, y - 7), font.color(&c)))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(fail(path))
}

/// A tick label: 3 decimals between 0.01 and 1000, else scientific.
fn axis_number(v: f64) -> String {
    if v == 0.0 || (0.01..1000.0).contains(&v.abs()) {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}

/// The values, quartiles, whiskers and outliers of one box.
struct BoxStats {
    q1: f64,
    median: f64,
    q3: f64,
    low: f64,
    high: f64,
    outliers: Vec<f64>,
}

impl BoxStats {
    fn of(values: &[f64]) -> Option<BoxStats> {
        if values.is_empty() {
            return None;
        }
        let (q1, median, q3) = (
            quantile(values, 0.25),
            quantile(values, 0.5),
            quantile(values, 0.75),
        );
        let (lo_fence, hi_fence) = (q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1));
        let inside = values
            .iter()
            .copied()
            .filter(|v| *v >= lo_fence && *v <= hi_fence);
        let low = inside.clone().fold(f64::INFINITY, f64::min);
        let high = inside.fold(f64::NEG_INFINITY, f64::max);
        let outliers = values
            .iter()
            .copied()
            .filter(|v| *v < lo_fence || *v > hi_fence)
            .collect();
        Some(BoxStats {
            q1,
            median,
            q3,
            low,
            high,
            outliers,
        })
    }
}

/// One panel: a box per algorithm for one problem.
fn boxplot_panel<'a>(
    area: &DrawingArea<SVGBackend<'a>, Shift>,
    root: &DrawingArea<SVGBackend<'a>, Shift>,
    problem: &str,
    algorithms: &[String],
    samples: &[Vec<f64>],
    label: &str,
) -> DrawResult<'a> {
    let k = algorithms.len() as f64;
    let (y0, y1) = range(samples.iter().flatten().copied());
    let mut chart = ChartBuilder::on(area)
        .caption(problem, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..k, y0..y1)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc(label)
        .y_label_formatter(&|v| axis_number(*v))
        .draw()?;
    for (i, (name, values)) in algorithms.iter().zip(samples).enumerate() {
        let c = colour(name);
        let centre = i as f64 + 0.5;
        let (a, b) = (centre - 0.25, centre + 0.25);
        if let Some(s) = BoxStats::of(values) {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, s.q1), (b, s.q3)],
                c.mix(0.25).filled(),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, s.q1), (b, s.q3)],
                c.stroke_width(1),
            )))?;
            let line = |pts: Vec<(f64, f64)>, w: u32| PathElement::new(pts, c.stroke_width(w));
            chart.draw_series([
                line(vec![(a, s.median), (b, s.median)], 3),
                line(vec![(centre, s.q3), (centre, s.high)], 1),
                line(vec![(centre, s.q1), (centre, s.low)], 1),
                line(vec![(centre - 0.1, s.high), (centre + 0.1, s.high)], 1),
                line(vec![(centre - 0.1, s.low), (centre + 0.1, s.low)], 1),
            ])?;
            chart.draw_series(
                s.outliers
                    .iter()
                    .map(|&v| Circle::new((centre, v), 3, c.stroke_width(1))),
            )?;
        }
        // The algorithm's name and its count under its box, centred, in the
        // whole figure's pixels.
        let (px, py) = chart.backend_coord(&(centre, y0));
        let style = ("sans-serif", 13)
            .into_font()
            .color(&c)
            .pos(Pos::new(HPos::Center, VPos::Top));
        root.draw(&Text::new(name.to_string(), (px, py + 6), style.clone()))?;
        root.draw(&Text::new(
            format!("n={}", values.len()),
            (px, py + 21),
            style,
        ))?;
    }
    Ok(())
}

/// Boxplots of `table`'s indicator, a panel per problem (three per row).
pub(super) fn boxplots_svg(
    path: &Path,
    suite: &Suite,
    reports: &[Report],
    table: &IndicatorTable,
) -> Result<(), String> {
    let n = reports.len().max(1);
    let columns = n.min(3);
    let rows = n.div_ceil(columns);
    let root = SVGBackend::new(path, (380 * columns as u32, 320 * rows as u32)).into_drawing_area();
    let draw = || -> DrawResult<'_> {
        root.fill(&WHITE)?;
        let panels = root.split_evenly((rows, columns));
        for (report, area) in reports.iter().zip(&panels) {
            let samples: Vec<Vec<f64>> = suite
                .algorithms
                .iter()
                .map(|a| {
                    report
                        .runs
                        .iter()
                        .filter(|r| r.algorithm == *a)
                        .filter_map(|r| r.values.get(&table.name).copied())
                        .filter(|v| v.is_finite())
                        .collect()
                })
                .collect();
            boxplot_panel(
                area,
                &root,
                &report.task,
                &suite.algorithms,
                &samples,
                &table.label,
            )?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(fail(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cliques_are_maximal_runs_within_the_cd() {
        // Demšar's ranks with CD 1.25: all four within 1.179 of each other
        // (Nemenyi finds no difference there).
        let sorted = [1.964, 2.000, 2.893, 3.143];
        assert_eq!(cliques(&sorted, 1.25), vec![(0, 3)]);
        assert_eq!(cliques(&sorted, 0.95), vec![(0, 2), (2, 3)]);
        assert_eq!(cliques(&sorted, 0.5), vec![(0, 1), (2, 3)]);
        assert!(cliques(&[1.0, 3.0], 1.0).is_empty());
    }
}
