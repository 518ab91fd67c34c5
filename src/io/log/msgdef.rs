//! ROS message definitions (the `.msg` text a bag's connection or an MCAP schema carries) and the
//! decoding of `sensor_msgs/Imu` from them, in ROS 1 serialization or in CDR (ROS 2).
//!
//! The definition text is the message's own fields, then one section per nested type, each after
//! a line of `=` and a `MSG: pkg/Type` line (ROS 1 `gendeps --cat`, ROS 2 `ros2msg`). A field line
//! is `type name` (a default value may follow in ROS 2); `type NAME=value` is a constant and
//! takes no bytes; `#` starts a comment. Types are primitives (`bool`, `byte`, `char`, `int8` …
//! `uint64`, `float32`, `float64`, `string`, ROS 1 `time` and `duration`), nested messages
//! (`pkg/Type`, `pkg/msg/Type`, a bare `Type` of the same package, ROS 1 `Header` =
//! `std_msgs/Header`), each optionally an array: `[N]` fixed, `[]` or `[<=N]` a sequence.
//!
//! The definition is flattened once into a list of byte operations ([`Op`]): nested messages are
//! inlined, and the leaves the IMU table needs are marked by their path
//! (`header.stamp`, `angular_velocity.x`, …, `linear_acceleration.z`), so the layout is derived
//! from the definition, never assumed. ROS 1 serialization is packed little-endian, strings and
//! sequences prefixed by a `u32` length. CDR (OMG XTypes 1.3, §7.4: the 4-byte encapsulation
//! header, then primitives aligned to their size counted from the byte after it; XCDR2 caps the
//! alignment at 4) is read in both byte orders. A ROS 2 `builtin_interfaces/Time` is
//! `int32 sec, uint32 nanosec`; a ROS 1 `time` is `uint32 sec, uint32 nsec`.

/// A primitive type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Prim {
    Bool,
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
    /// ROS 1 `time` / `duration`: two 32-bit integers.
    Time,
    Str,
}

impl Prim {
    fn from_name(name: &str) -> Option<Prim> {
        Some(match name {
            "bool" => Prim::Bool,
            "int8" | "byte" => Prim::I8,
            "uint8" | "char" | "octet" => Prim::U8,
            "int16" => Prim::I16,
            "uint16" => Prim::U16,
            "int32" => Prim::I32,
            "uint32" => Prim::U32,
            "int64" => Prim::I64,
            "uint64" => Prim::U64,
            "float32" => Prim::F32,
            "float64" => Prim::F64,
            "time" | "duration" => Prim::Time,
            "string" => Prim::Str,
            _ => return None,
        })
    }

    /// Size in bytes of a fixed-size primitive (`Str`: 0, it has none).
    fn size(self) -> usize {
        match self {
            Prim::Bool | Prim::I8 | Prim::U8 => 1,
            Prim::I16 | Prim::U16 => 2,
            Prim::I32 | Prim::U32 | Prim::F32 => 4,
            Prim::I64 | Prim::U64 | Prim::F64 | Prim::Time => 8,
            Prim::Str => 0,
        }
    }

    /// CDR alignment (ROS 1 `time` never appears in CDR; aligned as two 32-bit fields).
    fn align(self) -> usize {
        match self {
            Prim::Time | Prim::Str => 4,
            p => p.size(),
        }
    }
}

/// One field of a message definition.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    base: String,
    array: Array,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Array {
    None,
    Fixed(usize),
    Sequence,
}

/// The leaves the IMU table reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Slot {
    StampSec,
    StampNsec,
    /// ROS 1 `time` at `header.stamp`: seconds and nanoseconds together.
    StampTime,
    Gyro(usize),
    Accel(usize),
}

/// A byte operation of a flattened definition.
#[derive(Debug, Clone)]
pub(crate) enum Op {
    /// Read one primitive, keep it in a slot when marked.
    Read(Prim, Option<Slot>),
    /// `count` fixed-size primitives, skipped.
    Skip(Prim, usize),
    /// A `u32` length, then that many elements of `elem` (one byte each for a string).
    Sequence(Vec<Op>),
    /// A string (`u32` length, then the bytes).
    Str,
}

/// Bytes encoding of a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Encoding {
    /// ROS 1 serialization.
    Ros1,
    /// CDR with its encapsulation header (ROS 2).
    Cdr,
}

