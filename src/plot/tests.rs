//! The charts read back from their SVG: every `<text>` element sorted by what it is (tick
//! label, axis title, legend entry, text inside the plot), each checked, and none left over
//! (a caption, a stray label or a missing title fails).

use super::*;
use crate::allan::{allan_deviation, AllanOptions, Kind};

/// A `<text>` element: where plotters anchored it and what it says.
#[derive(Debug, Clone)]
struct Label {
    x: f64,
    y: f64,
    anchor: String,
    dy: String,
    rotated: bool,
    /// `font-size`, px.
    size: f64,
    text: String,
}

/// `name="…"` of a tag's attributes.
fn attribute<'s>(tag: &'s str, name: &str) -> Option<&'s str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = start + tag[start..].find('"')?;
    Some(&tag[start..end])
}

fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// Every `<text …>…</text>` of `svg`, in document order.
fn labels(svg: &str) -> Vec<Label> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(open) = rest.find("<text") {
        rest = &rest[open..];
        let tag_end = rest.find('>').expect("an unclosed <text> tag");
        let close = rest.find("</text>").expect("a <text> without </text>");
        let (tag, body) = (&rest[..tag_end], &rest[tag_end + 1..close]);
        let number = |name| {
            attribute(tag, name)
                .unwrap_or_else(|| panic!("<text> without {name}: {tag}"))
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("<text> {name}: {e} in {tag}"))
        };
        out.push(Label {
            x: number("x"),
            y: number("y"),
            anchor: attribute(tag, "text-anchor").unwrap_or("").to_string(),
            dy: attribute(tag, "dy").unwrap_or("").to_string(),
            rotated: attribute(tag, "transform").is_some_and(|t| t.starts_with("rotate(270")),
            size: number("font-size"),
            text: unescape(body.trim()),
        });
        rest = &rest[close + "</text>".len()..];
    }
    out
}

/// The text of a chart by role. plotters 0.3 writes a y tick label right-aligned left of its
/// tick, an x tick label centred and hanging below its tick (`dy="0.76em"`), the x title
/// centred above the bottom margin (`dy="-0.5ex"`), the y title rotated, a legend entry
/// left-aligned after its mark, and centred text inside the plot at its middle (`dy="0.5ex"`).
#[derive(Debug, Default)]
struct ChartText {
    /// (position along the axis in px, value), in document order.
    x_ticks: Vec<(f64, f64)>,
    y_ticks: Vec<(f64, f64)>,
    x_title: Vec<String>,
    y_title: Vec<String>,
    legend: Vec<String>,
    inside: Vec<Label>,
}

fn tick_value(label: &Label) -> f64 {
    label
        .text
        .parse()
        .unwrap_or_else(|_| panic!("tick label {:?} is not a number", label.text))
}

fn chart_text(svg: &str) -> ChartText {
    assert!(
        svg.starts_with("<svg"),
        "not an SVG: {}",
        &svg[..svg.len().min(40)]
    );
    let all = labels(svg);
    let mut t = ChartText::default();
    let (mut x_row, mut y_column) = (Vec::new(), Vec::new());
    for l in &all {
        match (l.rotated, l.anchor.as_str(), l.dy.as_str()) {
            (true, _, _) => t.y_title.push(l.text.clone()),
            (false, "end", "0.5ex") => {
                y_column.push(l.x);
                t.y_ticks.push((l.y, tick_value(l)));
            }
            (false, "middle", "0.76em") => {
                x_row.push(l.y);
                t.x_ticks.push((l.x, tick_value(l)));
            }
            (false, "middle", "-0.5ex") => t.x_title.push(l.text.clone()),
            (false, "middle", "0.5ex") => t.inside.push(l.clone()),
            (false, "start", _) => t.legend.push(l.text.clone()),
            _ => panic!("a text of no known role: {l:?}"),
        }
    }
    // The x tick labels are one row under the plot, the y tick labels one column left of it:
    // text of the same style anywhere else (a caption, say) fails here.
    assert!(
        x_row.windows(2).all(|w| w[0] == w[1]),
        "x ticks at heights {x_row:?}"
    );
    assert!(
        y_column.windows(2).all(|w| w[0] == w[1]),
        "y ticks at {y_column:?}"
    );
    let lowest_y_tick = t.y_ticks.iter().map(|t| t.0).fold(f64::MIN, f64::max);
    let leftmost_x_tick = t.x_ticks.iter().map(|t| t.0).fold(f64::MAX, f64::min);
    assert!(
        x_row.iter().all(|&y| y > lowest_y_tick),
        "x ticks above the y axis' foot"
    );
    assert!(
        y_column.iter().all(|&x| x < leftmost_x_tick),
        "y ticks right of the x axis' start"
    );
    t
}

