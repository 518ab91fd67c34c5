//! PX4 ULog (docs.px4.io, "ULog File Format"), version 1.
//!
//! A 16-byte header (magic `ULog\x01\x12\x35`, version, timestamp), then messages of `u16` size,
//! `u8` type, content. Read here: `B` flag bits (an unknown incompatible flag is an error; with
//! DATA_APPENDED, a message running into an appended offset is dropped, warned, and the reading
//! goes on at the offset), `F` formats (`name:type field;…`, types `int8_t` … `uint64_t`,
//! `float`, `double`, `bool`, `char`, nested formats, arrays `[n]`; fields named `_padding…` take
//! their bytes, and padding at the end of a message may be left out of its data), `A`
//! subscriptions (multi id, msg id, name), `D` data (msg id, then the fields packed in format
//! order, little-endian) and `O` dropouts (reported as warnings); other types are skipped.
//!
//! How the logger kept a topic is checked and said: `vehicle_imu` increments covering clearly
//! less than the time between samples and `sensor_gyro` / `sensor_accel` under 50 Hz (PX4's
//! default logger subsamples them) give a warning starting `subsampled:`; `sensor_combined` with
//! an accelerometer sample marked invalid (`accelerometer_timestamp_relative` = 0x7fffffff) is
//! read without its accelerometer columns, with a warning.
//!
//! IMU topics (PX4 `msg/`): `sensor_combined` (`gyro_rad[3]`, `accelerometer_m_s2[3]`, time
//! `timestamp`), `sensor_gyro` / `sensor_accel` (`x`, `y`, `z` at `timestamp_sample`),
//! `vehicle_imu` (`delta_angle[3]` over `delta_angle_dt` µs and `delta_velocity[3]` over
//! `delta_velocity_dt` µs, given as their mean rates: increment / dt), and `sensor_gyro_fifo` /
//! `sensor_accel_fifo` (`samples` values of `x[32]`, `y[32]`, `z[32]` × `scale`, spaced `dt` µs,
//! the newest at `timestamp_sample`). A topic's name is the message name, with `:N` for multi
//! instance N > 0. Values are the float32 fields widened to f64 (FIFO: int16 × float32 scale in
//! f64, exact).

use std::collections::HashMap;

use super::collect::{Collector, Columns};
use super::ids::ById;
use super::{Format, Step};
use crate::error::{Error, Result};