/// The parsed sections of a definition: name → fields.
struct Definitions {
    sections: Vec<(String, Vec<Field>)>,
}

const MAX_DEPTH: usize = 16;
const MAX_OPS: usize = 4096;

/// `pkg/msg/Type` → `pkg/Type`.
pub(crate) fn normalize_type(name: &str) -> String {
    name.trim().replace("/msg/", "/")
}

fn parse_field(line: &str) -> Option<Result<Field, String>> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') {
        return None;
    }
    let mut parts = line.splitn(2, char::is_whitespace);
    let ty = parts.next()?;
    let rest = parts.next().unwrap_or("").trim();
    if rest.contains('=') && !rest.starts_with('#') {
        let before = rest.split('#').next().unwrap_or("");
        if before.contains('=') {
            return None; // a constant
        }
    }
    let name = rest.split(|c: char| c.is_whitespace() || c == '#').next()?;
    if name.is_empty() {
        return Some(Err(format!("field line {line:?} has no name")));
    }
    let (base, array) = match ty.find('[') {
        None => (ty, Array::None),
        Some(i) => {
            let inner = ty[i + 1..].trim_end_matches(']');
            let array = if inner.is_empty() || inner.starts_with("<=") {
                Array::Sequence
            } else {
                match inner.parse::<usize>() {
                    Ok(n) if n <= 1 << 20 => Array::Fixed(n),
                    _ => return Some(Err(format!("array size {inner:?} in {line:?}"))),
                }
            };
            (&ty[..i], array)
        }
    };
    // Bounded strings (`string<=10`) are strings.
    let base = base.split("<=").next().unwrap_or(base);
    Some(Ok(Field {
        name: name.to_owned(),
        base: base.to_owned(),
        array,
    }))
}

impl Definitions {
    fn parse(main_type: &str, text: &str) -> Result<Definitions, String> {
        let mut sections = vec![(normalize_type(main_type), Vec::new())];
        for line in text.lines() {
            let trimmed = line.trim();
            if trimmed.len() >= 3 && trimmed.bytes().all(|b| b == b'=') {
                sections.push((String::new(), Vec::new()));
                continue;
            }
            let Some(last) = sections.last_mut() else {
                continue;
            };
            if let Some(name) = trimmed.strip_prefix("MSG:") {
                last.0 = normalize_type(name);
                continue;
            }
            if let Some(field) = parse_field(line) {
                last.1.push(field?);
            }
        }
        Ok(Definitions { sections })
    }

    /// The section of a nested type, as written in a field of `owner`'s package.
    fn find(&self, base: &str, owner: &str) -> Option<&[Field]> {
        let full = normalize_type(base);
        let candidates: Vec<String> = if full.contains('/') {
            vec![full]
        } else if full == "Header" {
            vec!["std_msgs/Header".into()]
        } else {
            let package = owner.split('/').next().unwrap_or("");
            vec![format!("{package}/{full}")]
        };
        for c in &candidates {
            if let Some((_, fields)) = self.sections.iter().find(|(n, _)| n == c) {
                return Some(fields);
            }
        }
        // Fall back to a unique section of that short name.
        let short = base.rsplit('/').next().unwrap_or(base);
        let mut found = self
            .sections
            .iter()
            .filter(|(n, _)| n.rsplit('/').next() == Some(short));
        match (found.next(), found.next()) {
            (Some((_, fields)), None) => Some(fields),
            _ => None,
        }
    }
}

fn slot_for(path: &str, prim: Prim) -> Option<Slot> {
    let axis = |s: &str| match s {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    };
    match (path, prim) {
        ("header.stamp", Prim::Time) => Some(Slot::StampTime),
        ("header.stamp.sec" | "header.stamp.secs", Prim::I32 | Prim::U32) => Some(Slot::StampSec),
        ("header.stamp.nanosec" | "header.stamp.nsec" | "header.stamp.nsecs", Prim::U32) => {
            Some(Slot::StampNsec)
        }
        (_, Prim::F64 | Prim::F32) => {
            if let Some(a) = path.strip_prefix("angular_velocity.") {
                axis(a).map(Slot::Gyro)
            } else if let Some(a) = path.strip_prefix("linear_acceleration.") {
                axis(a).map(Slot::Accel)
            } else {
                None
            }
        }
        _ => None,
    }
}

