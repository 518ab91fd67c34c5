//! What a column of a table holds: its role (gyro, accelerometer, time, other), its axis and its
//! unit, as the readers detect them (issue 19's `roles`, `axes`, `units`).
//!
//! Shared by the readers: [`crate::io::log`] knows every column's role, axis and unit from the
//! message definitions (`sensor_msgs/Imu`: rad/s and m/s²; PX4's topics likewise; time in s), and
//! the CSV reader fills them from the header where it names them. A unit is the text a person
//! would write (`"rad/s"`, `"m/s^2"`, `"s"`); `None` means not known, never a guess.

use serde::{Deserialize, Serialize};

/// What a column measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Angular rate (a gyroscope axis).
    Gyro,
    /// Specific force (an accelerometer axis).
    Accel,
    /// Time stamps.
    Time,
    /// Anything else.
    Other,
}

/// The sensor axis of a gyro or accelerometer column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// Role, axis and unit of one column.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ColumnInfo {
    /// What the column measures.
    pub role: Role,
    /// Its axis, for gyro and accelerometer columns.
    pub axis: Option<Axis>,
    /// Its unit when known (`"rad/s"`, `"m/s^2"`, `"s"`).
    pub unit: Option<String>,
}

impl ColumnInfo {
    /// A column with this role, axis and unit.
    pub fn new(role: Role, axis: Option<Axis>, unit: Option<&str>) -> Self {
        ColumnInfo {
            role,
            axis,
            unit: unit.map(str::to_owned),
        }
    }
}
