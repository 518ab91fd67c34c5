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
        },
        AllanLine {
            name: "mdev",
            curve: &mdev,
            fitted: None,
        },
    ];
    let s = svg(640, 400, |root| draw_allan(root, &lines, "°/h")).unwrap();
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
    let s = svg(640, 400, |root| draw_allan(root, &[], "rad/s")).unwrap();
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
