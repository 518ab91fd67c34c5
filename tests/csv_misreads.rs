//! The CSV reader's silent misreads found by a read-only review (time units, decimal marks, a
//! first row of numbers, ROS CSVs): each is now read with its evidence, asked about, or
//! refused, naming where. Each test failed before its fix.

use gyrokit::io::csv::{parse_csv, CsvOptions, CsvParser, CsvTable};

fn parse(text: &str) -> gyrokit::error::Result<CsvTable> {
    parse_csv(text.as_bytes(), CsvOptions::default())
}

/// The same text pushed in small chunks (the page's path).
fn parse_chunked(text: &str, chunk: usize) -> gyrokit::error::Result<CsvTable> {
    let mut parser = CsvParser::new(CsvOptions::default());
    for piece in text.as_bytes().chunks(chunk) {
        parser.push(piece)?;
    }
    parser.finish()
}

fn error_text(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

fn warned(t: &CsvTable, text: &str) -> bool {
    t.warnings.iter().any(|w| w.contains(text))
}

fn rows(n: usize, row: impl Fn(usize) -> String) -> String {
    (0..n).map(|i| row(i) + "\n").collect()
}

/// Point 1: integer ms stamps under a bare `t` were read as seconds with nothing to tell the
/// caller; the source of the unit is now given, and the step as written (for the caller's
/// choice of unit).
#[test]
fn a_bare_time_name_says_its_unit_was_assumed() {
    let text = format!(
        "t,gyro_x [deg/s],acc_z [m/s^2]\n{}",
        rows(2000, |i| format!("{i},0.1,9.8"))
    );
    for t in [parse(&text).unwrap(), parse_chunked(&text, 37).unwrap()] {
        assert_eq!(t.time_unit, Some("s"));
        assert_eq!(t.time_unit_source, Some("assumed"));
        assert_eq!(t.time_step_written, Some(1.0));
        assert!(warned(&t, "assumed"), "{:?}", t.warnings);
    }
    // Fractional ms at 2 kHz.
    let text = format!(
        "time,gyro_x\n{}",
        rows(400, |i| format!("{},0.1", i as f64 * 0.5))
    );
    let t = parse(&text).unwrap();
    assert_eq!(t.time_unit_source, Some("assumed"));
    assert_eq!(t.time_step_written, Some(0.5));
    // A name that says the unit, and a date since 1970 by magnitude.
    let t = parse("time [ms],g\n0,1\n1,2\n2,3\n").unwrap();
    assert_eq!(
        (t.time_unit, t.time_unit_source),
        (Some("ms"), Some("name"))
    );
    assert_eq!(t.time_step_written, None);
    let t = parse("timestamp,g\n1700000000000,1\n1700000000010,2\n1700000000020,3\n").unwrap();
    assert_eq!(
        (t.time_unit, t.time_unit_source),
        (Some("ms"), Some("magnitude"))
    );
}

/// Point 2: `time [min]` lost its unit and was read in seconds.
#[test]
fn minutes_and_hours_are_time_units_and_an_unknown_unit_is_not_seconds() {
    let text = format!(
        "time [min],gyro_x [rad/s]\n{}",
        rows(100, |i| format!("{},0.1", i as f64 * 0.0025))
    );
    let t = parse(&text).unwrap();
    assert_eq!(
        (t.time_unit, t.time_unit_source),
        (Some("min"), Some("name"))
    );
    let rate = t.sample_rate.unwrap();
    assert!((rate - 1.0 / 0.15).abs() < 1e-9, "{rate}");
    // Seconds from the first stamp.
    assert!((t.data[0][4] - 0.6).abs() < 1e-12, "{}", t.data[0][4]);
    assert_eq!(t.time_start.as_deref(), Some("0"));
    let t = parse("t (hours),g\n0,1\n1,2\n2,3\n").unwrap();
    assert_eq!(t.time_unit, Some("h"));
    assert_eq!(t.sample_rate, Some(1.0 / 3600.0));
    assert_eq!(t.data[0], vec![0.0, 3600.0, 7200.0]);
    // A unit the reader does not know: no unit, no rate, the step as written.
    let t = parse("time [fortnights],g\n0,1\n2,2\n4,3\n").unwrap();
    assert_eq!(t.time_unit, None);
    assert_eq!(t.time_unit_source, Some("unknown"));
    assert_eq!(t.sample_rate, None);
    assert_eq!(t.time_step, None);
    assert_eq!(t.time_step_written, Some(2.0));
    assert_eq!(t.data[0], vec![0.0, 2.0, 4.0]);
    assert!(warned(&t, "not a time unit"), "{:?}", t.warnings);
}

/// Point 3: µs since boot after 27.7 h (1e11 µs) were read as ms since 1970 (a date in 1973).
#[test]
fn a_count_since_1970_must_be_a_date_from_2000_to_2100() {
    let text = format!(
        "timestamp,gyro_x\n{}",
        rows(100, |i| format!(
            "{},0.1",
            100_000_000_000u64 + 500 * i as u64
        ))
    );
    for t in [parse(&text).unwrap(), parse_chunked(&text, 29).unwrap()] {
        assert_eq!(t.time_unit, None);
        assert_eq!(t.time_unit_source, Some("unknown"));
        assert_eq!(t.sample_rate, None);
        assert_eq!(t.time_step_written, Some(500.0));
        assert_eq!(t.data[0][1], 100_000_000_500.0);
        assert!(warned(&t, "no date from 2000 to 2100"), "{:?}", t.warnings);
    }
    // Dates in ms, µs and ns still are.
    for (first, unit) in [
        ("1700000000000", "ms"),
        ("1700000000000000", "us"),
        ("1700000000000000000", "ns"),
    ] {
        let text = format!(
            "timestamp,g\n{first},1\n{},2\n{},3\n",
            first.parse::<u64>().unwrap() + 5,
            first.parse::<u64>().unwrap() + 10
        );
        let t = parse(&text).unwrap();
        assert_eq!(
            (t.time_unit, t.time_unit_source),
            (Some(unit), Some("magnitude")),
            "{first}"
        );
    }
}

/// Point 4: `1,234E-3` rows (a decimal comma in exponent form) were read as two columns.
#[test]
fn a_headerless_decimal_comma_with_an_exponent_is_refused() {
    let text = "1,234E-3\n-2,5E-3\n3,125E-3\n";
    let message = error_text(text);
    assert!(message.contains("decimal commas"), "{message}");
    assert!(message.contains("line 1 reads `1,234E-3`"), "{message}");
    // Also when the fast path takes the later rows.
    let long: String = (0..500)
        .map(|i| format!("{},{}E-3\n", i % 7, 100 + i % 900))
        .collect();
    assert!(error_text(&long).contains("decimal commas"));
    let message = parse_chunked(&long, 64).unwrap_err().to_string();
    assert!(message.contains("decimal commas"), "{message}");
    // Two real columns stay two columns.
    let t = parse("1,0.234\n2,0.5\n3,0.125\n").unwrap();
    assert_eq!(t.data[1], vec![0.234, 0.5, 0.125]);
    let t = parse("1,234E-3\n2,2.5\n").unwrap();
    assert_eq!(t.data[1], vec![0.234, 2.5]);
}

/// Point 5: a `;` file with decimal commas read `1.000` as one, silently.
#[test]
fn a_semicolon_file_with_both_decimal_marks_is_refused() {
    let text = "time [ms];gyro_x [deg/s]\n1.000;0,5\n1.010;0,6\n1.020;0,7\n";
    let message = error_text(text);
    assert!(message.contains("mixes decimal marks"), "{message}");
    assert!(
        message.contains("line 2, column 1 (`time [ms]`) holds `1.000`"),
        "{message}"
    );
    assert!(
        message.contains("line 2, column 2 (`gyro_x [deg/s]`) holds `0,5`"),
        "{message}"
    );
    // Points on lines of plain numbers (the fast path's) and commas later.
    let mut text = String::from("a;b\n");
    text += &rows(300, |i| format!("{i}.5;{i}"));
    text += "1;0,5\n";
    for result in [parse(&text), parse_chunked(&text, 50)] {
        let message = result.unwrap_err().to_string();
        assert!(
            message.contains("line 2, column 1 (`a`) holds `0.5`"),
            "{message}"
        );
        assert!(
            message.contains("line 302, column 2 (`b`) holds `0,5`"),
            "{message}"
        );
    }
    // One mark only is read as before.
    assert_eq!(
        parse("a;b\n1,5;2\n2,5;3\n").unwrap().data[0],
        vec![1.5, 2.5]
    );
    assert_eq!(
        parse("a;b\n1.5;2\n2.5;3\n").unwrap().data[0],
        vec![1.5, 2.5]
    );
}

/// Point 6: a first row `0.1,NaN` was taken as the header, its row lost.
#[test]
fn a_first_row_of_numbers_and_nan_is_data() {
    let message = error_text("0.1,NaN\n0.2,0.3\n");
    assert!(message.contains("line 1"), "{message}");
    assert!(message.contains("column 2"), "{message}");
    assert!(error_text("1,inf\n2,3\n").contains("line 1"));
    assert!(error_text("-inf,1\n2,3\n").contains("line 1"));
    // Names are still names.
    let t = parse("t,NaN\n0.1,0.2\n").unwrap();
    assert_eq!(t.columns, vec!["t", "NaN"]);
    assert_eq!(t.rows, 1);
}

/// Point 7: ROS `rostopic echo -p` CSVs: `%time` is ns since 1970.
#[test]
fn ros_percent_time_is_a_ns_time_column() {
    let text = format!(
        "%time,field.header.seq,field.angular_velocity.x\n{}",
        rows(50, |i| format!(
            "{},{i},0.01",
            1_700_000_000_000_000_000u64 + 5_000_000 * i as u64
        ))
    );
    let t = parse(&text).unwrap();
    assert_eq!(t.time_column, Some(0));
    assert_eq!(
        (t.time_unit, t.time_unit_source),
        (Some("ns"), Some("name"))
    );
    assert_eq!(t.sample_rate, Some(200.0));
    let t = parse("field.header.stamp,x\n1000000000,1\n1005000000,2\n1010000000,3\n").unwrap();
    assert_eq!(
        (t.time_unit, t.time_unit_source),
        (Some("ns"), Some("name"))
    );
    assert_eq!(t.sample_rate, Some(200.0));
}

/// The head of a `rostopic echo -p` CSV of sensor_msgs/Imu (covariances cut short).
const ROS_HEADER: &str = "%time,field.header.seq,field.header.stamp,field.header.frame_id,\
field.orientation.x,field.orientation.y,field.orientation.z,field.orientation.w,\
field.angular_velocity.x,field.angular_velocity.y,field.angular_velocity.z,\
field.linear_acceleration.x,field.linear_acceleration.y,field.linear_acceleration.z";

fn ros_rows(n: usize, frame: impl Fn(usize) -> String) -> String {
    rows(n, |i| {
        let t = 1_700_000_000_000_000_000u64 + 5_000_000 * i as u64;
        format!(
            "{t},{i},{},{},0,0,0,1,0.01,0.02,0.03,0.1,0.2,9.8",
            t - 1_000_000,
            frame(i)
        )
    })
}

/// Point 7: a text column (ROS's frame_id, `imu4` on every row) made the whole file an error.
#[test]
fn a_text_column_from_the_first_data_row_is_left_out_with_a_warning() {
    let text = format!("{ROS_HEADER}\n{}", ros_rows(400, |_| "imu4".into()));
    let whole = parse(&text).unwrap();
    for t in [whole.clone(), parse_chunked(&text, 61).unwrap()] {
        assert_eq!(t.columns.len(), 13);
        assert!(!t.columns.iter().any(|c| c == "field.header.frame_id"));
        assert_eq!(t.data.len(), 13);
        assert_eq!(t.columns[0], "%time");
        assert_eq!(t.time_column, Some(0));
        assert_eq!(t.sample_rate, Some(200.0));
        assert_eq!(t.columns[3], "field.orientation.x");
        assert_eq!(t.data[7], vec![0.01; 400]);
        assert!(
            warned(&t, "column 4 `field.header.frame_id` (`imu4`); left out"),
            "{:?}",
            t.warnings
        );
        assert_eq!(t.info.len(), 13);
    }
    // Drained (the page's path): the columns handed out are the table's, renumbered.
    let mut parser = CsvParser::new(CsvOptions::default()).draining();
    let mut got: Vec<Vec<f64>> = vec![Vec::new(); 13];
    for piece in text.as_bytes().chunks(500) {
        parser.push(piece).unwrap();
        parser.drain_rows(|i, values| got[i].extend_from_slice(values));
    }
    let t = parser
        .finish_draining(|i, values| got[i].extend_from_slice(values))
        .unwrap();
    assert_eq!(t.columns, whole.columns);
    assert_eq!(got, whole.data);
    // A column of numbers with one bad cell is still an error; so is a text cell that is not
    // on the first data row.
    let bad = format!(
        "{ROS_HEADER}\n{}",
        ros_rows(5, |i| if i == 3 { "x".into() } else { "4".into() })
    );
    let message = parse(&bad).unwrap_err().to_string();
    assert!(message.contains("line 5, column 4"), "{message}");
    // A column of text must be text on every row: a number later is an error at its line.
    let message = parse("a,b\n\"x\ny\",3\n4,5\n").unwrap_err().to_string();
    assert!(
        message.contains("CSV line 4, column 1 (a): `4` is a number in a column of text"),
        "{message}"
    );
    let late = format!(
        "{ROS_HEADER}\n{}",
        ros_rows(300, |i| if i == 250 { "7".into() } else { "imu4".into() })
    );
    let message = parse_chunked(&late, 100).unwrap_err().to_string();
    assert!(message.contains("CSV line 252, column 4"), "{message}");
    // A headerless row of text is still a header, and a row all of text still an error.
    let message = parse("a,b\nx,y\n1,2\n").unwrap_err().to_string();
    assert!(message.contains("line 2"), "{message}");
}
