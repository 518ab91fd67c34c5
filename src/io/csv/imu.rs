//! What each CSV column holds, from its name: role (gyro, accelerometer, time, other), axis and
//! unit, and the file's layout when it is a known one (issue 19, points 1, 2 and 6).
//!
//! A name is read case-insensitively as `<sensor><axis>` with an optional unit tag, bracketed
//! (`gyro_x [rad/s]`, `w_RS_S_x [rad s^-1]`, `Gyroscope x (rad/s)`) or suffixed (`gyro_x_dps`,
//! `acc_x_mps2`). Sensors: gyro `g`, `gyr`, `gyro`, `gyroscope`, `w`, `omega`, `rot`,
//! `angular_velocity`, `angvel`, `w_RS_S`; accelerometer `a`, `acc`, `accel`, `acceleration`,
//! `linear_acceleration`, `alpha` (Kalibr's CSV name for specific force), `a_RS_S`; increments
//! (angle or velocity per sample: issue 19 point 6) `dtheta`, `delta_angle`, `dang`, `dv`,
//! `delta_vel`. A unit is the text a person writes (`"rad/s"`, `"deg/h"`, `"m/s^2"`, `"g"`; for
//! increments `"rad"`, `"deg"`, `"m/s"`); one the name does not give stays `None`, never a guess,
//! and one that does not fit the column (`gyro_x [m/s^2]`) is dropped with a warning. Bare `x`,
//! `y`, `z` are gyro or accelerometer axes only with a cue: a rate or specific-force unit tag
//! (not an angle or a velocity: `x [deg]` is mostly an orientation), or the file name
//! (`Gyroscope.csv`); otherwise they are `other`, with a warning that asks. An angular
//! acceleration (`angular_acceleration_x`, `ang_acc_y`) is no accelerometer. The axis letter may
//! come first, as MAVLink writes it (`xgyro`, `yacc`). An index names the
//! axis (`gyro[0]`); PX4's `ulog2csv` fields (`gyro_rad[0]`, `accelerometer_m_s2[1]`,
//! `delta_angle[2]`, `delta_velocity[0]`) carry the units PX4 defines for them.
//!
//! Layouts, each stated in a warning with its evidence: EuRoC/ASL (`#timestamp [ns]`,
//! `w_RS_S_*`, `a_RS_S_*`), Kalibr's IMU CSV (`timestamp,omega_*,alpha_*`), the Sensor Logger
//! phone apps (`time` in ns since 1970, `seconds_elapsed`, `z,y,x`; one file per sensor) and
//! phyphox (`"Time (s)";"Gyroscope x (rad/s)"`, `;` and decimal commas), PX4's `ulog2csv`
//! (`timestamp`, `gyro_rad[0]`, …).

use serde::Serialize;

use crate::io::columns::{Axis, ColumnInfo, Role};

/// A known CSV layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Layout {
    /// The EuRoC MAV / ASL dataset format: `#timestamp [ns],w_RS_S_x [rad s^-1],…`.
    Euroc,
    /// Kalibr's IMU CSV: `timestamp,omega_x,omega_y,omega_z,alpha_x,alpha_y,alpha_z` (ns).
    Kalibr,
    /// The Sensor Logger phone apps (Android, iOS): `time,seconds_elapsed,z,y,x`.
    SensorLogger,
    /// phyphox exports: `"Time (s)","Gyroscope x (rad/s)",…`.
    Phyphox,
    /// PX4's `ulog2csv` of `sensor_combined` or `vehicle_imu`: `timestamp` (µs since boot),
    /// `gyro_rad[0]`, `accelerometer_m_s2[0]`, `delta_angle[0]`, `delta_velocity[0]`, ….
    Px4,
}

/// What a sensor name says the column measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sensor {
    Gyro,
    Accel,
    /// Angle per sample.
    GyroIncrement,
    /// Velocity per sample.
    AccelIncrement,
    /// A bare `x`, `y` or `z`.
    Bare,
}

/// What a unit measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Rate,
    Angle,
    Accel,
    Velocity,
}

