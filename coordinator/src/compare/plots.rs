//! The comparison's figures (SVG, plotters): the paper's Fig. 21 (every
//! algorithm's results in the plane of the two objectives: the GA's best
//! individual per generation as "x", the Pareto fronts of MOGA and NSGA-II
//! as "+" and "o", the second objective's reference such as V_limit
//! drawn where it defines a hypervolume), Fig. 17 over seeds (the best individual's fitness and objectives
//! per generation, median and interquartile band) and the hypervolume
//! against evaluations (median and band, at equal evaluation counts).

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;

use super::measures::{self, GenerationBest};
use super::runs::ComparedRun;
use super::stats::Spread;
use crate::run::plots::range;

type DrawResult<'a> = Result<(), Box<dyn std::error::Error + 'a>>;

/// The colour of an algorithm in every figure.
fn colour(algorithm: &str) -> RGBColor {
    match algorithm {
        "ga" => RGBColor(31, 119, 180),
        "moga" => RGBColor(214, 39, 40),
        "pymoo-nsga2" => RGBColor(255, 127, 14),
        _ => RGBColor(44, 160, 44),
    }
}

fn fail(path: &Path) -> impl Fn(Box<dyn std::error::Error + '_>) -> String + '_ {
    move |e| format!("{}: cannot draw: {e}", path.display())
}

/// The points Fig. 21 shows for `run`: the GA's best per generation, the
/// others' non-dominated set.
pub fn plane_points(run: &ComparedRun, upto: usize) -> Vec<Vec<f64>> {
    if run.algorithm() == "ga" {
        measures::best_per_generation_of(run)
            .into_iter()
            .map(|b| b.objectives)
            .collect()
    } else {
        measures::nondominated(run, upto)
    }
}

/// An algorithm's marker in Fig. 21's legend, as one polyline (pixels
/// around the legend's point): "x" for the GA, "+" for MOGA, an octagon
/// for the others.
fn legend_marker(algorithm: &str) -> Vec<(i32, i32)> {
    match algorithm {
        "ga" => vec![(-4, -4), (4, 4), (0, 0), (-4, 4), (4, -4)],
        "moga" => vec![(-5, 0), (5, 0), (0, 0), (0, -5), (0, 5)],
        _ => (0..=8)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::FRAC_PI_4;
                (
                    (4.0 * a.cos()).round() as i32,
                    (4.0 * a.sin()).round() as i32,
                )
            })
            .collect(),
    }
}

/// What Fig. 21 shows of each algorithm present, as its title says.
fn plane_caption(algorithms: &[String]) -> String {
    algorithms
        .iter()
        .map(|a| match a.as_str() {
            "ga" => "GA best per generation (x)".to_string(),
            "moga" => "MOGA Pareto front (+)".to_string(),
            other => format!("{} Pareto front (o)", other.to_uppercase()),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Fig. 21: every run's points in the plane of the first two objectives.
pub(super) fn objectives_svg(
    path: &Path,
    runs: &[ComparedRun],
    algorithms: &[String],
    upto: usize,
) -> Result<(), String> {
    let problem = &runs[0].description;
    let (first, second) = (&problem.objectives[0], &problem.objectives[1]);
    let points: Vec<(String, Vec<Vec<f64>>)> = runs
        .iter()
        .map(|r| (r.algorithm().to_string(), plane_points(r, upto)))
        .collect();
    let (x0, x1) = range(points.iter().flat_map(|p| p.1.iter().map(|v| v[0])));
    let (y0, y1) = range(
        points
            .iter()
            .flat_map(|p| p.1.iter().map(|v| v[1]))
            .chain(problem.has_hypervolume.then_some(second.reference)),
    );
    let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
    let draw = || -> DrawResult<'_> {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: {}, all seeds", problem.name, plane_caption(algorithms)),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(first.name.as_str())
            .y_desc(second.name.as_str())
            .draw()?;
        // The second objective's reference (the kick's V_limit), where it
        // means something: for tasks whose reference defines a hypervolume.
        if problem.has_hypervolume {
            let reference = if problem.name == "kick" {
                format!("V_limit = {} m/s", second.reference)
            } else {
                format!("{} reference {}", second.name, second.reference)
            };
            chart
                .draw_series(LineSeries::new(
                    [(x0, second.reference), (x1, second.reference)],
                    BLACK.mix(0.6).stroke_width(2),
                ))?
                .label(reference)
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.6)));
        }
        for algorithm in algorithms {
            let c = colour(algorithm);
            let mine: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.0 == *algorithm)
                .flat_map(|p| p.1.iter().map(|v| (v[0], v[1])))
                .collect();
            let style = c.stroke_width(2);
            let series = match algorithm.as_str() {
                "ga" => chart.draw_series(mine.iter().map(|&p| Cross::new(p, 4, style))),
                "moga" => chart.draw_series(mine.iter().map(|&p| {
                    EmptyElement::at(p)
                        + PathElement::new([(-5, 0), (5, 0)], style)
                        + PathElement::new([(0, -5), (0, 5)], style)
                })),
                _ => chart.draw_series(mine.iter().map(|&p| Circle::new(p, 4, style))),
            }?;
            let marker = legend_marker(algorithm);
            series.label(algorithm.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x + 10, y)) + PathElement::new(marker.clone(), c.stroke_width(2))
            });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(fail(path))
}