/// The ticks of one axis: at least `min_count`, their values increasing along the axis
/// (`upward`: y, where SVG positions decrease), placed linearly in the value (in log10 of it
/// when `log`) to within a pixel's rounding; all inside `lo..hi` and spanning at least half of it
/// (its logarithm when `log`). Returns the values.
fn check_ticks(
    ticks: &[(f64, f64)],
    min_count: usize,
    upward: bool,
    log: bool,
    lo: f64,
    hi: f64,
) -> Vec<f64> {
    assert!(
        ticks.len() >= min_count,
        "{} ticks, at least {min_count} expected: {ticks:?}",
        ticks.len()
    );
    let mut ticks = ticks.to_vec();
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    if upward {
        ticks.reverse();
    }
    let scale = |v: f64| if log { v.log10() } else { v };
    let values: Vec<f64> = ticks.iter().map(|t| t.1).collect();
    assert!(
        values.windows(2).all(|w| w[0] < w[1]),
        "tick values not increasing along the axis: {values:?}"
    );
    let (first, last) = (ticks[0], ticks[ticks.len() - 1]);
    let px_per_unit = (last.0 - first.0) / (scale(last.1) - scale(first.1));
    for &(at, v) in &ticks {
        let want = first.0 + (scale(v) - scale(first.1)) * px_per_unit;
        assert!(
            (at - want).abs() <= 1.5,
            "tick {v} at {at} px, {want:.1} expected from the others"
        );
    }
    assert!(
        lo <= values[0] && values[values.len() - 1] <= hi,
        "ticks {values:?} outside {lo}..{hi}"
    );
    let span = scale(values[values.len() - 1]) - scale(values[0]);
    assert!(
        span >= 0.5 * (scale(hi) - scale(lo)),
        "ticks {values:?} cover too little of {lo}..{hi}"
    );
    values
}

/// `v` is a power of ten.
fn decade(v: f64) -> bool {
    (v.log10() - v.log10().round()).abs() < 1e-9
}

#[test]
fn time_plot_has_numbered_axes_titles_and_legend() {
    let y: Vec<f64> = (0..2000).map(|k| (k as f64 * 0.05).sin()).collect();
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.1).collect();
    let lines = [
        Line {
            name: "signal",
            x: &t,
            y: &y,
        },
        Line {
            name: "exact",
            x: &t,
            y: &y,
        },
    ];
    let s = svg(640, 300, |root| {
        draw_lines(root, &lines, "t (s)", "rate (°/h)")
    })
    .unwrap();
    assert!(s.contains("polyline"));
    let text = chart_text(&s);
    check_ticks(&text.x_ticks, 4, false, false, -10.0, 210.0);
    check_ticks(&text.y_ticks, 4, true, false, -1.1, 1.1);
    assert_eq!(text.x_title, ["t (s)"]);
    assert_eq!(text.y_title, ["rate (°/h)"]);
    assert_eq!(text.legend, ["signal", "exact"]);
    assert!(text.inside.is_empty(), "{:?}", text.inside);

    // One line: no legend.
    let s = svg(640, 300, |root| {
        draw_lines(root, &lines[..1], "t (s)", "rate (°/h)")
    })
    .unwrap();
    let text = chart_text(&s);
    assert!(text.legend.is_empty(), "{:?}", text.legend);
    assert_eq!(text.x_title, ["t (s)"]);
}

#[test]
fn correlogram_has_numbered_axes_and_titles() {
    let y: Vec<f64> = (0..2000).map(|k| (k as f64 * 0.05).sin()).collect();
    let c = crate::stats::acf(&y, 20).unwrap();
    let s = svg(400, 250, |root| {
        draw_correlogram(root, &c.values, &c.band, "ACF")
    })
    .unwrap();
    let text = chart_text(&s);
    let top = 1.1
        * c.values[1..]
            .iter()
            .chain(&c.band)
            .fold(0.1f64, |m, v| m.max(v.abs()));
    let lags = check_ticks(&text.x_ticks, 4, false, false, 0.0, 20.5);
    assert!(lags.iter().all(|v| v.fract() == 0.0), "lags {lags:?}");
    let values = check_ticks(&text.y_ticks, 4, true, false, -top, top);
    assert!(values.contains(&0.0), "no 0 on the ACF axis: {values:?}");
    assert_eq!(text.x_title, ["lag"]);
    assert_eq!(text.y_title, ["ACF"]);
    assert!(text.legend.is_empty() && text.inside.is_empty());
}