const GYRO: [&str; 15] = [
    "g",
    "gyr",
    "gyro",
    "gyros",
    "gyroscope",
    "w",
    "omega",
    "rot",
    "angular_velocity",
    "angular_rate",
    "w_rs_s",
    "rotation_rate",
    "rotationrate",
    "angvel",
    "ang_vel",
];
const ACCEL: [&str; 12] = [
    "a",
    "acc",
    "accel",
    "accl",
    "acceleration",
    "accelerometer",
    "linear_acceleration",
    "alpha",
    "a_rs_s",
    "lin_acc",
    "user_acceleration",
    "useracceleration",
];
const GYRO_INCREMENT: [&str; 8] = [
    "dtheta",
    "d_theta",
    "delta_theta",
    "delta_angle",
    "dang",
    "d_ang",
    "dangle",
    "delta_ang",
];
const ACCEL_INCREMENT: [&str; 7] = [
    "dv",
    "d_v",
    "delta_v",
    "delta_vel",
    "delta_velocity",
    "dvel",
    "d_vel",
];

/// Unit tags as written after `_` at the end of a name, with the unit they name.
const SUFFIXES: [(&str, &str); 17] = [
    ("_rad_s", "rad/s"),
    ("_dps", "deg/s"),
    ("_deg_s", "deg/s"),
    ("_deg_h", "deg/h"),
    ("_dph", "deg/h"),
    ("_mps2", "m/s^2"),
    ("_m_s2", "m/s^2"),
    ("_ms2", "m/s^2"),
    ("_mg", "mg"),
    ("_ug", "ug"),
    ("_g", "g"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_mps", "m/s"),
    ("_m_s", "m/s"),
    ("_rads", "rad/s"),
    ("_degs", "deg/s"),
];

/// A unit tag (lower case, blanks collapsed) as the unit it names and what that measures.
fn canonical_unit(tag: &str) -> Option<(&'static str, Kind)> {
    let key: String = tag
        .replace("**", "^")
        .replace("⁻¹", "^-1")
        .replace("⁻²", "^-2")
        .replace('²', "^2")
        .replace('°', "deg")
        .replace(['µ', 'μ'], "u")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace(" / ", "/")
        .replace(" /", "/")
        .replace("/ ", "/");
    let found = match key.as_str() {
        "rad/s" | "rad/sec" | "rad s^-1" | "rad s-1" | "rad*s^-1" | "rad_s" | "rad.s^-1" => {
            ("rad/s", Kind::Rate)
        }
        "deg/s" | "deg/sec" | "deg s^-1" | "deg s-1" | "dps" | "deg_s" | "degrees/s" => {
            ("deg/s", Kind::Rate)
        }
        "deg/h" | "deg/hr" | "deg h^-1" | "deg h-1" | "dph" | "deg_h" | "degrees/h" => {
            ("deg/h", Kind::Rate)
        }
        "m/s^2" | "m/s2" | "m s^-2" | "m s-2" | "m/s/s" | "mps2" | "m_s2" | "m/sec^2"
        | "m.s^-2" => ("m/s^2", Kind::Accel),
        "g" => ("g", Kind::Accel),
        "mg" | "milli-g" => ("mg", Kind::Accel),
        "ug" | "micro-g" => ("ug", Kind::Accel),
        "rad" => ("rad", Kind::Angle),
        "deg" | "degrees" => ("deg", Kind::Angle),
        "m/s" | "m s^-1" | "m s-1" | "mps" | "m_s" | "m.s^-1" => ("m/s", Kind::Velocity),
        _ => return None,
    };
    Some(found)
}

/// Whether a unit of `kind` fits a column of `sensor`.
fn fits(sensor: Sensor, kind: Kind) -> bool {
    matches!(
        (sensor, kind),
        (Sensor::Gyro, Kind::Rate)
            | (Sensor::Accel, Kind::Accel)
            | (Sensor::GyroIncrement, Kind::Angle)
            | (Sensor::AccelIncrement, Kind::Velocity)
            | (Sensor::Bare, _)
    )
}

/// A name (lower case, no unit) as sensor and axis: `gyro_x`, `gx`, `angular_velocity.x`.
fn sensor_axis(base: &str) -> Option<(Sensor, Axis)> {
    let tokens = tokens(base);
    let (last, init) = tokens.split_last()?;
    let axis = |c: &str| match c {
        "x" => Some(Axis::X),
        "y" => Some(Axis::Y),
        "z" => Some(Axis::Z),
        _ => None,
    };
    if let Some(a) = axis(last) {
        if init.is_empty() {
            return Some((Sensor::Bare, a));
        }
        return stem_sensor(init).map(|s| (s, a));
    }
    // The axis letter joined to the sensor: `gx`, `accx`, `gyrox`.
    let split = last.len().checked_sub(1)?;
    let (stem, letter) = (last.get(..split)?, last.get(split..)?);
    if let (Some(a), false) = (axis(letter), stem.is_empty()) {
        let mut joined: Vec<&str> = init.to_vec();
        joined.push(stem);
        if let Some(sensor) = stem_sensor(&joined) {
            return Some((sensor, a));
        }
    }
    // The axis letter first, as MAVLink writes them: `xgyro`, `yacc` (a stem of three letters
    // or more, so that `xa` or `yaw` name nothing).
    let (letter, stem) = (last.get(..1)?, last.get(1..)?);
    let a = axis(letter)?;
    (init.is_empty() && stem.len() >= 3)
        .then(|| stem_sensor(&[stem]))
        .flatten()
        .map(|s| (s, a))
}

/// The words of a name.
fn tokens(base: &str) -> Vec<&str> {
    base.split(['_', '.', ' ', '-', ':', '/'])
        .filter(|t| !t.is_empty())
        .collect()
}

/// The sensor a stem names: the whole stem, else its end (three letters or more: `imu0_gyro`).
fn stem_sensor(tokens: &[&str]) -> Option<Sensor> {
    let lookup = |s: &str| {
        if GYRO.contains(&s) {
            Some(Sensor::Gyro)
        } else if ACCEL.contains(&s) {
            Some(Sensor::Accel)
        } else if GYRO_INCREMENT.contains(&s) {
            Some(Sensor::GyroIncrement)
        } else if ACCEL_INCREMENT.contains(&s) {
            Some(Sensor::AccelIncrement)
        } else {
            None
        }
    };
    let (i, sensor) = (0..tokens.len()).find_map(|i| {
        let stem = tokens.get(i..)?.join("_");
        (i == 0 || stem.len() >= 3)
            .then(|| lookup(&stem))
            .flatten()
            .map(|sensor| (i, sensor))
    })?;
    // `angular_acceleration_x`, `ang_acc_y`: a rate of the angular rate, not a specific force.
    let angular = i > 0 && ANGULAR.contains(&tokens[i - 1]);
    (!(angular && sensor == Sensor::Accel)).then_some(sensor)
}

/// Words that make an acceleration angular.
const ANGULAR: [&str; 4] = ["angular", "ang", "rotational", "rot"];

/// PX4's vector fields as `ulog2csv` writes them (`gyro_rad[0]`, the index the axis), with the
/// sensor and the unit PX4 defines for them (uORB `sensor_combined`, `vehicle_imu`).
const PX4_FIELDS: [(&str, Sensor, &str); 4] = [
    ("gyro_rad", Sensor::Gyro, "rad/s"),
    ("accelerometer_m_s2", Sensor::Accel, "m/s^2"),
    ("delta_angle", Sensor::GyroIncrement, "rad"),
    ("delta_velocity", Sensor::AccelIncrement, "m/s"),
];

/// A name ending in an index `[0]`, `[1]`, `[2]` (or `(0)` …) as its base and axis.
fn indexed(lower: &str) -> Option<(&str, Axis)> {
    let (base, rest) = lower.rsplit_once(['[', '('])?;
    let axis = match rest.trim_end_matches([']', ')']).trim() {
        "0" => Axis::X,
        "1" => Axis::Y,
        "2" => Axis::Z,
        _ => return None,
    };
    Some((base.trim(), axis))
}

/// What one name says, before any file-level cue.
#[derive(Debug, Clone, PartialEq)]
struct Named {
    sensor: Sensor,
    axis: Axis,
    /// The unit the tag names, when it fits.
    unit: Option<&'static str>,
    /// A tag that names a unit that does not fit the column.
    misfit: Option<&'static str>,
}

/// Reads a column name: its sensor, axis and unit (see the module docs).
fn read_name(name: &str) -> Option<Named> {
    let lower = name.trim().to_lowercase();
    if let Some((base, axis)) = indexed(&lower) {
        if let Some(&(_, sensor, unit)) = PX4_FIELDS.iter().find(|f| f.0 == base) {
            return Some(Named {
                sensor,
                axis,
                unit: Some(unit),
                misfit: None,
            });
        }
        // `gyro[0]`, `imu_acc[2]`: the sensor from the base, no unit.
        let sensor = stem_sensor(&tokens(base))?;
        return Some(Named {
            sensor,
            axis,
            unit: None,
            misfit: None,
        });
    }
    let (base, tag) = match lower.find(['[', '(']) {
        Some(open) => {
            let tag = lower[open + 1..].trim_end().trim_end_matches([']', ')']);
            (lower[..open].trim().to_owned(), Some(tag.trim().to_owned()))
        }
        None => (lower.clone(), None),
    };
    let (sensor, axis, unit) = match (tag, sensor_axis(&base)) {
        (Some(tag), Some((sensor, axis))) => (sensor, axis, canonical_unit(&tag)),
        (Some(_), None) => return None,
        (None, found) => {
            let suffixed = SUFFIXES.iter().find_map(|&(suffix, unit)| {
                let (s, a) = sensor_axis(base.strip_suffix(suffix)?)?;
                Some((s, a, canonical_unit(unit)))
            });
            match (suffixed, found) {
                (Some(s), _) => s,
                (None, Some((s, a))) => (s, a, None),
                (None, None) => return None,
            }
        }
    };
    let mut named = Named {
        sensor,
        axis,
        unit: None,
        misfit: None,
    };
    if let Some((unit, kind)) = unit {
        if fits(sensor, kind) {
            named.unit = Some(unit);
            if sensor == Sensor::Bare {
                // The unit is the cue: a rate is a gyro, a specific force an accelerometer. An
                // angle or a velocity is not: `x [deg]` is far more often an orientation, `x
                // [m/s]` a velocity, than an increment per sample; the user says.
                match kind {
                    Kind::Rate => named.sensor = Sensor::Gyro,
                    Kind::Accel => named.sensor = Sensor::Accel,
                    Kind::Angle | Kind::Velocity => named.unit = None,
                }
            }
        } else {
            named.misfit = Some(unit);
        }
    }
    Some(named)
}

/// The result of reading the header.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Detected {
    /// Per column.
    pub info: Vec<ColumnInfo>,
    pub layout: Option<Layout>,
    pub warnings: Vec<String>,
}