struct Flattener<'a> {
    defs: &'a Definitions,
    ops: usize,
}

impl Flattener<'_> {
    /// The operations of `fields` (of type `owner`), leaves named `prefix.field…`.
    fn fields(
        &mut self,
        fields: &[Field],
        owner: &str,
        prefix: &str,
        depth: usize,
        out: &mut Vec<Op>,
    ) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!("types nested over {MAX_DEPTH} deep at {prefix:?}"));
        }
        for f in fields {
            self.ops += 1;
            if self.ops > MAX_OPS {
                return Err(format!("a definition of over {MAX_OPS} fields"));
            }
            let path = if prefix.is_empty() {
                f.name.clone()
            } else {
                format!("{prefix}.{}", f.name)
            };
            let mut one = Vec::new();
            if let Some(prim) = Prim::from_name(&f.base) {
                one.push(match prim {
                    Prim::Str => Op::Str,
                    _ => Op::Read(prim, slot_for(&path, prim)),
                });
            } else {
                let nested = self
                    .defs
                    .find(&f.base, owner)
                    .ok_or_else(|| format!("no definition of type {:?} (field {path})", f.base))?;
                let nested_owner = if f.base.contains('/') {
                    normalize_type(&f.base)
                } else {
                    owner.to_owned()
                };
                self.fields(nested, &nested_owner, &path, depth + 1, &mut one)?;
            }
            push_array(one, f.array, out)?;
        }
        Ok(())
    }
}

/// Adds the ops of one field, as an array when it is one.
fn push_array(one: Vec<Op>, array: Array, out: &mut Vec<Op>) -> Result<(), String> {
    match array {
        Array::None => out.extend(one),
        Array::Sequence => out.push(Op::Sequence(strip_slots(one))),
        Array::Fixed(n) => {
            let one = strip_slots(one);
            match one.as_slice() {
                [Op::Read(p, _)] => out.push(Op::Skip(*p, n)),
                _ => {
                    if n.saturating_mul(one.len()).saturating_add(out.len()) > MAX_OPS {
                        return Err(format!(
                            "a fixed array of {n} messages: over {MAX_OPS} fields"
                        ));
                    }
                    for _ in 0..n {
                        out.extend(one.iter().cloned());
                    }
                }
            }
        }
    }
    Ok(())
}

/// Fields read into no slot become skips, and runs of skips of one primitive one skip (the same
/// bytes and alignment: after its first element a run stays aligned).
fn merge_skips(ops: Vec<Op>) -> Vec<Op> {
    let mut out: Vec<Op> = Vec::with_capacity(ops.len());
    for op in ops {
        let op = match op {
            Op::Read(p, None) if p != Prim::Str => Op::Skip(p, 1),
            other => other,
        };
        if let (Some(Op::Skip(last, n)), Op::Skip(p, m)) = (out.last_mut(), &op) {
            if *last == *p {
                *n += *m;
                continue;
            }
        }
        out.push(op);
    }
    out
}

/// Array elements keep no slot (the IMU fields are never in arrays).
fn strip_slots(ops: Vec<Op>) -> Vec<Op> {
    ops.into_iter()
        .map(|op| match op {
            Op::Read(p, _) => Op::Read(p, None),
            other => other,
        })
        .collect()
}

/// What one IMU message holds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ImuValues {
    /// `header.stamp` in ns.
    pub stamp: i64,
    pub gyro: [f64; 3],
    pub accel: [f64; 3],
}

/// How to read `sensor_msgs/Imu` (or any message with its fields) from its definition.
#[derive(Debug, Clone)]
pub(crate) struct ImuPlan {
    ops: Vec<Op>,
    encoding: Encoding,
    /// Whether `header.stamp` was found.
    pub has_stamp: bool,
}

