//! Plots of a run: top view of the paths over the terrain, speed, roll and pitch, and
//! wheel loads against time, as PNG (bitmap backend) or SVG; text is laid out with the
//! DejaVu Sans font embedded in the binary (crate `dejavu`), so no system font or
//! fontconfig is needed on a fresh machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use rollcage_scenario::run::RunResult;
use rollcage_scenario::Prepared;

const COLOURS: [RGBColor; 6] = [
    RGBColor(220, 40, 40),
    RGBColor(30, 90, 220),
    RGBColor(20, 150, 60),
    RGBColor(200, 120, 0),
    RGBColor(140, 50, 170),
    RGBColor(0, 150, 160),
];

/// Colour of car `i`: the six above, then hues stepped by the golden angle (successive
/// cars far apart in hue) at three lightness levels taken in turn, so cars whose golden-
/// angle hues nearly coincide (indices a Fibonacci number apart) differ in lightness.
/// Beyond a few dozen cars, colours are distinct but no longer easy to tell apart.
fn colour(i: usize) -> RGBColor {
    if let Some(&c) = COLOURS.get(i) {
        return c;
    }
    let hue = (i as f64 * 0.618_033_988_749_895).fract();
    let lightness = [0.38, 0.50, 0.62][i % 3];
    hsl_to_rgb(hue, 0.70, lightness)
}

/// HSL (each in [0, 1]) to 8-bit RGB.
fn hsl_to_rgb(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to8 = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(to8(r), to8(g), to8(b))
}

/// Registers the embedded font for the bitmap backend (once; later calls are harmless).
fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the embedded font could not be loaded".to_string())
}

/// Writes the plot to `path`; the extension (`.png` or `.svg`) picks the backend.
pub fn plot(path: &std::path::Path, p: &Prepared, r: &RunResult) -> Result<(), String> {
    let size = (1400, 1000);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    // Both backends lay text out with the font's metrics, so register it for both.
    register_font()?;
    match ext.as_str() {
        "svg" => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(&root, p, r)?;
            root.present().map_err(|e| e.to_string())
        }
        "png" => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, p, r)?;
            root.present().map_err(|e| e.to_string())
        }
        _ => Err(format!(
            "{}: the plot's extension must be .png or .svg",
            path.display()
        )),
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &Prepared,
    r: &RunResult,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let title = format!("rollcage: {}", p.scenario.name);
    let root = root.titled(&title, ("sans-serif", 26)).map_err(e)?;
    let panels = root.split_evenly((2, 2));
    top_view(&panels[0], p, r).map_err(e)?;
    let t_end = p.steps as f64 * p.scenario.dt;
    series(
        &panels[1],
        "speed (m/s)",
        t_end,
        r.vehicles
            .iter()
            .enumerate()
            .map(|(i, v)| {
                (
                    v.name.clone(),
                    colour(i),
                    v.samples.iter().map(|s| (s.t, s.state.speed())).collect(),
                )
            })
            .collect(),
    )
    .map_err(e)?;
    let mut angles = Vec::new();
    for (i, v) in r.vehicles.iter().enumerate() {
        let ypr: Vec<(f64, f64, f64)> = v
            .samples
            .iter()
            .map(|s| {
                let (_, pitch, roll) = s.state.yaw_pitch_roll();
                (s.t, roll.to_degrees(), pitch.to_degrees())
            })
            .collect();
        angles.push((
            format!("{} roll", v.name),
            colour(i),
            ypr.iter().map(|a| (a.0, a.1)).collect(),
        ));
        angles.push((
            format!("{} pitch", v.name),
            lighter(colour(i)),
            ypr.iter().map(|a| (a.0, a.2)).collect(),
        ));
    }
    series(&panels[2], "roll and pitch (deg)", t_end, angles).map_err(e)?;
    let mut loads = Vec::new();
    for (i, v) in r.vehicles.iter().enumerate().take(2) {
        for (k, wn) in ["FL", "FR", "RL", "RR"].iter().enumerate() {
            let c = COLOURS[(i * 4 + k) % COLOURS.len()];
            loads.push((
                format!("{} {wn}", v.name),
                c,
                v.samples
                    .iter()
                    .map(|s| (s.t, s.state.wheels[k].load / 1000.0))
                    .collect(),
            ));
        }
    }
    series(&panels[3], "wheel loads (kN)", t_end, loads).map_err(e)?;
    Ok(())
}