/// What the header says: every column's role, axis and unit, and the layout.
///
/// `time` is the time column and its unit (`"s"`, `"ms"`, `"us"`, `"ns"`) as the time analysis
/// found them; `is_time` tells other time-named columns; `file_name` is a cue for bare axes.
pub(super) fn detect(
    names: &[String],
    time: Option<(usize, &'static str)>,
    is_time: impl Fn(&str) -> Option<Option<&'static str>>,
    semicolon: bool,
    file_name: Option<&str>,
) -> Detected {
    let read: Vec<Option<Named>> = names.iter().map(|n| read_name(n)).collect();
    let mut warnings = Vec::new();
    let layout = layout(names, &read, semicolon, &mut warnings);
    let cue = file_cue(file_name);
    let mut info = Vec::with_capacity(names.len());
    let mut unitless = Vec::new();
    let mut misfits = Vec::new();
    let mut bare = Vec::new();
    let mut increments = Vec::new();
    let mut alpha = Vec::new();
    for (i, (name, named)) in names.iter().zip(&read).enumerate() {
        if let Some((_, unit)) = time.filter(|&(t, _)| t == i) {
            info.push(ColumnInfo::new(Role::Time, None, Some(unit)));
            continue;
        }
        if let Some(unit) = is_time(name) {
            info.push(ColumnInfo::new(Role::Time, None, unit));
            continue;
        }
        let Some(named) = named else {
            info.push(ColumnInfo::new(Role::Other, None, None));
            continue;
        };
        let sensor = match (named.sensor, cue) {
            (Sensor::Bare, Some(cue)) => cue,
            (sensor, _) => sensor,
        };
        let role = match sensor {
            Sensor::Gyro | Sensor::GyroIncrement => Role::Gyro,
            Sensor::Accel | Sensor::AccelIncrement => Role::Accel,
            Sensor::Bare => {
                bare.push(name.as_str());
                info.push(ColumnInfo::new(Role::Other, Some(named.axis), None));
                continue;
            }
        };
        if let Some(unit) = named.misfit {
            misfits.push(format!("`{name}` ({unit})"));
        } else if named.unit.is_none() {
            unitless.push(name.as_str());
        }
        if matches!(sensor, Sensor::GyroIncrement | Sensor::AccelIncrement) {
            increments.push(name.as_str());
        }
        if layout != Some(Layout::Kalibr) && name.trim().to_lowercase().starts_with("alpha") {
            alpha.push(name.as_str());
        }
        info.push(ColumnInfo::new(role, Some(named.axis), named.unit));
    }
    explain(
        &mut warnings,
        &bare,
        &unitless,
        &misfits,
        &increments,
        &alpha,
        file_name,
    );
    Detected {
        info,
        layout,
        warnings,
    }
}

/// The warnings for what the names leave open.
fn explain(
    warnings: &mut Vec<String>,
    bare: &[&str],
    unitless: &[&str],
    misfits: &[String],
    increments: &[&str],
    alpha: &[&str],
    file_name: Option<&str>,
) {
    if !bare.is_empty() {
        let from = file_name.map_or(String::new(), |f| {
            format!(" (nor does the file name {f:?})")
        });
        warnings.push(format!(
            "columns {} name an axis but no sensor{from}: which sensor are they? Their role is \
             'other' until you say (name them gyro_x … or acc_x …, add a unit such as `x \
             [rad/s]`, or give the file name, e.g. Gyroscope.csv)",
            bare.join(", ")
        ));
    }
    if !unitless.is_empty() {
        warnings.push(format!(
            "columns {} name no unit (e.g. `gyro_x [rad/s]`, `gyro_x_dps`, `acc_x [m/s^2]`): \
             their unit is unknown; set it",
            unitless.join(", ")
        ));
    }
    if !misfits.is_empty() {
        warnings.push(format!(
            "the unit of {} does not fit the column (a gyro rate takes rad/s, deg/s or deg/h; an \
             accelerometer m/s^2, g, mg or ug; increments rad, deg or m/s): it was not used",
            misfits.join(", ")
        ));
    }
    if !increments.is_empty() {
        warnings.push(format!(
            "columns {} are increments (angle or velocity integrated over one sample), not \
             rates: divide by the sample interval for a rate",
            increments.join(", ")
        ));
    }
    if !alpha.is_empty() {
        warnings.push(format!(
            "columns {} were read as accelerometer axes (Kalibr's CSV names specific force \
             alpha); rename them if they are angular accelerations",
            alpha.join(", ")
        ));
    }
}

/// The sensor a file name names: `Gyroscope.csv`, `imu_accel.csv`.
fn file_cue(file_name: Option<&str>) -> Option<Sensor> {
    let lower = file_name?.to_lowercase();
    let stem = lower.rsplit(['/', '\\']).next().unwrap_or(&lower);
    let gyro = stem.contains("gyro");
    let accel = stem.contains("accel");
    match (gyro, accel) {
        (true, false) => Some(Sensor::Gyro),
        (false, true) => Some(Sensor::Accel),
        _ => None,
    }
}

/// Whether the names are those of PX4's `ulog2csv` (a `timestamp` and a PX4 vector field).
pub(super) fn is_px4(names: &[String]) -> bool {
    let lower: Vec<String> = names.iter().map(|n| n.trim().to_lowercase()).collect();
    lower.iter().any(|n| n == "timestamp") && !px4_fields(&lower).is_empty()
}

/// The PX4 vector fields among the (lower-case) names.
fn px4_fields(lower: &[String]) -> Vec<&'static str> {
    PX4_FIELDS
        .iter()
        .map(|f| f.0)
        .filter(|field| {
            lower
                .iter()
                .any(|n| indexed(n).is_some_and(|(b, _)| b == *field))
        })
        .collect()
}