impl ImuPlan {
    /// The plan of message type `type_name` whose definition text is `text`.
    ///
    /// # Errors
    /// A message naming what is missing or malformed in the definition.
    pub(crate) fn new(type_name: &str, text: &str, encoding: Encoding) -> Result<ImuPlan, String> {
        let defs = Definitions::parse(type_name, text)?;
        let (owner, fields) = defs
            .sections
            .first()
            .map(|(n, f)| (n.clone(), f.clone()))
            .ok_or("an empty definition")?;
        let mut ops = Vec::new();
        Flattener {
            defs: &defs,
            ops: 0,
        }
        .fields(&fields, &owner, "", 0, &mut ops)?;
        let has = |slot: Slot| {
            ops.iter()
                .any(|op| matches!(op, Op::Read(_, Some(s)) if *s == slot))
        };
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            if !has(Slot::Gyro(i)) {
                return Err(format!(
                    "the definition has no float field angular_velocity.{axis}"
                ));
            }
            if !has(Slot::Accel(i)) {
                return Err(format!(
                    "the definition has no float field linear_acceleration.{axis}"
                ));
            }
        }
        let has_stamp = has(Slot::StampTime) || (has(Slot::StampSec) && has(Slot::StampNsec));
        Ok(ImuPlan {
            ops: merge_skips(ops),
            encoding,
            has_stamp,
        })
    }

    /// Decodes one message.
    ///
    /// # Errors
    /// Where the message is shorter than its definition, or has an unknown CDR header: the
    /// offset in the message and what was read.
    pub(crate) fn decode(&self, msg: &[u8]) -> Result<ImuValues, String> {
        let mut r = match self.encoding {
            Encoding::Ros1 => Reader::new(msg, 0, true, 1),
            Encoding::Cdr => {
                let header = msg
                    .get(..4)
                    .ok_or("a CDR message shorter than its 4-byte header")?;
                let (little, max_align) = match (header[0], header[1]) {
                    (0, 0) => (false, 8),
                    (0, 1) => (true, 8),
                    (0, 6) | (0, 10) => (false, 4),
                    (0, 7) | (0, 11) => (true, 4),
                    (a, b) => return Err(format!("unknown CDR encapsulation {a:#04x} {b:#04x}")),
                };
                Reader::new(msg, 4, little, max_align)
            }
        };
        let mut out = ImuValues::default();
        let mut sec = 0i64;
        let mut nsec = 0i64;
        r.run(&self.ops, &mut |slot, value| match slot {
            Slot::StampSec => sec = value.int,
            Slot::StampNsec => nsec = value.int,
            Slot::StampTime => {
                sec = value.int;
                nsec = value.int2;
            }
            Slot::Gyro(i) => out.gyro[i] = value.float,
            Slot::Accel(i) => out.accel[i] = value.float,
        })?;
        out.stamp = sec * 1_000_000_000 + nsec;
        Ok(out)
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Value {
    int: i64,
    int2: i64,
    float: f64,
}

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
    /// Where CDR alignment counts from.
    origin: usize,
    little: bool,
    max_align: usize,
}

impl<'a> Reader<'a> {
    fn new(data: &'a [u8], origin: usize, little: bool, max_align: usize) -> Self {
        Reader {
            data,
            pos: origin,
            origin,
            little,
            max_align,
        }
    }