/// For `algorithm`, the spread over its seeds (runs[i] for the runs of
/// `algorithm`, `series(i)` their points) at each x where every seed has a value.
fn spreads_by_x(
    runs: &[ComparedRun],
    algorithm: &str,
    series: impl Fn(usize) -> Vec<(f64, f64)>,
) -> Vec<(f64, Spread)> {
    let mine: Vec<usize> = (0..runs.len())
        .filter(|&i| runs[i].algorithm() == algorithm)
        .collect();
    let mut at: BTreeMap<u64, (f64, Vec<f64>)> = BTreeMap::new();
    for &i in &mine {
        for (x, v) in series(i) {
            if v.is_finite() {
                at.entry(x.to_bits()).or_insert((x, Vec::new())).1.push(v);
            }
        }
    }
    let mut out: Vec<(f64, Spread)> = at
        .into_values()
        .filter(|(_, vs)| vs.len() == mine.len())
        .map(|(x, vs)| (x, Spread::of(&vs)))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// One panel: per algorithm its median line and interquartile band.
fn band_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x_desc: &str,
    bands: &[(String, Vec<(f64, Spread)>)],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = range(bands.iter().flat_map(|b| b.1.iter().map(|p| p.0)));
    let (y0, y1) = range(
        bands
            .iter()
            .flat_map(|b| b.1.iter().flat_map(|p| [p.1.q1, p.1.q3, p.1.median])),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(65)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .draw()?;
    for (algorithm, points) in bands {
        let c = colour(algorithm);
        let band: Vec<(f64, f64)> = points
            .iter()
            .map(|p| (p.0, p.1.q1))
            .chain(points.iter().rev().map(|p| (p.0, p.1.q3)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.2).filled())))?;
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1.median)),
                c.stroke_width(2),
            ))?
            .label(algorithm.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// One panel of Fig. 17: its caption and the value it shows of a generation's best.
type Panel = (String, Box<dyn Fn(&GenerationBest) -> f64>);

/// What Fig. 17 shows per panel: the fitness (if the task has one) and each objective.
fn progress_panels(runs: &[ComparedRun]) -> Vec<Panel> {
    let problem = &runs[0].description;
    let mut panels: Vec<Panel> = Vec::new();
    let of_best = problem.fitness.is_some();
    if of_best {
        panels.push(("best fitness".into(), Box::new(|b| b.fitness)));
    }
    for (k, o) in problem.objectives.iter().enumerate() {
        let what = if of_best {
            format!("{} of the best individual", o.name)
        } else {
            format!("best {} so far", o.name)
        };
        panels.push((what, Box::new(move |b| b.objectives[k])));
    }
    panels
}

/// Fig. 17 over seeds: per generation, the best individual's fitness and
/// objectives, median and interquartile band per algorithm.
pub(super) fn progress_svg(
    path: &Path,
    runs: &[ComparedRun],
    algorithms: &[String],
) -> Result<(), String> {
    let panels = progress_panels(runs);
    let best: Vec<Vec<GenerationBest>> =
        runs.iter().map(measures::best_per_generation_of).collect();
    let root = SVGBackend::new(path, (800, 300 * panels.len() as u32)).into_drawing_area();
    let draw = || -> DrawResult<'_> {
        root.fill(&WHITE)?;
        for ((caption, value), area) in panels.iter().zip(root.split_evenly((panels.len(), 1))) {
            let bands: Vec<(String, Vec<(f64, Spread)>)> = algorithms
                .iter()
                .map(|a| {
                    let spreads = spreads_by_x(runs, a, |i| {
                        best[i]
                            .iter()
                            .map(|b| (b.generation as f64, value(b)))
                            .collect()
                    });
                    (a.clone(), spreads)
                })
                .collect();
            band_panel(
                &area,
                &format!("{caption} (median, interquartile band over seeds)"),
                "generation",
                &bands,
            )
            .map_err(|e| e.to_string())?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(fail(path))
}

/// The evaluation counts at which the hypervolume is plotted: up to 50, evenly to `upto`.
pub fn hypervolume_counts(upto: usize) -> Vec<usize> {
    let k = upto.min(50);
    (1..=k).map(|i| (i * upto).div_ceil(k)).collect()
}

/// The whole-run archive's hypervolume against evaluations, median and band per algorithm.
pub(super) fn hypervolume_svg(
    path: &Path,
    runs: &[ComparedRun],
    algorithms: &[String],
    upto: usize,
) -> Result<(), String> {
    let counts = hypervolume_counts(upto);
    let bands: Vec<(String, Vec<(f64, Spread)>)> = algorithms
        .iter()
        .map(|a| {
            let spreads = spreads_by_x(runs, a, |i| {
                counts
                    .iter()
                    .map(|&n| (n as f64, measures::hypervolume(&runs[i], n)))
                    .collect()
            });
            (a.clone(), spreads)
        })
        .collect();
    let root = SVGBackend::new(path, (800, 450)).into_drawing_area();
    let draw = || -> DrawResult<'_> {
        root.fill(&WHITE)?;
        band_panel(
            &root,
            &format!(
                "{}: hypervolume of all evaluations so far (median, interquartile band over seeds)",
                runs[0].description.name
            ),
            "evaluations",
            &bands,
        )
        .map_err(|e| e.to_string())?;
        root.present()?;
        Ok(())
    };
    draw().map_err(fail(path))
}