/// The layout the names show, with a warning giving the evidence.
fn layout(
    names: &[String],
    read: &[Option<Named>],
    semicolon: bool,
    warnings: &mut Vec<String>,
) -> Option<Layout> {
    let lower: Vec<String> = names.iter().map(|n| n.trim().to_lowercase()).collect();
    let has = |name: &str| lower.iter().any(|n| n == name);
    let shown = || {
        let mut s: Vec<&str> = names.iter().take(8).map(String::as_str).collect();
        if names.len() > 8 {
            s.push("…");
        }
        s.join(",")
    };
    if lower
        .iter()
        .any(|n| n.starts_with("w_rs_s_") || n.starts_with("a_rs_s_"))
    {
        warnings.push(format!(
            "layout: EuRoC/ASL (the header `{}` has its w_RS_S_* / a_RS_S_* columns, body-frame \
             gyro and accelerometer, and ns time stamps)",
            shown()
        ));
        return Some(Layout::Euroc);
    }
    if has("timestamp") && (has("omega_x") || has("alpha_x")) {
        warnings.push(format!(
            "layout: Kalibr IMU CSV (the header `{}`: omega_* gyro, alpha_* accelerometer; \
             Kalibr writes its time stamps in ns). Kalibr means rad/s and m/s^2, but the file \
             names no unit, so the units are left unset",
            shown()
        ));
        return Some(Layout::Kalibr);
    }
    let px4 = px4_fields(&lower);
    if has("timestamp") && !px4.is_empty() {
        warnings.push(format!(
            "layout: PX4 ulog2csv export (the header `{}`: `timestamp`, and {} with the axis as \
             the index [0], [1], [2], in the units PX4 defines for them: gyro_rad rad/s, \
             accelerometer_m_s2 m/s^2, delta_angle rad, delta_velocity m/s)",
            shown(),
            px4.join(", ")
        ));
        return Some(Layout::Px4);
    }
    let bare = read
        .iter()
        .filter(|n| n.as_ref().is_some_and(|n| n.sensor == Sensor::Bare))
        .count();
    if has("seconds_elapsed") && bare > 0 {
        warnings.push(format!(
            "layout: Sensor Logger phone app (the header `{}`: `time` in ns since 1970, \
             `seconds_elapsed`, axes by name in any order; one file per sensor, so the axes \
             name no sensor)",
            shown()
        ));
        return Some(Layout::SensorLogger);
    }
    let phyphox = lower.iter().any(|n| {
        ["gyroscope ", "acceleration ", "linear acceleration "]
            .iter()
            .any(|p| n.strip_prefix(p).is_some_and(|r| r.contains('(')))
    });
    if phyphox && has("time (s)") {
        let separator = if semicolon {
            "; fields separated by ';', so a decimal comma is read as a decimal point"
        } else {
            ""
        };
        warnings.push(format!(
            "layout: phyphox (the header `{}`: `Time (s)` and sensor columns with their units \
             in parentheses{separator})",
            shown()
        ));
        return Some(Layout::Phyphox);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(name: &str) -> (Option<Sensor>, Option<Axis>, Option<&'static str>) {
        match read_name(name) {
            Some(n) => (Some(n.sensor), Some(n.axis), n.unit),
            None => (None, None, None),
        }
    }

    #[test]
    fn gyro_names() {
        for (name, axis, unit) in [
            ("gx", Axis::X, None),
            ("GY", Axis::Y, None),
            ("gyro_x", Axis::X, None),
            ("gyr_z", Axis::Z, None),
            ("wx", Axis::X, None),
            ("omega_y", Axis::Y, None),
            ("w_RS_S_x [rad s^-1]", Axis::X, Some("rad/s")),
            ("angular_velocity.x", Axis::X, None),
            ("rot_z", Axis::Z, None),
            ("Gyro X [deg/h]", Axis::X, Some("deg/h")),
            ("gyro_x (deg/s)", Axis::X, Some("deg/s")),
            ("gyro_x [rad/s]", Axis::X, Some("rad/s")),
            ("gyro_x_rad_s", Axis::X, Some("rad/s")),
            ("gyro_y_dps", Axis::Y, Some("deg/s")),
            ("gyro_z_deg_s", Axis::Z, Some("deg/s")),
            ("gx_deg_h", Axis::X, Some("deg/h")),
            ("Gyroscope x (rad/s)", Axis::X, Some("rad/s")),
            ("imu0_gyro_x", Axis::X, None),
            ("gyrox", Axis::X, None),
            ("x [rad/s]", Axis::X, Some("rad/s")),
            ("gyro_x [°/s]", Axis::X, Some("deg/s")),
        ] {
            assert_eq!(info(name), (Some(Sensor::Gyro), Some(axis), unit), "{name}");
        }
    }

    #[test]
    fn accel_names() {
        for (name, axis, unit) in [
            ("ax", Axis::X, None),
            ("acc_x", Axis::X, None),
            ("accel_y", Axis::Y, None),
            ("acc_x_mps2", Axis::X, Some("m/s^2")),
            ("acc_z_m_s2", Axis::Z, Some("m/s^2")),
            ("alpha_x", Axis::X, None),
            ("a_RS_S_y [m s^-2]", Axis::Y, Some("m/s^2")),
            ("linear_acceleration.z", Axis::Z, None),
            ("acc_x_g", Axis::X, Some("g")),
            ("acc_x_mg", Axis::X, Some("mg")),
            ("acc_x_ug", Axis::X, Some("ug")),
            ("Acceleration y (m/s^2)", Axis::Y, Some("m/s^2")),
            ("Linear Acceleration z (m/s^2)", Axis::Z, Some("m/s^2")),
            ("acc_x [m/s²]", Axis::X, Some("m/s^2")),
            ("z (m/s^2)", Axis::Z, Some("m/s^2")),
        ] {
            assert_eq!(
                info(name),
                (Some(Sensor::Accel), Some(axis), unit),
                "{name}"
            );
        }
    }

    #[test]
    fn increments_bare_axes_and_others() {
        for (name, sensor, unit) in [
            ("dtheta_x", Sensor::GyroIncrement, None),
            ("delta_angle_y [rad]", Sensor::GyroIncrement, Some("rad")),
            ("dang_z_deg", Sensor::GyroIncrement, Some("deg")),
            ("dv_x", Sensor::AccelIncrement, None),
            ("delta_vel_y [m/s]", Sensor::AccelIncrement, Some("m/s")),
            ("dv_z_mps", Sensor::AccelIncrement, Some("m/s")),
            ("x", Sensor::Bare, None),
            ("Z", Sensor::Bare, None),
        ] {
            assert_eq!(info(name).0, Some(sensor), "{name}");
            assert_eq!(info(name).2, unit, "{name}");
        }
        for name in [
            "mag_x",
            "qx",
            "temperature",
            "time",
            "vel_x",
            "pos_y",
            "roll",
        ] {
            assert_eq!(info(name).0, None, "{name}");
        }
        // A tag naming a unit that does not fit: kept out.
        let n = read_name("gyro_x [m/s^2]").unwrap();
        assert_eq!((n.unit, n.misfit), (None, Some("m/s^2")));
        // A tag naming no known unit: no unit, no guess.
        assert_eq!(info("gyro_x [LSB]").2, None);
    }

    #[test]
    fn indexed_and_px4_names() {
        for (name, sensor, axis, unit) in [
            ("gyro_rad[0]", Sensor::Gyro, Axis::X, Some("rad/s")),
            ("gyro_rad[2]", Sensor::Gyro, Axis::Z, Some("rad/s")),
            (
                "accelerometer_m_s2[1]",
                Sensor::Accel,
                Axis::Y,
                Some("m/s^2"),
            ),
            (
                "delta_angle[0]",
                Sensor::GyroIncrement,
                Axis::X,
                Some("rad"),
            ),
            (
                "delta_velocity[2]",
                Sensor::AccelIncrement,
                Axis::Z,
                Some("m/s"),
            ),
            ("gyro[1]", Sensor::Gyro, Axis::Y, None),
            ("imu_acc(2)", Sensor::Accel, Axis::Z, None),
        ] {
            assert_eq!(info(name), (Some(sensor), Some(axis), unit), "{name}");
        }
        // An index past the three axes, or on no sensor, names no axis.
        for name in ["gyro_rad[3]", "q[0]", "accelerometer_clipping[0]"] {
            assert_eq!(info(name).0, None, "{name}");
        }
        let names: Vec<String> = [
            "timestamp",
            "gyro_rad[0]",
            "gyro_rad[1]",
            "gyro_rad[2]",
            "gyro_integral_dt",
            "accelerometer_timestamp_relative",
            "accelerometer_m_s2[0]",
            "accelerometer_m_s2[1]",
            "accelerometer_m_s2[2]",
        ]
        .map(String::from)
        .to_vec();
        let d = detect(&names, None, |_| None, false, None);
        assert_eq!(d.layout, Some(Layout::Px4));
        assert!(d.warnings[0].contains("PX4 ulog2csv"), "{:?}", d.warnings);
        let roles: Vec<Role> = d.info.iter().map(|i| i.role).collect();
        assert_eq!(roles[1..4], [Role::Gyro; 3]);
        assert_eq!(roles[6..9], [Role::Accel; 3]);
        assert_eq!(roles[4], Role::Other);
    }

    #[test]
    fn mavlink_and_other_spellings() {
        for (name, sensor, axis, unit) in [
            ("xgyro", Sensor::Gyro, Axis::X, None),
            ("zgyro", Sensor::Gyro, Axis::Z, None),
            ("yacc", Sensor::Accel, Axis::Y, None),
            ("AngVel_X", Sensor::Gyro, Axis::X, None),
            ("ang_vel_y", Sensor::Gyro, Axis::Y, None),
            ("acc_x_ms2", Sensor::Accel, Axis::X, Some("m/s^2")),
        ] {
            assert_eq!(info(name), (Some(sensor), Some(axis), unit), "{name}");
        }
        for name in ["yaw", "xa", "xmag", "zabs", "x_gyro_extra"] {
            assert_eq!(info(name).0, None, "{name}");
        }
    }

    #[test]
    fn angular_accelerations_are_not_accelerometers() {
        for name in [
            "angular_acceleration_x",
            "ang_acc_y",
            "angular_acceleration.z",
            "rot_accel_x",
        ] {
            assert_eq!(info(name).0, None, "{name}");
        }
        assert_eq!(info("linear_acceleration.x").0, Some(Sensor::Accel));
    }

    #[test]
    fn a_bare_axis_with_an_angle_or_a_velocity_is_not_taken_for_an_increment() {
        for name in ["x [deg]", "y [rad]", "z [m/s]", "x (deg)"] {
            assert_eq!(
                info(name),
                (
                    Some(Sensor::Bare),
                    Some(read_name(name).unwrap().axis),
                    None
                ),
                "{name}"
            );
        }
        let names: Vec<String> = ["time", "x [deg]", "y [deg]", "z [deg]"]
            .map(String::from)
            .to_vec();
        let d = detect(&names, Some((0, "s")), |_| None, false, None);
        assert!(
            d.info[1..]
                .iter()
                .all(|i| i.role == Role::Other && i.unit.is_none()),
            "{:?}",
            d.info
        );
        assert!(
            d.warnings.iter().any(|w| w.contains("which sensor")),
            "{:?}",
            d.warnings
        );
        // A rate or a specific force stays a cue.
        assert_eq!(info("x [deg/s]").0, Some(Sensor::Gyro));
        assert_eq!(info("x [m/s^2]").0, Some(Sensor::Accel));
    }

    #[test]
    fn superscript_units() {
        assert_eq!(info("acc_x [m s⁻²]").2, Some("m/s^2"));
        assert_eq!(info("gyro_x [rad s⁻¹]").2, Some("rad/s"));
        assert_eq!(info("acc_x [m/s²]").2, Some("m/s^2"));
    }

    #[test]
    fn file_name_cues() {
        assert_eq!(file_cue(Some("Gyroscope.csv")), Some(Sensor::Gyro));
        assert_eq!(file_cue(Some("dir/Accelerometer.csv")), Some(Sensor::Accel));
        assert_eq!(file_cue(Some("Gravity.csv")), None);
        assert_eq!(file_cue(None), None);
    }
}