/// A lighter, opaque shade of `c` (blended halfway to white).
fn lighter(c: RGBColor) -> RGBColor {
    let f = |v: u8| ((v as u16 + 255) / 2) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

type Series = (String, RGBColor, Vec<(f64, f64)>);

fn series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    t_end: f64,
    lines: Vec<Series>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, _, pts) in &lines {
        for &(_, y) in pts {
            if y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.5);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_end.max(1e-3), (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (name, c, pts) in lines {
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

fn top_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared,
    r: &RunResult,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Square window around every path, at least 40 m across.
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for v in &r.vehicles {
        for s in &v.samples {
            let q = s.state.position_w;
            if q.x.is_finite() && q.y.is_finite() {
                x0 = x0.min(q.x);
                x1 = x1.max(q.x);
                y0 = y0.min(q.y);
                y1 = y1.max(q.y);
            }
        }
    }
    if x0 > x1 {
        (x0, y0, x1, y1) = (-20.0, -20.0, 20.0, 20.0);
    }
    let half = (0.5 * (x1 - x0).max(y1 - y0) * 1.15).max(20.0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "top view (m): height shaded, low friction blue",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()?;
    let n = 100;
    let cell = (x1 - x0) / n as f64;
    let mut heights = vec![f64::NAN; n * n];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (x0 + (i as f64 + 0.5) * cell, y0 + (j as f64 + 0.5) * cell);
            if let Some(s) = p.terrain.sample(x, y) {
                heights[j * n + i] = s.height;
            }
        }
    }
    let (lo, hi) = heights
        .iter()
        .filter(|h| h.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &h| {
            (a.0.min(h), a.1.max(h))
        });
    let span = (hi - lo).max(1e-6);
    let mut cells = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (x0 + i as f64 * cell, y0 + j as f64 * cell);
            let h = heights[j * n + i];
            let col = if h.is_finite() {
                let u = if hi > lo { (h - lo) / span } else { 0.5 };
                let f = p.terrain.ground_friction_at(x + 0.5 * cell, y + 0.5 * cell);
                let g = (150.0 + 90.0 * u) as u8;
                if f < 0.5 {
                    RGBColor(g / 2 + 40, g / 2 + 60, 235)
                } else {
                    RGBColor(g - 20, g, g - 40)
                }
            } else {
                RGBColor(255, 255, 255)
            };
            cells.push(Rectangle::new([(x, y), (x + cell, y + cell)], col.filled()));
        }
    }
    chart.draw_series(cells)?;
    for prim in p.terrain.primitives() {
        let (a, b) = prim.bounds();
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a.x, a.y), (b.x, b.y)],
            BLACK.stroke_width(1),
        )))?;
    }
    for (i, v) in r.vehicles.iter().enumerate() {
        let c = colour(i);
        let pts: Vec<(f64, f64)> = v
            .samples
            .iter()
            .map(|s| (s.state.position_w.x, s.state.position_w.y))
            .collect();
        if let Some(&first) = pts.first() {
            chart.draw_series(std::iter::once(Circle::new(first, 4, c.filled())))?;
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
            .label(v.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_hundred_cars_get_distinct_colours() {
        let cs: Vec<RGBColor> = (0..100).map(colour).collect();
        for i in 0..cs.len() {
            for j in 0..i {
                let (a, b) = (cs[i], cs[j]);
                let d = (a.0 as i32 - b.0 as i32).abs()
                    + (a.1 as i32 - b.1 as i32).abs()
                    + (a.2 as i32 - b.2 as i32).abs();
                assert!(d >= 6, "cars {j} and {i}: {b:?} vs {a:?}");
            }
        }
    }

    #[test]
    fn hsl_primaries_convert_exactly() {
        assert_eq!(hsl_to_rgb(0.0, 1.0, 0.5), RGBColor(255, 0, 0));
        assert_eq!(hsl_to_rgb(1.0 / 3.0, 1.0, 0.5), RGBColor(0, 255, 0));
        assert_eq!(hsl_to_rgb(2.0 / 3.0, 1.0, 0.5), RGBColor(0, 0, 255));
    }
}