const FORMAT: &str = "ULog";
const HEADER: usize = 16;
const MAX_DEPTH: usize = 8;
/// The most fields a flattened format may have.
const MAX_FIELDS: usize = 1 << 14;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Kind {
    fn from_name(name: &str) -> Option<Kind> {
        Some(match name {
            "int8_t" => Kind::I8,
            "uint8_t" | "bool" | "char" => Kind::U8,
            "int16_t" => Kind::I16,
            "uint16_t" => Kind::U16,
            "int32_t" => Kind::I32,
            "uint32_t" => Kind::U32,
            "int64_t" => Kind::I64,
            "uint64_t" => Kind::U64,
            "float" => Kind::F32,
            "double" => Kind::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Kind::I8 | Kind::U8 => 1,
            Kind::I16 | Kind::U16 => 2,
            Kind::I32 | Kind::U32 | Kind::F32 => 4,
            Kind::I64 | Kind::U64 | Kind::F64 => 8,
        }
    }

    /// The value at `at` of `data`, if all its bytes are there.
    #[inline(always)]
    fn read(self, data: &[u8], at: usize) -> Option<f64> {
        Some(match self {
            Kind::I8 => f64::from(*data.get(at)? as i8),
            Kind::U8 => f64::from(*data.get(at)?),
            Kind::I16 => f64::from(i16::from_le_bytes(le_bytes(data, at)?)),
            Kind::U16 => f64::from(u16::from_le_bytes(le_bytes(data, at)?)),
            Kind::I32 => f64::from(i32::from_le_bytes(le_bytes(data, at)?)),
            Kind::U32 => f64::from(u32::from_le_bytes(le_bytes(data, at)?)),
            Kind::F32 => f64::from(f32::from_le_bytes(le_bytes(data, at)?)),
            Kind::I64 => i64::from_le_bytes(le_bytes(data, at)?) as f64,
            Kind::U64 => u64::from_le_bytes(le_bytes(data, at)?) as f64,
            Kind::F64 => f64::from_le_bytes(le_bytes(data, at)?),
        })
    }

    /// An unsigned integer field (timestamps), exactly; an `int64_t` as its bits.
    #[inline]
    fn read_u64(self, data: &[u8], at: usize) -> Option<u64> {
        Some(match self {
            Kind::U64 | Kind::I64 => u64::from_le_bytes(le_bytes(data, at)?),
            Kind::U32 => u64::from(u32::from_le_bytes(le_bytes(data, at)?)),
            Kind::U16 => u64::from(u16::from_le_bytes(le_bytes(data, at)?)),
            Kind::U8 => u64::from(*data.get(at)?),
            _ => return None,
        })
    }
}

/// The `N` bytes at `at` of `data`, if they are there.
#[inline(always)]
fn le_bytes<const N: usize>(data: &[u8], at: usize) -> Option<[u8; N]> {
    data.get(at..at.checked_add(N)?)?.try_into().ok()
}

/// A flattened field: its offset in the data, type and array length.
#[derive(Debug, Clone, Copy)]
struct Field {
    offset: usize,
    kind: Kind,
    len: usize,
}

/// Where the IMU values of a topic are.
#[derive(Debug, Clone)]
enum Layout {
    /// Three-value sources (one sample per message), each a field and an index.
    Plain {
        sample: Option<Field>,
        timestamp: Field,
        values: Vec<(Field, usize)>,
        /// Divisors (µs fields) for increments: `vehicle_imu`.
        per: Vec<Field>,
        /// `sensor_combined`'s `accelerometer_timestamp_relative`.
        accel_rel: Option<Field>,
    },
    /// `sensor_*_fifo`.
    Fifo {
        sample: Field,
        timestamp: Field,
        dt: Field,
        scale: Field,
        samples: Field,
        xyz: [Field; 3],
    },
}

#[derive(Debug)]
struct Sub {
    topic: usize,
    layout: Option<Layout>,
    /// What its samples say about how they were logged (one-sample-per-message topics).
    seen: Option<Seen>,
}

/// `accelerometer_timestamp_relative` marking an invalid accelerometer sample (PX4's
/// `RELATIVE_TIMESTAMP_INVALID`).
const RELATIVE_TIMESTAMP_INVALID: i64 = 0x7fff_ffff;

/// Under this rate (Hz) a `sensor_gyro` / `sensor_accel` log is the logger's subsample: PX4
/// publishes them at the sensor's rate (hundreds of Hz and more).
const POINT_SAMPLES_MIN_RATE: f64 = 50.0;

/// What a topic's samples say about how the logger kept them.
#[derive(Debug, Default)]
struct Seen {
    name: String,
    messages: u64,
    /// The first and the previous stamp (µs).
    first: Option<u64>,
    last: u64,
    /// `vehicle_imu`: steps, steps whose integration interval covers under 90 % of them,
    /// and those intervals' and steps' sums (µs).
    steps: u64,
    short: u64,
    short_dt: f64,
    short_step: f64,
    /// `sensor_combined`: invalid accelerometer samples, the first's message number, and the
    /// range of the valid relative stamps (µs).
    invalid_accel: u64,
    first_invalid: u64,
    relative: Option<(i64, i64)>,
}

impl Seen {
    /// One message: its stamp (µs), integration interval (µs) and accelerometer offset.
    fn observe(&mut self, t: u64, dt: Option<f64>, relative: Option<i64>) {
        self.messages += 1;
        if self.first.is_none() {
            self.first = Some(t);
        } else if let (Some(dt), true) = (dt, t > self.last) {
            let step = (t - self.last) as f64;
            self.steps += 1;
            if dt < 0.9 * step {
                self.short += 1;
                self.short_dt += dt;
                self.short_step += step;
            }
        }
        self.last = t;
        match relative {
            Some(RELATIVE_TIMESTAMP_INVALID) => {
                self.invalid_accel += 1;
                if self.invalid_accel == 1 {
                    self.first_invalid = self.messages;
                }
            }
            Some(r) => {
                let (lo, hi) = self.relative.unwrap_or((r, r));
                self.relative = Some((lo.min(r), hi.max(r)));
            }
            None => {}
        }
    }

    /// The warnings of a topic read: how the logger subsampled it, and whether its
    /// accelerometer samples can be shown (if not, its accelerometer columns are dropped).
    fn cautions(&self, topic: usize, c: &mut Collector) {
        let name = &self.name;
        let mean_step = match self.first {
            Some(f) if self.messages > 1 => {
                (self.last.saturating_sub(f)) as f64 / (self.messages - 1) as f64
            }
            _ => return,
        };
        let other = "read sensor_combined or sensor_gyro_fifo / sensor_accel_fifo (all the \
                     sensor's samples) for them";
        if name == "vehicle_imu" && self.short * 2 > self.steps {
            c.caution(
                topic,
                format!(
                    "subsampled: {name}'s increments (delta_angle_dt, delta_velocity_dt) cover \
                     {:.2} % of the time between its samples (a {:.0} µs integral every {:.0} µs \
                     in {} of {} steps): the logger subsampled the topic, so Allan-variance \
                     noise figures from it are not the sensor's; {other}",
                    100.0 * self.short_dt / self.short_step,
                    self.short_dt / self.short as f64,
                    self.short_step / self.short as f64,
                    self.short,
                    self.steps
                ),
            );
        }
        let rate = 1e6 / mean_step;
        if (name == "sensor_gyro" || name == "sensor_accel") && rate < POINT_SAMPLES_MIN_RATE {
            c.caution(
                topic,
                format!(
                    "subsampled: {name} is logged at {rate:.3} Hz, far below the sensor's rate: \
                     the logger subsampled it (each value one sample), so Allan-variance noise \
                     figures from it are not the sensor's; {other}"
                ),
            );
        }
        if self.invalid_accel > 0 {
            c.drop_accel(topic);
            c.caution(
                topic,
                format!(
                    "{name}: {} of {} messages mark their accelerometer sample invalid \
                     (accelerometer_timestamp_relative = 0x7fffffff; the first is message {}): \
                     the accelerometer columns are left out, the gyro read alone; read \
                     sensor_accel for the accelerometer",
                    self.invalid_accel, self.messages, self.first_invalid
                ),
            );
        } else if let Some((lo, hi)) = self.relative {
            if (hi - lo) as f64 > 0.05 * mean_step {
                c.caution(
                    topic,
                    format!(
                        "{name}: the accelerometer samples are at timestamp + \
                         accelerometer_timestamp_relative, which varies from {lo} to {hi} µs \
                         (the step is {mean_step:.0} µs): the accelerometer columns are put at \
                         the gyro's times"
                    ),
                );
            }
        }
    }
}

/// The ULog reader.
#[derive(Debug)]
pub(crate) struct Ulog {
    header: bool,
    /// Formats: name → their field text.
    formats: HashMap<String, String>,
    subs: ById<Sub>,
    dropouts: (u64, u64),
    unknown_ids: (u64, Option<u64>),
    bad: (u64, Option<u64>),
    /// The flag bits' appended offsets still ahead (ascending, nonzero): where data appended
    /// after the log was written starts (DATA_APPENDED).
    appended: Vec<u64>,
    /// Messages cut by appended data: (their byte, the appended offset).
    cut_by_append: Vec<(u64, u64)>,
}

fn bad(offset: u64, message: String) -> Error {
    Error::BadLog {
        format: FORMAT,
        offset,
        message,
    }
}

/// Flattens format `name` into `out` (field path → field), from offset `base`; returns its size.
fn flatten(
    formats: &HashMap<String, String>,
    name: &str,
    prefix: &str,
    base: usize,
    depth: usize,
    out: &mut HashMap<String, Field>,
) -> std::result::Result<usize, String> {
    if depth > MAX_DEPTH {
        return Err(format!("formats nested over {MAX_DEPTH} deep at {name}"));
    }
    if out.len() > MAX_FIELDS {
        return Err(format!("format {name} has over {MAX_FIELDS} fields"));
    }
    let text = formats
        .get(name)
        .ok_or_else(|| format!("no format {name:?}"))?;
    let mut offset = base;
    for decl in text.split(';').map(str::trim).filter(|d| !d.is_empty()) {
        let (ty, field) = decl
            .split_once(' ')
            .ok_or_else(|| format!("field {decl:?} of {name}"))?;
        let (base_ty, len) = match ty.split_once('[') {
            Some((b, n)) => {
                let n: usize = n
                    .trim_end_matches(']')
                    .parse()
                    .map_err(|_| format!("array {ty:?} of {name}"))?;
                (b, n.min(1 << 16))
            }
            None => (ty, 1),
        };
        let path = format!("{prefix}{}", field.trim());
        if let Some(kind) = Kind::from_name(base_ty) {
            out.insert(path, Field { offset, kind, len });
            offset = offset
                .checked_add(kind.size() * len)
                .ok_or("format too large")?;
        } else {
            for i in 0..len {
                if out.len() > MAX_FIELDS {
                    return Err(format!("format {name} has over {MAX_FIELDS} fields"));
                }
                let sub = if len == 1 {
                    format!("{path}.")
                } else {
                    format!("{path}[{i}].")
                };
                let size = flatten(formats, base_ty, &sub, offset, depth + 1, out)?;
                if size == 0 {
                    break; // elements of no bytes: the rest are the same
                }
                offset = offset.checked_add(size).ok_or("format too large")?;
                if offset > 1 << 20 {
                    return Err(format!("format {name} over 1 MiB"));
                }
            }
        }
        if offset > 1 << 20 {
            return Err(format!("format {name} over 1 MiB"));
        }
    }
    Ok(offset - base)
}

fn layout(
    name: &str,
    fields: &HashMap<String, Field>,
) -> std::result::Result<(Layout, Columns), String> {
    let get = |f: &str| {
        fields
            .get(f)
            .copied()
            .ok_or_else(|| format!("{name} has no field {f}"))
    };
    let three = |f: &str| -> std::result::Result<Vec<(Field, usize)>, String> {
        match fields.get(f) {
            Some(&field) if field.len >= 3 => Ok((0..3).map(|k| (field, k)).collect()),
            _ => ["x", "y", "z"]
                .iter()
                .map(|a| get(&format!("{f}{a}")).map(|x| (x, 0)))
                .collect(),
        }
    };
    let timestamp = get("timestamp")?;
    Ok(match name {
        "sensor_combined" => {
            let mut values = three("gyro_rad")?;
            values.extend(three("accelerometer_m_s2")?);
            (
                Layout::Plain {
                    sample: None,
                    timestamp,
                    values,
                    per: Vec::new(),
                    accel_rel: Some(get("accelerometer_timestamp_relative")?),
                },
                Columns::Both,
            )
        }
        "sensor_gyro" | "sensor_accel" => {
            let values = three("")?;
            let cols = if name == "sensor_gyro" {
                Columns::Gyro
            } else {
                Columns::Accel
            };
            (
                Layout::Plain {
                    sample: Some(get("timestamp_sample")?),
                    timestamp,
                    values,
                    per: Vec::new(),
                    accel_rel: None,
                },
                cols,
            )
        }
        "vehicle_imu" => {
            let mut values = three("delta_angle")?;
            values.extend(three("delta_velocity")?);
            let per = vec![get("delta_angle_dt")?, get("delta_velocity_dt")?];
            (
                Layout::Plain {
                    sample: Some(get("timestamp_sample")?),
                    timestamp,
                    values,
                    per,
                    accel_rel: None,
                },
                Columns::Both,
            )
        }
        _ => {
            let xyz = [get("x")?, get("y")?, get("z")?];
            if xyz.iter().any(|f| f.kind != Kind::I16) {
                return Err(format!("{name}: x, y, z are not int16_t arrays"));
            }
            let cols = if name == "sensor_gyro_fifo" {
                Columns::Gyro
            } else {
                Columns::Accel
            };
            let fifo = Layout::Fifo {
                sample: get("timestamp_sample")?,
                timestamp,
                dt: get("dt")?,
                scale: get("scale")?,
                samples: get("samples")?,
                xyz,
            };
            (fifo, cols)
        }
    })
}

const IMU_NAMES: [&str; 6] = [
    "sensor_combined",
    "sensor_gyro",
    "sensor_accel",
    "vehicle_imu",
    "sensor_gyro_fifo",
    "sensor_accel_fifo",
];

impl Ulog {
    pub(crate) fn new() -> Self {
        Ulog {
            header: false,
            formats: HashMap::new(),
            subs: ById::default(),
            dropouts: (0, 0),
            unknown_ids: (0, None),
            bad: (0, None),
            appended: Vec::new(),
            cut_by_append: Vec::new(),
        }
    }

    fn subscribe(&mut self, body: &[u8], at: u64, c: &mut Collector) -> Result<()> {
        if body.len() < 3 {
            return Err(bad(
                at,
                format!("a subscription message of {} bytes", body.len()),
            ));
        }
        let multi = body[0];
        let id = u16::from_le_bytes([body[1], body[2]]);
        let name = String::from_utf8_lossy(&body[3..]).into_owned();
        let topic_name = if multi == 0 {
            name.clone()
        } else {
            format!("{name}:{multi}")
        };
        let (imu, layout) = if IMU_NAMES.contains(&name.as_str()) {
            let mut fields = HashMap::new();
            match flatten(&self.formats, &name, "", 0, 0, &mut fields)
                .and_then(|_| layout(&name, &fields))
            {
                Ok((l, cols)) => (Some(Ok(cols)), Some(l)),
                Err(why) => (Some(Err(why)), None),
            }
        } else {
            (None, None)
        };
        let topic = c.topic(&topic_name, &name, imu);
        let note = match name.as_str() {
            "vehicle_imu" => Some(
                "vehicle_imu: gyro = delta_angle / delta_angle_dt and accel = delta_velocity / \
                 delta_velocity_dt (the mean rates over each interval)",
            ),
            "sensor_combined" => Some(
                "sensor_combined: the time is the gyro's (timestamp); each accelerometer sample \
                 is at timestamp + accelerometer_timestamp_relative",
            ),
            "sensor_gyro_fifo" | "sensor_accel_fifo" => Some(
                "FIFO samples unpacked: value = x[i] × scale, time = timestamp_sample − \
                 (samples − 1 − i) × dt",
            ),
            _ => None,
        };
        if let Some(note) = note {
            c.note(topic, format!("{topic_name} — {note}"));
        }
        let seen = matches!(layout, Some(Layout::Plain { .. })).then(|| Seen {
            name: name.clone(),
            ..Seen::default()
        });
        self.subs.insert(
            u32::from(id),
            Sub {
                topic,
                layout,
                seen,
            },
        );
        Ok(())
    }

    fn data(&mut self, body: &[u8], at: u64, c: &mut Collector) {
        let Some(id) = body.get(..2).map(|b| u16::from_le_bytes([b[0], b[1]])) else {
            self.bad.0 += 1;
            self.bad.1.get_or_insert(at);
            return;
        };
        let Some(Sub {
            topic,
            layout,
            seen,
        }) = self.subs.get_mut(u32::from(id))
        else {
            self.unknown_ids.0 += 1;
            self.unknown_ids.1.get_or_insert(at);
            return;
        };
        let data = &body[2..];
        let topic = *topic;
        let layout = &*layout;
        let ts = |f: &Field| {
            f.kind
                .read_u64(data, f.offset)
                .map(|t| i64::try_from(t.saturating_mul(1000)).unwrap_or(i64::MAX))
        };
        let log = match layout {
            Some(Layout::Plain { timestamp, .. } | Layout::Fifo { timestamp, .. }) => ts(timestamp),
            None => data.get(..8).map(|b| {
                let mut raw = [0u8; 8];
                raw.copy_from_slice(b);
                i64::try_from(u64::from_le_bytes(raw).saturating_mul(1000)).unwrap_or(i64::MAX)
            }),
        };
        c.message(topic, log.unwrap_or(0));
        if !c.keeps(topic) {
            if let Some(Layout::Fifo { samples, .. }) = layout {
                if let Some(n) = samples.kind.read_u64(data, samples.offset) {
                    c.count_samples(topic, n);
                }
            }
            return;
        }
        let ok = match layout {
            Some(Layout::Plain {
                sample,
                timestamp,
                values,
                per,
                accel_rel,
            }) => (|| {
                let primary = match sample {
                    Some(f) => Some(ts(f)?),
                    None => None,
                };
                let mut v = [0.0; 6];
                for (k, (f, i)) in values.iter().enumerate() {
                    let x = f.kind.read(data, f.offset + i * f.kind.size())?;
                    v[k] = match per.get(k / 3) {
                        Some(d) => {
                            let dt = d.kind.read(data, d.offset)?;
                            if dt <= 0.0 {
                                return None;
                            }
                            x / (dt * 1e-6)
                        }
                        None => x,
                    };
                }
                if let Some(seen) = seen.as_mut() {
                    let stamp = sample.as_ref().unwrap_or(timestamp);
                    let t = stamp.kind.read_u64(data, stamp.offset)?;
                    let mut dt = None;
                    for d in per.iter() {
                        let x = d.kind.read(data, d.offset)?;
                        dt = Some(dt.map_or(x, |m: f64| m.min(x)));
                    }
                    let rel = match accel_rel {
                        Some(f) => Some(f.kind.read(data, f.offset)? as i64),
                        None => None,
                    };
                    seen.observe(t, dt, rel);
                }
                c.sample(topic, primary, log?, &v[..values.len()]);
                Some(())
            })(),
            Some(Layout::Fifo {
                sample,
                dt,
                scale,
                samples,
                xyz,
                ..
            }) => (|| {
                let newest = ts(sample)?;
                let dt = dt.kind.read(data, dt.offset)?;
                let scale = scale.kind.read(data, scale.offset)?;
                let n = samples.kind.read(data, samples.offset)? as usize;
                if n > xyz[0].len.min(xyz[1].len).min(xyz[2].len) || !(dt.is_finite() && dt >= 0.0)
                {
                    return None;
                }
                for i in 0..n {
                    let back = ((n - 1 - i) as f64 * dt * 1000.0).round() as i64;
                    let mut v = [0.0; 3];
                    for (a, f) in xyz.iter().enumerate() {
                        v[a] = f.kind.read(data, f.offset + 2 * i)? * scale;
                    }
                    c.sample(topic, Some(newest.saturating_sub(back)), log?, &v);
                }
                Some(())
            })(),
            None => Some(()),
        };
        if ok.is_none() {
            self.bad.0 += 1;
            self.bad.1.get_or_insert(at);
        }
    }

    fn message(&mut self, kind: u8, body: &[u8], at: u64, c: &mut Collector) -> Result<()> {
        match kind {
            b'D' => self.data(body, at, c),
            b'F' => {
                let text = String::from_utf8_lossy(body);
                let (name, fields) = text
                    .split_once(':')
                    .ok_or_else(|| bad(at, "a format message without `:`".into()))?;
                self.formats.insert(name.to_owned(), fields.to_owned());
            }
            b'A' => self.subscribe(body, at, c)?,
            b'B' => {
                let incompat = body.get(8..16).unwrap_or(&[]);
                if incompat
                    .iter()
                    .enumerate()
                    .any(|(i, &b)| b & if i == 0 { !1 } else { 0xFF } != 0)
                {
                    return Err(bad(at, format!("unknown incompatible flags {incompat:?}")));
                }
                if incompat.first().is_some_and(|b| b & 1 != 0) {
                    let mut offsets: Vec<u64> = (0..3)
                        .filter_map(|k| le_bytes::<8>(body, 16 + 8 * k).map(u64::from_le_bytes))
                        .filter(|&o| o > at)
                        .collect();
                    offsets.sort_unstable();
                    self.appended = offsets;
                }
            }
            b'O' => {
                self.dropouts.0 += 1;
                self.dropouts.1 += u64::from(
                    body.get(..2)
                        .map_or(0, |b| u16::from_le_bytes([b[0], b[1]])),
                );
            }
            b'I' | b'M' | b'P' | b'Q' | b'R' | b'L' | b'C' | b'S' => {}
            other => {
                return Err(bad(
                    at,
                    format!(
                        "a message of unknown type {other:#04x} ({} bytes)",
                        body.len()
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Format for Ulog {
    fn step(&mut self, data: &[u8], at: u64, c: &mut Collector) -> Result<Step> {
        if !self.header {
            if data.len() < HEADER {
                return Ok(Step::NeedMore);
            }
            if data[7] != 1 {
                return Err(bad(
                    7,
                    format!("ULog version {}; version 1 is read", data[7]),
                ));
            }
            self.header = true;
            return Ok(Step::Consumed(HEADER));
        }
        // As many whole messages as there are.
        let mut pos = 0usize;
        while let Some(h) = data.get(pos..pos + 3) {
            let size = usize::from(u16::from_le_bytes([h[0], h[1]]));
            let here = at + pos as u64;
            if let Some(&next) = self.appended.first() {
                if here >= next {
                    self.appended.remove(0);
                    continue;
                }
                if here + 3 + size as u64 > next {
                    // The log was cut inside this message and data appended after it (as
                    // pyulog reads it): the cut message is dropped, the reading goes on there.
                    self.cut_by_append.push((here, next));
                    self.appended.remove(0);
                    return Ok(Step::Seek(next));
                }
            }
            let Some(body) = data.get(pos + 3..pos + 3 + size) else {
                break;
            };
            self.message(h[2], body, at + pos as u64, c)?;
            pos += 3 + size;
        }
        Ok(if pos == 0 {
            Step::NeedMore
        } else {
            Step::Consumed(pos)
        })
    }

    fn end(&mut self, left: &[u8], at: u64, c: &mut Collector) -> Result<()> {
        if self.dropouts.0 > 0 {
            c.warnings.push(format!(
                "the logger dropped data {} times ({} ms in all): expect gaps",
                self.dropouts.0, self.dropouts.1
            ));
        }
        if let (n, Some(first)) = self.unknown_ids {
            c.warnings.push(format!(
                "{n} data messages of no subscription were skipped; the first at byte {first}"
            ));
        }
        for sub in self.subs.values() {
            if let Some(seen) = &sub.seen {
                seen.cautions(sub.topic, c);
            }
        }
        for (cut, next) in &self.cut_by_append {
            c.warnings.push(format!(
                "the log was cut at byte {cut}, inside a message, and data appended at byte \
                 {next} (ULog appended data): the cut message was dropped and the reading went \
                 on at byte {next}"
            ));
        }
        if let (n, Some(first)) = self.bad {
            c.warnings.push(format!(
                "{n} IMU messages could not be read and were skipped; the first at byte {first}"
            ));
        }
        if !left.is_empty() || !self.header {
            c.warnings.push(format!(
                "the file ends inside a message at byte {at} ({} bytes of it present): it is cut \
                 short, the messages before byte {at} were read",
                left.len()
            ));
        }
        Ok(())
    }
}