#[test]
fn allan_chart_has_decades_titles_and_legend() {
    let mut rng = crate::random::Rng::new(1);
    let w: Vec<f64> = (0..20_000).map(|_| rng.normal()).collect();
    let curve = allan_deviation(&w, &AllanOptions::new(10.0)).unwrap();
    let bare = AllanOptions {
        kind: Kind::Mdev,
        confidence: None,
        ..AllanOptions::new(10.0)
    };
    let mdev = allan_deviation(&w, &bare).unwrap();
    let lines = [
        AllanLine {
            name: "white",
            curve: &curve,
            fitted: Some(&curve.dev),
            dashed: false,
        },
        AllanLine {
            name: "mdev",
            curve: &mdev,
            fitted: None,
            dashed: false,
        },
    ];
    let s = svg(640, 400, |root| {
        draw_allan(root, &lines, "Allan deviation (°/h)")
    })
    .unwrap();
    let text = chart_text(&s);
    let (t0, t1) = (curve.tau[0], curve.tau[curve.tau.len() - 1]);
    let taus = check_ticks(&text.x_ticks, 3, false, true, t0 / 1.3, t1 * 1.3);
    let devs = curve
        .dev
        .iter()
        .chain(&curve.low)
        .chain(&curve.high)
        .chain(&mdev.dev);
    let (d0, d1) = devs.fold((f64::MAX, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let values = check_ticks(&text.y_ticks, 2, true, true, d0 / 1.5, d1 * 1.5);
    assert!(
        taus.iter().chain(&values).all(|v| decade(*v)),
        "{taus:?} {values:?}"
    );
    assert_eq!(text.x_title, ["τ (s)"]);
    assert_eq!(text.y_title, ["Allan deviation (°/h)"]);
    assert_eq!(text.legend, ["white", "mdev"]);
    assert!(text.inside.is_empty());

    // No curve: the frame alone, on the default decades.
    let s = svg(640, 400, |root| {
        draw_allan(root, &[], "Allan deviation (rad/s)")
    })
    .unwrap();
    let text = chart_text(&s);
    check_ticks(&text.x_ticks, 2, false, true, 0.1, 10.0);
    assert_eq!(text.y_title, ["Allan deviation (rad/s)"]);
    assert!(text.legend.is_empty());
}

#[test]
fn grid_labels_each_cell_and_its_orders() {
    let grid = vec![vec![Some(10.0), Some(8.0)], vec![Some(7.5), None]];
    let s = svg(300, 250, |root| draw_grid(root, &grid, (1, 0))).unwrap();
    let text = chart_text(&s);
    assert_eq!(
        text.x_ticks.iter().map(|t| t.1).collect::<Vec<_>>(),
        [0.0, 1.0]
    );
    assert_eq!(
        text.y_ticks.iter().map(|t| t.1).collect::<Vec<_>>(),
        [0.0, 1.0]
    );
    check_ticks(&text.x_ticks, 2, false, false, 0.0, 1.0);
    check_ticks(&text.y_ticks, 2, true, false, 0.0, 1.0);
    assert_eq!(text.x_title, ["q (MA order)"]);
    assert_eq!(text.y_title, ["p (AR order)"]);
    assert!(text.legend.is_empty());
    // Each cell's value sits under the tick of its q and beside the tick of its p.
    let cells: Vec<(String, f64, f64)> = text
        .inside
        .iter()
        .map(|l| (l.text.clone(), l.x, l.y))
        .collect();
    let (qx, py) = (|q: usize| text.x_ticks[q].0, |p: usize| text.y_ticks[p].0);
    assert_eq!(
        cells,
        [
            ("10.0".to_string(), qx(0), py(0)),
            ("8.0".to_string(), qx(1), py(0)),
            ("7.5".to_string(), qx(0), py(1)),
            ("failed".to_string(), qx(1), py(1)),
        ]
    );
}

#[test]
fn grid_cells_can_write_the_difference_from_the_lowest() {
    // The AIC grid of the MTi-G record's difference (20 000 values): four orders within 0.14,
    // which whole numbers write alike ("-149849"), and one failed cell.
    let grid = vec![
        vec![Some(-135846.692), Some(-149848.732), Some(-149848.779)],
        vec![Some(-141872.115), Some(-149848.821), None],
        vec![Some(-144170.134), Some(-149848.872), Some(-149846.946)],
    ];
    let labels = |cells| {
        let options = ChartOptions {
            cells,
            ..ChartOptions::default()
        };
        let s = grid_svg(&grid, (2, 1), &options).unwrap();
        let mut text: Vec<String> = check_legible(&s)
            .inside
            .into_iter()
            .map(|l| l.text)
            .collect();
        text.sort();
        text
    };
    let values = labels(GridCells::Value);
    assert_eq!(
        values.iter().filter(|t| *t == "-149849").count(),
        4,
        "{values:?}"
    );
    // The default is the value, as before the option.
    assert_eq!(values, {
        let s = grid_svg(&grid, (2, 1), &ChartOptions::default()).unwrap();
        let mut text: Vec<String> = chart_text(&s).inside.into_iter().map(|l| l.text).collect();
        text.sort();
        text
    });
    assert_eq!(
        labels(GridCells::Delta),
        ["+0.05", "+0.09", "+0.14", "+1.93", "+14002", "+5679", "+7977", "0", "failed"]
    );
    // The option reads as the page writes it.
    let read: ChartOptions = serde_json::from_str(r#"{"width":300,"cells":"delta"}"#).unwrap();
    assert_eq!(read.cells, GridCells::Delta);
    assert!(serde_json::from_str::<ChartOptions>(r#"{"cells":"deltas"}"#).is_err());
}

#[test]
fn decimation_keeps_every_excursion() {
    let mut x: Vec<f64> = (0..10_000).map(|k| (k as f64 * 0.01).sin()).collect();
    x[4321] = 50.0;
    x[8765] = -60.0;
    let (index, value) = decimate(&x, 100);
    assert!(value.len() <= 200);
    assert!(value.contains(&50.0) && value.contains(&-60.0));
    assert!(index.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(decimate(&x[..50], 100).1.len(), 50);
    // 2·columns would overflow a usize: every sample is kept, none lost to a wrapped bound.
    assert_eq!(decimate(&x[..50], usize::MAX), decimate(&x[..50], 100));
}

/// 1e7 samples on 900 columns: `c · len` passes 2^32 from column 430 on, where a 32-bit
/// product (usize on wasm32) wrapped. Each column's pair is checked against the minimum and
/// maximum of its run, the run's bounds computed in f64 (exact here).
#[test]
fn decimation_of_ten_million_samples() {
    const N: usize = 10_000_000;
    const COLUMNS: usize = 900;
    let mut x: Vec<f64> = (0..N).map(|k| ((k * 7919) % 1009) as f64).collect();
    x[4_800_000] = 1e6;
    x[N - 1] = -1e6;
    let (index, value) = decimate(&x, COLUMNS);
    assert_eq!((index.len(), value.len()), (2 * COLUMNS, 2 * COLUMNS));
    assert!(index.windows(2).all(|w| w[0] < w[1]));
    for c in 0..COLUMNS {
        let bound = |c: usize| (c as f64 * N as f64 / COLUMNS as f64).floor() as usize;
        let run = &x[bound(c)..bound(c + 1)];
        let lo = run.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = run.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let pair = [value[2 * c], value[2 * c + 1]];
        assert!(
            pair == [lo, hi] || pair == [hi, lo],
            "column {c}: {pair:?}, run {lo}..{hi}"
        );
        for i in [index[2 * c], index[2 * c + 1]] {
            assert!(
                (bound(c)..bound(c + 1)).contains(&(i as usize)),
                "column {c}: index {i}"
            );
        }
    }
    assert!(value.contains(&1e6) && value.contains(&-1e6));
    assert_eq!(index[2 * COLUMNS - 1], (N - 1) as f64);
}

#[test]
fn run_bounds_do_not_wrap() {
    // The bound of column 899 of 900 on 1e7 samples, as 32-bit usize arithmetic computed it.
    assert!(899u32.checked_mul(10_000_000).is_none());
    assert_eq!(899u32.wrapping_mul(10_000_000) / 900, 444_517);
    assert_eq!(run_start(899, 10_000_000, 900), 9_988_888);
    assert_eq!(run_start(900, 10_000_000, 900), 10_000_000);
    assert_eq!(run_start(430, 10_000_000, 900), 4_777_777);
    #[cfg(target_pointer_width = "64")]
    assert_eq!(run_start(3, usize::MAX, 4), 13_835_058_055_282_163_711);
}

/// A box in the SVG's pixels: x from `x0` to `x1`, y from `y0` to `y1`.
#[derive(Debug, Clone, Copy)]
struct Box2 {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Box2 {
    fn overlaps(&self, o: &Box2) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// Where a text's glyphs lie, estimated: 0.6·font-size a character wide, one font-size high,
/// placed by its anchor and `dy` (rotated 270°: running upward, its top to the left).
fn text_box(l: &Label) -> Box2 {
    let (w, h) = (0.6 * l.size * l.text.chars().count() as f64, l.size);
    // Across the line: from the anchor point, where the glyphs' top and bottom are.
    let (above, below) = match l.dy.as_str() {
        "0.76em" => (0.0, h),
        "0.5ex" => (h / 2.0, h / 2.0),
        _ => (h, 0.0),
    };
    // Along the line: how far the text runs back and forward of the anchor point.
    let (back, forward) = match l.anchor.as_str() {
        "middle" => (w / 2.0, w / 2.0),
        "end" => (w, 0.0),
        _ => (0.0, w),
    };
    if l.rotated {
        // rotate(270): the line runs up (−y), the glyphs' "down" is +x.
        Box2 {
            x0: l.x - above,
            x1: l.x + below,
            y0: l.y - forward,
            y1: l.y + back,
        }
    } else {
        Box2 {
            x0: l.x - back,
            x1: l.x + forward,
            y0: l.y - above,
            y1: l.y + below,
        }
    }
}

/// `-?(\d+(\.\d+)?|\d(\.\d+)?e-?\d+)`, and not a negative zero.
fn short_number(text: &str) -> bool {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let decimal = |s: &str| match s.split_once('.') {
        Some((whole, fraction)) => digits(whole) && digits(fraction),
        None => digits(s),
    };
    let unsigned = text.strip_prefix('-').unwrap_or(text);
    let shape = match unsigned.split_once('e') {
        Some((mantissa, exponent)) => {
            decimal(mantissa)
                && mantissa.split('.').next().is_some_and(|w| w.len() == 1)
                && digits(exponent.strip_prefix('-').unwrap_or(exponent))
        }
        None => decimal(unsigned),
    };
    let negative_zero = text.starts_with('-') && unsigned.parse::<f64>() == Ok(0.0);
    shape && !negative_zero
}

/// The SVG's width and height.
fn svg_size(svg: &str) -> (f64, f64) {
    let tag = &svg[..svg.find('>').unwrap()];
    let n = |name| attribute(tag, name).unwrap().parse::<f64>().unwrap();
    (n("width"), n("height"))
}

/// The plot area: the frame's box (`fill="none"`, grey stroke), the first such `<rect>`.
fn plot_area(svg: &str) -> Box2 {
    let at = svg
        .find("<rect")
        .and_then(|_| {
            svg.match_indices("<rect")
                .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
                .find(|tag| attribute(tag, "fill") == Some("none"))
        })
        .expect("no plot-area frame");
    let n = |name| attribute(at, name).unwrap().parse::<f64>().unwrap();
    Box2 {
        x0: n("x"),
        y0: n("y"),
        x1: n("x") + n("width"),
        y1: n("y") + n("height"),
    }
}

/// Everything a reader of the chart relies on, read from its `<text>` elements: every tick
/// label a short number, every text at least 12 px and inside the SVG, the axis titles clear
/// of the tick labels, tick labels clear of one another, the legend (its text and the mark
/// before it) outside the plot area. Returns the chart's text by role.
fn check_legible(svg: &str) -> ChartText {
    let text = chart_text(svg);
    let all = labels(svg);
    let (width, height) = svg_size(svg);
    let area = plot_area(svg);
    let is_tick = |l: &Label| {
        !l.rotated
            && matches!(
                (l.anchor.as_str(), l.dy.as_str()),
                ("end", "0.5ex") | ("middle", "0.76em")
            )
    };
    let ticks: Vec<&Label> = all.iter().filter(|l| is_tick(l)).collect();
    let titles: Vec<&Label> = all
        .iter()
        .filter(|l| l.rotated || (l.anchor == "middle" && l.dy == "-0.5ex"))
        .collect();
    for l in &all {
        assert!(l.size >= 12.0, "{:?} at {} px", l.text, l.size);
        let b = text_box(l);
        assert!(
            b.x0 >= 0.0 && b.y0 >= 0.0 && b.x1 <= width && b.y1 <= height,
            "{:?} at {b:?} outside {width} × {height}",
            l.text
        );
    }
    for t in &ticks {
        assert!(short_number(&t.text), "tick label {:?}", t.text);
        for title in &titles {
            assert!(
                !text_box(t).overlaps(&text_box(title)),
                "tick label {:?} {:?} under the title {:?} {:?}",
                t.text,
                text_box(t),
                title.text,
                text_box(title)
            );
        }
    }
    for (i, a) in ticks.iter().enumerate() {
        for b in &ticks[i + 1..] {
            assert!(
                !text_box(a).overlaps(&text_box(b)),
                "tick labels {:?} and {:?} overlap",
                a.text,
                b.text
            );
        }
    }
    for l in all.iter().filter(|l| l.anchor == "start") {
        let mut b = text_box(l);
        b.x0 -= 28.0; // the mark: a line with the series' marker
        assert!(
            !b.overlaps(&area),
            "legend entry {:?} {b:?} on the plot area {area:?}",
            l.text
        );
    }
    text
}

/// An Allan curve over `tau` with deviations `dev` and a ±20 % interval.
fn curve_of(tau: &[f64], dev: &[f64]) -> AllanCurve {
    let mut rng = crate::random::Rng::new(3);
    let w: Vec<f64> = (0..1000).map(|_| rng.normal()).collect();
    let mut c = allan_deviation(&w, &AllanOptions::new(100.0)).unwrap();
    c.tau = tau.to_vec();
    c.dev = dev.to_vec();
    c.low = dev.iter().map(|d| d * 0.8).collect();
    c.high = dev.iter().map(|d| d * 1.2).collect();
    c
}

#[test]
fn allan_chart_is_legible_on_record_ranges() {
    // τ from 0.01 to 1e4 s, deviations from 1e-5 to 0.1, as on the real records: three
    // filters' curves, each with a fitted model.
    let tau: Vec<f64> = (0..=24)
        .map(|k| 10f64.powf(-2.0 + k as f64 / 4.0))
        .collect();
    let devs: Vec<Vec<f64>> = [1e-2, 3e-3, 1e-3]
        .iter()
        .map(|a| tau.iter().map(|t| a / t.sqrt()).collect())
        .collect();
    let curves: Vec<AllanCurve> = devs.iter().map(|d| curve_of(&tau, d)).collect();
    let names = ["signal", "exact", "adaptive Kalman filter"];
    let lines: Vec<AllanLine> = curves
        .iter()
        .zip(names)
        .map(|(c, name)| AllanLine {
            name,
            curve: c,
            fitted: Some(&c.dev),
            dashed: false,
        })
        .collect();
    for (width, height) in [(720, 420), (1100, 420), (320, 420)] {
        let s = svg(width, height, |root| {
            draw_allan(root, &lines, "Allan deviation (rad/s)")
        })
        .unwrap();
        let text = check_legible(&s);
        let taus = check_ticks(&text.x_ticks, 3, false, true, 0.01 / 1.3, 1e4 * 1.3);
        let values = check_ticks(&text.y_ticks, 3, true, true, 1e-5 / 1.5 * 0.8, 0.12 * 1.5);
        assert!(taus.iter().chain(&values).all(|v| decade(*v)));
        // Every decade is labelled, on a narrow chart every other one along τ.
        let written: Vec<String> = labels(&s).into_iter().map(|l| l.text).collect();
        let expected: &[&str] = if width >= 720 {
            &[
                "0.01", "0.1", "1", "10", "100", "1000", "1e4", "1e-5", "1e-4", "0.001",
            ]
        } else {
            &["1e-5", "1e-4", "0.001", "0.01", "0.1"]
        };
        for label in expected {
            assert!(
                written.iter().any(|w| w == label),
                "no tick {label} at {width} px: {written:?}"
            );
        }
        assert_eq!(text.legend, names);
        assert_eq!(text.y_title, ["Allan deviation (rad/s)"]);
    }
}

#[test]
fn correlogram_is_legible_on_record_ranges() {
    // An ACF from 1 down to −0.2, and a PACF near zero.
    let acf: Vec<f64> = (0..=40).map(|k| 1.2 * 0.85f64.powi(k) - 0.2).collect();
    let pacf: Vec<f64> = (0..=40).map(|k| if k == 1 { -0.2 } else { 0.01 }).collect();
    let band = vec![0.05; 41];
    for values in [&acf, &pacf] {
        for (width, height) in [(360, 240), (300, 240)] {
            let s = svg(width, height, |root| {
                draw_correlogram(root, values, &band, "ACF")
            })
            .unwrap();
            let text = check_legible(&s);
            let top = 1.1
                * values[1..]
                    .iter()
                    .chain(&band)
                    .fold(0.1f64, |m, v| m.max(v.abs()));
            let ys = check_ticks(&text.y_ticks, 3, true, false, -top, top);
            assert!(ys.contains(&0.0), "{ys:?}");
            assert!(text.x_ticks.iter().all(|t| t.1.fract() == 0.0));
        }
    }
}

#[test]
fn grid_is_legible() {
    // A 4 × 4 grid of BIC values of a long record, one failed cell.
    let grid: Vec<Vec<Option<f64>>> = (0..4)
        .map(|p| {
            (0..4)
                .map(|q| (p + q != 5).then(|| -123456.7 + 10.0 * (p * 4 + q) as f64))
                .collect()
        })
        .collect();
    for (width, height) in [(360, 260), (300, 240)] {
        let s = svg(width, height, |root| draw_grid(root, &grid, (2, 1))).unwrap();
        let text = check_legible(&s);
        assert_eq!(
            text.x_ticks.iter().map(|t| t.1).collect::<Vec<_>>(),
            [0.0, 1.0, 2.0, 3.0]
        );
        assert_eq!(text.inside.len(), 16);
        // Criteria of 100 or more are written whole: no false tenth.
        assert!(
            text.inside.iter().any(|t| t.text == "-123457")
                && text.inside.iter().all(|t| !t.text.contains('.')),
            "{:?}",
            text.inside
        );
    }
}

#[test]
fn time_plot_is_legible_on_record_ranges() {
    // An hour at 100 Hz, decimated, in rad/s (1e-4) and in °/h (tens).
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 1.8).collect();
    for scale in [1e-4, 50.0] {
        let y: Vec<Vec<f64>> = (0..3)
            .map(|j| {
                t.iter()
                    .map(|x| scale * ((x * 0.01 + j as f64).sin() - 0.1))
                    .collect()
            })
            .collect();
        let names = ["signal", "exact", "adaptive"];
        let lines: Vec<Line> = y
            .iter()
            .zip(names)
            .map(|(y, name)| Line { name, x: &t, y })
            .collect();
        for (width, height) in [(720, 300), (1100, 320), (320, 320)] {
            let s = svg(width, height, |root| {
                draw_lines(root, &lines, "t (s)", "rate (rad/s)")
            })
            .unwrap();
            let text = check_legible(&s);
            check_ticks(&text.x_ticks, 3, false, false, -200.0, 3800.0);
            check_ticks(&text.y_ticks, 3, true, false, -1.2 * scale, 1.2 * scale);
            assert_eq!(text.legend, names);
        }
    }
}

/// WCAG's contrast ratio of `c` against white.
fn contrast_on_white(c: RGBColor) -> f64 {
    let channel = |v: u8| {
        let v = f64::from(v) / 255.0;
        if v <= 0.03928 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let l = 0.2126 * channel(c.0) + 0.7152 * channel(c.1) + 0.0722 * channel(c.2);
    1.05 / (l + 0.05)
}

#[test]
fn every_series_colour_stands_out_on_white() {
    for c in PALETTE {
        assert!(
            contrast_on_white(c) >= 3.0,
            "{c:?}: {:.2}",
            contrast_on_white(c)
        );
    }
}

#[test]
fn dump_for_a_look() {
    let Ok(dir) = std::env::var("GYROKIT_DUMP") else {
        return;
    };
    let tau: Vec<f64> = (0..=24)
        .map(|k| 10f64.powf(-2.0 + k as f64 / 4.0))
        .collect();
    let dev: Vec<f64> = tau.iter().map(|t| 1e-2 / t.sqrt()).collect();
    let dev2: Vec<f64> = tau.iter().map(|t| 1e-3 / t.sqrt()).collect();
    let (c1, c2) = (curve_of(&tau, &dev), curve_of(&tau, &dev2));
    let lines = [
        AllanLine {
            name: "signal",
            curve: &c1,
            fitted: Some(&c1.dev),
            dashed: false,
        },
        AllanLine {
            name: "exact",
            curve: &c2,
            fitted: None,
            dashed: false,
        },
    ];
    let s = svg(720, 420, |root| {
        draw_allan(root, &lines, "Allan deviation (rad/s)")
    })
    .unwrap();
    std::fs::write(format!("{dir}/allan.svg"), s).unwrap();
    let acf: Vec<f64> = (0..=40).map(|k| 1.2 * 0.85f64.powi(k) - 0.2).collect();
    let s = svg(360, 240, |root| {
        draw_correlogram(root, &acf, &[0.05; 41], "ACF")
    })
    .unwrap();
    std::fs::write(format!("{dir}/acf.svg"), s).unwrap();
}

#[test]
fn odd_sizes_and_values_still_draw() {
    let t = [0.0, 1.0, 2.0, f64::NAN];
    let y = [1e300, -1e300, f64::INFINITY, 0.0];
    let lines = [
        Line {
            name: "a very long legend name that does not fit on a narrow chart",
            x: &t,
            y: &y,
        },
        Line {
            name: "b",
            x: &t[..0],
            y: &y[..0],
        },
    ];
    let tau = [1e-300, 1.0, 1e300];
    let c = curve_of(&tau, &[1e-300, 1.0, 1e300]);
    let allan = [AllanLine {
        name: "x",
        curve: &c,
        fitted: None,
        dashed: false,
    }];
    let grid = vec![vec![Some(1.0); 6]; 6];
    for (w, h) in [(1, 1), (10, 10), (60, 40), (2000, 100)] {
        svg(w, h, |root| draw_lines(root, &lines, "t", "y")).unwrap();
        svg(w, h, |root| {
            draw_correlogram(root, &[1.0, 1e300, -2.0], &[0.1], "ACF")
        })
        .unwrap();
        svg(w, h, |root| draw_allan(root, &allan, "u")).unwrap();
        svg(w, h, |root| draw_grid(root, &grid, (9, 9))).unwrap();
    }
}

#[test]
fn wavelet_chart_takes_its_title_and_dashed_terms() {
    // The page's GMWM chart: the measured wavelet variance with its intervals and the implied
    // curve, then each term's own curve dashed (no marker), under the caller's y title.
    let tau: Vec<f64> = (0..12).map(|j| 0.01 * 2f64.powi(j)).collect();
    let white: Vec<f64> = tau.iter().map(|t| 1e-4 / t).collect();
    let walk: Vec<f64> = tau.iter().map(|t| 1e-6 * t).collect();
    let sum: Vec<f64> = white.iter().zip(&walk).map(|(a, b)| a + b).collect();
    let curve = |dev: &[f64], bars: bool| {
        serde_json::json!({ "kind": "oadev", "rate": 100.0, "tau": tau, "dev": dev,
            "count": vec![0; tau.len()],
            "low": if bars { dev.iter().map(|d| d * 0.8).collect::<Vec<_>>() } else { vec![] },
            "high": if bars { dev.iter().map(|d| d * 1.2).collect::<Vec<_>>() } else { vec![] } })
    };
    let lines: Vec<AllanLineData> = serde_json::from_value(serde_json::json!([
        { "name": "x: measured", "curve": curve(&sum, true), "fitted": sum },
        { "name": "WN", "curve": curve(&white, false), "dashed": true },
        { "name": "RW", "curve": curve(&walk, false), "dashed": true },
    ]))
    .unwrap();
    let options = ChartOptions {
        y_label: "wavelet variance (rad/s)²".into(),
        ..ChartOptions::default()
    };
    let s = allan_svg(&lines, &options).unwrap();
    let text = chart_text(&s);
    assert_eq!(text.y_title, ["wavelet variance (rad/s)²"]);
    assert_eq!(text.legend, ["x: measured", "WN", "RW"]);
    assert!(text.inside.is_empty());
    // Without a y label the title stays the Allan deviation's.
    let s = allan_svg(
        &lines[..1],
        &ChartOptions {
            unit: "°/h".into(),
            ..ChartOptions::default()
        },
    )
    .unwrap();
    assert_eq!(chart_text(&s).y_title, ["Allan deviation (°/h)"]);
}

#[test]
fn the_y_title_names_the_kind_and_its_unit() {
    // tdev is τ·mdev/√3: of rate samples in °/s it is in °, not °/s.
    let mut rng = crate::random::Rng::new(8);
    let y: Vec<f64> = (0..2000).map(|_| rng.normal()).collect();
    for (kind, want) in [
        (Kind::Oadev, "Allan deviation (°/s)"),
        (Kind::Adev, "Allan deviation (°/s)"),
        (Kind::Mdev, "Modified Allan deviation (°/s)"),
        (Kind::Hdev, "Hadamard deviation (°/s)"),
        (Kind::Ohdev, "Hadamard deviation (°/s)"),
        (Kind::Tdev, "Time deviation (°)"),
    ] {
        let curve = allan_deviation(
            &y,
            &AllanOptions {
                kind,
                ..AllanOptions::new(100.0)
            },
        )
        .unwrap();
        let line = AllanLineData {
            name: "x".into(),
            curve,
            fitted: Vec::new(),
            dashed: false,
        };
        let options = ChartOptions {
            unit: "°/s".into(),
            ..ChartOptions::default()
        };
        let s = allan_svg(&[line], &options).unwrap();
        let rotated: Vec<String> = labels(&s)
            .into_iter()
            .filter(|l| l.rotated)
            .map(|l| l.text)
            .collect();
        assert_eq!(rotated, [want], "{kind:?}");
    }
    assert_eq!(
        deviation_title(&[Kind::Tdev], "mV"),
        "Time deviation (mV·s)"
    );
    assert_eq!(deviation_title(&[Kind::Tdev], ""), "Time deviation");
    assert_eq!(deviation_title(&[Kind::Oadev], ""), "Allan deviation");
    assert_eq!(
        deviation_title(&[Kind::Oadev, Kind::Mdev], "°/s"),
        "Deviation (°/s)"
    );
    assert_eq!(
        deviation_title(&[Kind::Oadev, Kind::Tdev], "°/s"),
        "Deviation"
    );
}

#[test]
fn dashed_curves_differ_by_their_pattern_too() {
    // Series are told apart by marker or dash as well as by colour (issue 21, point 1): each
    // dashed curve of a chart takes the next pattern.
    let c = curve_of(&[1.0, 2.0], &[1.0, 0.5]);
    let line = |dashed| AllanLine {
        name: "x",
        curve: &c,
        fitted: None,
        dashed,
    };
    let lines = [line(false), line(true), line(true), line(true)];
    let patterns: Vec<(u32, u32)> = (1..4).map(|k| dash_of(&lines, k)).collect();
    assert_eq!(patterns, DASHES[..3]);
    assert_eq!(
        dash_of(&lines, 1),
        DASHES[0],
        "the solid line takes no pattern"
    );
}

#[test]
fn allan_chart_spanning_a_decade_keeps_its_y_labels_apart() {
    // Deviations over about one decade (0.0012 to 0.012, as a short record gives): plotters
    // labels every multiple, and 0.008, 0.009 and 0.01 crowd at the top; those too close to a
    // kept label are left blank. (A value it lists twice is drawn twice on itself: same text,
    // same place.)
    let tau: Vec<f64> = (0..=6).map(|k| 0.0025 * 2f64.powi(k)).collect();
    let dev: Vec<f64> = tau.iter().map(|t| 0.0006 / t.sqrt()).collect();
    let curve = curve_of(&tau, &dev);
    let lines = [AllanLine {
        name: "gyro_x",
        curve: &curve,
        fitted: Some(&curve.dev),
        dashed: false,
    }];
    for (width, height) in [(470, 420), (720, 420), (1100, 300)] {
        let s = svg(width, height, |root| {
            draw_allan(root, &lines, "Allan deviation (rad/s)")
        })
        .unwrap();
        let ticks: Vec<Label> = labels(&s)
            .into_iter()
            .filter(|l| !l.rotated && l.anchor == "end" && !l.text.is_empty())
            .collect();
        assert!(
            ticks.len() >= 2,
            "{width} × {height}: {:?}",
            ticks.iter().map(|l| &l.text).collect::<Vec<_>>()
        );
        for (i, a) in ticks.iter().enumerate() {
            for b in ticks[i + 1..].iter().filter(|b| b.text != a.text) {
                assert!(
                    !text_box(a).overlaps(&text_box(b)),
                    "{width} × {height}: y labels {:?} and {:?} overlap",
                    a.text,
                    b.text
                );
            }
        }
    }
}

#[test]
fn an_axis_without_a_fit_is_drawn_without_its_model() {
    // The page gives `fitted: null` for an axis whose model could not be fitted (a dead,
    // constant axis: its deviations are all 0). Before, that refused the whole chart.
    let tau: Vec<f64> = (0..8).map(|j| 0.01 * 2f64.powi(j)).collect();
    let dev: Vec<f64> = tau.iter().map(|t| 1e-4 / t.sqrt()).collect();
    let curve = |dev: &[f64]| {
        serde_json::json!({ "kind": "oadev", "rate": 100.0, "tau": tau, "dev": dev,
            "count": vec![100; tau.len()] })
    };
    let lines: Vec<AllanLineData> = serde_json::from_value(serde_json::json!([
        { "name": "gyro_x", "curve": curve(&dev), "fitted": dev },
        { "name": "gyro_y (no fit)", "curve": curve(&vec![0.0; tau.len()]), "fitted": null },
    ]))
    .unwrap();
    assert!(lines[1].fitted.is_empty());
    let s = allan_svg(&lines, &ChartOptions::default()).unwrap();
    assert!(s.starts_with("<svg") && s.contains("gyro_x") && s.contains("gyro_y (no fit)"));
}
