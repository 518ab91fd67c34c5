//! Reading speed of `gyrokit::io::log` on a log file, native:
//!
//!     cargo run --release --manifest-path benches/native/Cargo.toml --bin log_speed -- FILE [PIECE_MB]
//!
//! Two ways, each the best of 3 runs: `parse_log` on the file read into memory (the read not
//! timed), and `LogReader` fed pieces of PIECE_MB (default 16) read from the file at the offsets
//! it asks for, as the page's worker does with `File.slice` (the file reads timed too). Prints
//! one JSON line per way: seconds, MB/s of the file's size, rows, and the peak resident memory
//! (VmHWM) after the streamed runs, which never hold the file.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::time::Instant;

use gyrokit::io::log::{parse_log, LogOptions, LogReader, LogTable};

fn streamed(path: &str, piece: usize) -> LogTable {
    let mut file = File::open(path).unwrap();
    let size = file.metadata().unwrap().len();
    let mut reader = LogReader::new(LogOptions::default(), Some(size));
    let mut buf = vec![0u8; piece];
    while let Some(offset) = reader.next_offset() {
        file.seek(SeekFrom::Start(offset)).unwrap();
        let n = file.read(&mut buf).unwrap();
        if n == 0 {
            break;
        }
        reader.push(&buf[..n]).unwrap();
    }
    reader.finish().unwrap()
}

fn peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        drop(out.take()); // one table alive at a time, for the peak memory
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.unwrap())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let piece = args
        .get(2)
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(16)
        << 20;
    let size = std::fs::metadata(path).unwrap().len() as f64;
    let (seconds, table) = best(3, || streamed(path, piece));
    let check: f64 = table.data[1].iter().sum();
    println!(
        "{{\"reader\": \"gyrokit LogReader ({} MiB pieces)\", \"seconds\": {seconds:.4}, \"mb_per_s\": {:.1}, \"rows\": {}, \"peak_rss_mb\": {:.1}, \"columns_mb\": {:.1}, \"gyro_x_sum\": {check}}}",
        piece >> 20,
        size / 1e6 / seconds,
        table.rows,
        peak_rss_mb(),
        (table.rows * table.data.len() * 8) as f64 / 1e6
    );
    let bytes = std::fs::read(path).unwrap();
    let (seconds, table) = best(3, || parse_log(&bytes, LogOptions::default()).unwrap());
    println!(
        "{{\"reader\": \"gyrokit parse_log (in memory)\", \"seconds\": {seconds:.4}, \"mb_per_s\": {:.1}, \"rows\": {}, \"sample_rate\": {:?}}}",
        size / 1e6 / seconds,
        table.rows,
        table.sample_rate
    );
}