    fn align(&mut self, n: usize) {
        let n = n.min(self.max_align);
        if n > 1 {
            let rel = self.pos - self.origin;
            self.pos += (n - rel % n) % n;
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        match end {
            Some(end) => {
                let out = &self.data[self.pos..end];
                self.pos = end;
                Ok(out)
            }
            None => Err(format!(
                "the message ({} bytes) ends before byte {} + {n} its definition needs",
                self.data.len(),
                self.pos
            )),
        }
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.align(4);
        let b = self.take(4)?;
        let b = [b[0], b[1], b[2], b[3]];
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    fn prim(&mut self, p: Prim) -> Result<Value, String> {
        self.align(p.align());
        let b = self.take(p.size())?;
        let mut raw = [0u8; 8];
        let n = b.len();
        if self.little {
            raw[..n].copy_from_slice(b);
        } else {
            for (i, &x) in b.iter().rev().enumerate() {
                raw[i] = x;
            }
        }
        let le = |k: usize| raw[k];
        let u32_at = |k: usize| u32::from_le_bytes([le(k), le(k + 1), le(k + 2), le(k + 3)]);
        let mut v = Value::default();
        match p {
            Prim::Bool | Prim::U8 => v.int = i64::from(raw[0]),
            Prim::I8 => v.int = i64::from(raw[0] as i8),
            Prim::U16 => v.int = i64::from(u16::from_le_bytes([raw[0], raw[1]])),
            Prim::I16 => v.int = i64::from(i16::from_le_bytes([raw[0], raw[1]])),
            Prim::U32 => v.int = i64::from(u32_at(0)),
            Prim::I32 => v.int = i64::from(u32_at(0) as i32),
            Prim::F32 => v.float = f64::from(f32::from_bits(u32_at(0))),
            Prim::I64 | Prim::U64 => v.int = i64::from_le_bytes(raw),
            Prim::F64 => v.float = f64::from_bits(u64::from_le_bytes(raw)),
            Prim::Time => {
                // Two u32 in file order (ROS 1 only, little-endian).
                v.int = i64::from(u32_at(0));
                v.int2 = i64::from(u32_at(4));
            }
            Prim::Str => {}
        }
        Ok(v)
    }

    fn run(&mut self, ops: &[Op], keep: &mut dyn FnMut(Slot, Value)) -> Result<(), String> {
        for op in ops {
            match op {
                Op::Read(p, slot) => {
                    let v = self.prim(*p)?;
                    if let Some(s) = slot {
                        keep(*s, v);
                    }
                }
                Op::Skip(p, n) => {
                    if *n > 0 {
                        self.align(p.align());
                        let bytes = p.size().checked_mul(*n).ok_or("an array too large")?;
                        self.take(bytes)?;
                    }
                }
                Op::Str => {
                    let n = self.u32()?;
                    self.take(n as usize)?;
                }
                Op::Sequence(elem) => {
                    let n = self.u32()?;
                    if let [Op::Read(p, _)] = elem.as_slice() {
                        self.align(p.align());
                        let bytes = (n as usize)
                            .checked_mul(p.size())
                            .ok_or("a sequence too large")?;
                        self.take(bytes)?;
                    } else {
                        for _ in 0..n {
                            let before = self.pos;
                            self.run(elem, keep)?;
                            if self.pos == before {
                                break; // elements of no bytes: the rest are the same
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROS1_IMU: &str = "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n\
        float64[9] orientation_covariance # row major\ngeometry_msgs/Vector3 angular_velocity\n\
        float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n\
        float64[9] linear_acceleration_covariance\n\
        ================================================================================\n\
        MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n\
        ================================================================================\n\
        MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n\
        ================================================================================\n\
        MSG: geometry_msgs/Vector3\nuint8 CONST=3\nfloat64 x\nfloat64 y\nfloat64 z\n";

    #[test]
    fn ros1_imu_decodes_from_its_definition() {
        let plan = ImuPlan::new("sensor_msgs/Imu", ROS1_IMU, Encoding::Ros1).unwrap();
        assert!(plan.has_stamp);
        let mut msg = Vec::new();
        msg.extend(7u32.to_le_bytes());
        msg.extend(12u32.to_le_bytes());
        msg.extend(345u32.to_le_bytes());
        msg.extend(3u32.to_le_bytes());
        msg.extend(b"imu");
        for v in 0..4 + 9 {
            msg.extend(f64::from(v).to_le_bytes());
        }
        for v in [1.5, 2.5, 3.5] {
            msg.extend(f64::to_le_bytes(v));
        }
        msg.extend([0u8; 72]);
        for v in [-1.0, -2.0, 9.81] {
            msg.extend(f64::to_le_bytes(v));
        }
        msg.extend([0u8; 72]);
        let v = plan.decode(&msg).unwrap();
        assert_eq!(v.stamp, 12_000_000_345);
        assert_eq!(v.gyro, [1.5, 2.5, 3.5]);
        assert_eq!(v.accel, [-1.0, -2.0, 9.81]);
        assert!(plan.decode(&msg[..msg.len() - 1]).is_err());
    }

    #[test]
    fn missing_fields_are_named() {
        let text = ROS1_IMU.replace("linear_acceleration\n", "linear_accel\n");
        let err = ImuPlan::new("sensor_msgs/Imu", &text, Encoding::Ros1).unwrap_err();
        assert!(err.contains("linear_acceleration.x"), "{err}");
        let err = ImuPlan::new("x/Y", "foo/Bar b\n", Encoding::Ros1).unwrap_err();
        assert!(err.contains("foo/Bar"), "{err}");
        let cyclic = "a/B b\n===\nMSG: a/B\na/B b\n";
        assert!(ImuPlan::new("a/A", cyclic, Encoding::Ros1).is_err());
    }
}
