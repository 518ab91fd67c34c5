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
//! alignment at 4) is read in both byte orders; D_CDR2 and PL_CDR2 (appendable and mutable
//! types, encapsulations 0x0008 to 0x000b) are refused: their lengths and member headers are not
//! read. A ROS 2 `builtin_interfaces/Time` is `int32 sec, uint32 nanosec`; a ROS 1 `time` is
//! `uint32 sec, uint32 nsec`.
//!
//! Speed: the ops are compiled once more, per alignment cap, into a [`FixedLayout`]: runs of
//! fixed-size fields cut at the strings and primitive sequences (`header.frame_id`), with the
//! kept fields' offsets worked out for every residue a run can start at. A message is then read
//! by reading each string's length and the ten kept values at their offsets. Whatever that
//! cannot read (a short message, a definition with a sequence of messages) goes through the
//! general walk over the ops, which names the offset where the message falls short; tests
//! check that both give the same values and the same errors.

/// `sensor_msgs/msg/Imu` as ROS 2 defines it (rosidl; the text rosbag2 and MCAP writers store),
/// for bags that store no definition (a ROS 2 Humble `.db3`).
pub(crate) const ROS2_IMU_DEFINITION: &str =
    "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n\
    float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n\
    float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n\
    float64[9] linear_acceleration_covariance\n\
    ================================================================================\n\
    MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
    ================================================================================\n\
    MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
    ================================================================================\n\
    MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n\
    ================================================================================\n\
    MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";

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
    /// Diagonal element `i` (matrix element `4i`) of `angular_velocity_covariance`.
    GyroVariance(usize),
    /// Diagonal element `i` of `linear_acceleration_covariance`.
    AccelVariance(usize),
}

impl Slot {
    /// The index of a float in [`Kept::values`]: the six IMU values, then the six variances.
    fn column(self) -> Option<usize> {
        match self {
            Slot::Gyro(i) => Some(i),
            Slot::Accel(i) => Some(3 + i),
            Slot::GyroVariance(i) => Some(6 + i),
            Slot::AccelVariance(i) => Some(9 + i),
            _ => None,
        }
    }
}

/// The slot of a covariance's diagonal element (axis 0, 1, 2).
type SlotOfAxis = fn(usize) -> Slot;

/// The covariance matrices whose diagonal is read: element 0 is also the message's "not
/// provided" flag (−1: the estimate is to be disregarded).
const COVARIANCES: [(&str, SlotOfAxis); 2] = [
    ("angular_velocity_covariance", Slot::GyroVariance),
    ("linear_acceleration_covariance", Slot::AccelVariance),
];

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
            let prim = Prim::from_name(&f.base);
            let covariance = COVARIANCES.iter().find(|(name, _)| *name == path);
            if let (Some(p @ (Prim::F64 | Prim::F32)), Some((_, slot)), Array::Fixed(9)) =
                (prim, covariance, f.array)
            {
                // A 3 × 3 matrix, row major: its diagonal is elements 0, 4 and 8.
                out.extend((0..9).map(|k| Op::Read(p, (k % 4 == 0).then(|| slot(k / 4)))));
                continue;
            }
            if let Some(prim) = prim {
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
    /// Gyro x, y, z then accel x, y, z: the [`Columns::Both`](super::collect::Columns) order.
    pub values: [f64; 6],
    /// The covariances' diagonals, in the same order (0 where the definition has none).
    /// `variance[0]` and `variance[3]` are elements 0 of the matrices: −1 flags the angular
    /// velocity, the linear acceleration, as not provided.
    pub variance: [f64; 6],
}

/// What a message's reads give, before the stamp is put together.
#[derive(Debug, Clone, Copy, Default)]
struct Kept {
    sec: i64,
    nsec: i64,
    /// The values, then the variances ([`Slot::column`]).
    values: [f64; 12],
}

impl Kept {
    #[inline]
    fn keep(&mut self, slot: Slot, v: Value) {
        match slot {
            Slot::StampSec => self.sec = v.int,
            Slot::StampNsec => self.nsec = v.int,
            Slot::StampTime => {
                self.sec = v.int;
                self.nsec = v.int2;
            }
            Slot::Gyro(_) | Slot::Accel(_) | Slot::GyroVariance(_) | Slot::AccelVariance(_) => {
                if let Some(i) = slot.column() {
                    self.values[i] = v.float;
                }
            }
        }
    }

    fn done(self) -> ImuValues {
        let mut values = [0.0; 6];
        let mut variance = [0.0; 6];
        values.copy_from_slice(&self.values[..6]);
        variance.copy_from_slice(&self.values[6..]);
        ImuValues {
            stamp: self.sec * 1_000_000_000 + self.nsec,
            values,
            variance,
        }
    }
}

/// The variable-length field that ends a [`Segment`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tail {
    /// A string: `u32` length, then the bytes.
    Str,
    /// A sequence of one primitive: `u32` count, then the elements, aligned to theirs.
    Seq(Prim),
}

/// A read of a [`Segment`]: the slot, and where it lies for each start residue.
#[derive(Debug, Clone)]
struct FixedRead {
    slot: Slot,
    prim: Prim,
    /// Offset from the segment's start, for a start at residue `r` (of the alignment cap).
    at: [usize; 8],
}

/// A run of fixed-size ops and the variable-length field after it. Where its fields lie
/// depends only on where it starts modulo the alignment cap (8, 4, or 1 when packed), so
/// their offsets are worked out once for each of those residues.
#[derive(Debug, Clone)]
struct Segment {
    /// Bytes from its start to the end of its last op, for each start residue.
    len: [usize; 8],
    /// The `float64` leaves (the IMU values, mostly): index in [`ImuValues::values`] and
    /// offsets, read with no dispatch.
    floats: Vec<(usize, [usize; 8])>,
    /// The other kept fields.
    reads: Vec<FixedRead>,
    then: Option<Tail>,
}

/// The flattened ops compiled for one alignment cap: the definition as segments cut at its
/// strings and sequences of primitives. A message is then read by finding each variable
/// field's length and reading the kept fields at precomputed offsets, with none of the
/// general walk's per-op dispatch. Definitions with a sequence of messages (whose elements
/// may themselves vary) have none: they take the general path.
#[derive(Debug, Clone)]
struct FixedLayout {
    max_align: usize,
    segments: Vec<Segment>,
}

/// `pos` (counted from the alignment origin) rounded up to `n`, a power of two.
fn align_up(pos: usize, n: usize) -> Option<usize> {
    pos.checked_add(pos.wrapping_neg() & (n - 1))
}

impl FixedLayout {
    /// The layout of `ops` with alignment capped at `max_align` (1, 4 or 8); `None` when the
    /// ops have a sequence of messages or sizes past `usize`.
    fn compile(ops: &[Op], max_align: usize) -> Option<FixedLayout> {
        debug_assert!(matches!(max_align, 1 | 4 | 8));
        let residues = 0..max_align;
        let fresh = || {
            let mut pos = [0usize; 8];
            for r in residues.clone() {
                pos[r] = r;
            }
            pos
        };
        let close = |pos: &[usize; 8]| {
            let mut len = [0usize; 8];
            for r in residues.clone() {
                len[r] = pos[r] - r;
            }
            len
        };
        let mut segments = Vec::new();
        // Each residue's simulated position, counted from the origin.
        let mut pos = fresh();
        let mut reads = Vec::new();
        let mut floats = Vec::new();
        for op in ops {
            let tail = match op {
                Op::Read(Prim::Str, _) | Op::Skip(Prim::Str, _) => return None,
                Op::Read(p, slot) => {
                    let mut at = [0usize; 8];
                    for r in residues.clone() {
                        let start = align_up(pos[r], p.align().min(max_align))?;
                        at[r] = start - r;
                        pos[r] = start.checked_add(p.size())?;
                    }
                    match (slot.and_then(Slot::column), slot) {
                        (Some(i), _) if *p == Prim::F64 => floats.push((i, at)),
                        (_, Some(slot)) => reads.push(FixedRead {
                            slot: *slot,
                            prim: *p,
                            at,
                        }),
                        (_, None) => {}
                    }
                    continue;
                }
                Op::Skip(_, 0) => continue,
                Op::Skip(p, n) => {
                    let bytes = p.size().checked_mul(*n)?;
                    for r in residues.clone() {
                        pos[r] = align_up(pos[r], p.align().min(max_align))?.checked_add(bytes)?;
                    }
                    continue;
                }
                Op::Str => Tail::Str,
                Op::Sequence(elem) => match elem.as_slice() {
                    [Op::Read(p, _)] if *p != Prim::Str => Tail::Seq(*p),
                    _ => return None,
                },
            };
            segments.push(Segment {
                len: close(&pos),
                floats: std::mem::take(&mut floats),
                reads: std::mem::take(&mut reads),
                then: Some(tail),
            });
            pos = fresh();
        }
        segments.push(Segment {
            len: close(&pos),
            floats,
            reads,
            then: None,
        });
        Some(FixedLayout {
            max_align,
            segments,
        })
    }

    /// Reads `msg` (alignment counted from `origin`); `None` wherever the general walk would
    /// fail, which then names the offset.
    #[inline]
    fn read<const LITTLE: bool>(&self, msg: &[u8], origin: usize) -> Option<ImuValues> {
        let mask = self.max_align - 1;
        let mut kept = Kept::default();
        // Counted from the origin.
        let mut pos = 0usize;
        let body = msg.get(origin..)?;
        for seg in &self.segments {
            let r = pos & mask;
            let end = pos.checked_add(seg.len[r])?;
            let bytes = body.get(pos..end)?;
            for (i, at) in &seg.floats {
                let at = at[r];
                let b = bytes.get(at..at + 8)?;
                *kept.values.get_mut(*i)? = f64::from_le_bytes(order::<8, LITTLE>(b)?);
            }
            for read in &seg.reads {
                let at = read.at[r];
                let b = bytes.get(at..at + read.prim.size())?;
                kept.keep(read.slot, value_of::<LITTLE>(read.prim, b)?);
            }
            pos = end;
            let (elem_align, elem_size) = match seg.then {
                None => continue,
                Some(Tail::Str) => (1, 1),
                Some(Tail::Seq(p)) => (p.align(), p.size()),
            };
            pos = align_up(pos, 4.min(self.max_align))?;
            let n = body.get(pos..pos.checked_add(4)?)?;
            let n = u32::from_le_bytes(order::<4, LITTLE>(n)?) as usize;
            pos = align_up(pos + 4, elem_align.min(self.max_align))?;
            pos = pos.checked_add(n.checked_mul(elem_size)?)?;
            if pos > body.len() {
                return None;
            }
        }
        Some(kept.done())
    }
}

/// How to read `sensor_msgs/Imu` (or any message with its fields) from its definition.
#[derive(Debug, Clone)]
pub(crate) struct ImuPlan {
    ops: Vec<Op>,
    encoding: Encoding,
    /// The fixed layouts for the alignment caps the encoding may use: 1 (ROS 1), 8 (XCDR1),
    /// 4 (XCDR2); empty when the definition has none.
    fixed: Vec<FixedLayout>,
    /// Whether `header.stamp` was found.
    pub has_stamp: bool,
    /// Whether `angular_velocity_covariance`, `linear_acceleration_covariance` (`float64[9]`
    /// or `float32[9]`) were found: without them no message is flagged "not provided".
    pub has_variance: [bool; 2],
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
        let has_variance = [has(Slot::GyroVariance(0)), has(Slot::AccelVariance(0))];
        let ops = merge_skips(ops);
        let caps: &[usize] = match encoding {
            Encoding::Ros1 => &[1],
            Encoding::Cdr => &[8, 4],
        };
        let fixed = caps
            .iter()
            .filter_map(|&cap| FixedLayout::compile(&ops, cap))
            .collect();
        Ok(ImuPlan {
            ops,
            encoding,
            fixed,
            has_stamp,
            has_variance,
        })
    }

    /// Where the fields start, their byte order and alignment cap.
    fn framing(&self, msg: &[u8]) -> Result<(usize, bool, usize), String> {
        match self.encoding {
            Encoding::Ros1 => Ok((0, true, 1)),
            Encoding::Cdr => {
                let header = msg
                    .get(..4)
                    .ok_or("a CDR message shorter than its 4-byte header")?;
                let (little, max_align) = match (header[0], header[1]) {
                    (0, 0) => (false, 8),
                    (0, 1) => (true, 8),
                    (0, 6) => (false, 4),
                    (0, 7) => (true, 4),
                    // Appendable (D_CDR2) and mutable (PL_CDR2) types put a length or a member
                    // header before the fields: read as plain CDR2 they would give wrong values.
                    (0, b @ (8 | 9)) => {
                        return Err(format!(
                            "CDR encapsulation 0x000{b:x} (D_CDR2: an appendable type, each \
                             struct behind a length) is not read; only plain CDR and XCDR2 are"
                        ))
                    }
                    (0, b @ (10 | 11)) => {
                        return Err(format!(
                            "CDR encapsulation 0x000{b:x} (PL_CDR2: a mutable type, each field \
                             behind a member header) is not read; only plain CDR and XCDR2 are"
                        ))
                    }
                    (a, b) => return Err(format!("unknown CDR encapsulation {a:#04x} {b:#04x}")),
                };
                Ok((4, little, max_align))
            }
        }
    }

    /// Decodes one message: by its fixed layout when it has one, else (and for any message
    /// the layout cannot read, so that the error names the offset) by the general walk.
    ///
    /// # Errors
    /// Where the message is shorter than its definition, or has an unknown CDR header: the
    /// offset in the message and what was read.
    #[inline]
    pub(crate) fn decode(&self, msg: &[u8]) -> Result<ImuValues, String> {
        let (origin, little, max_align) = self.framing(msg)?;
        if let Some(layout) = self.fixed.iter().find(|l| l.max_align == max_align) {
            let fast = if little {
                layout.read::<true>(msg, origin)
            } else {
                layout.read::<false>(msg, origin)
            };
            if let Some(v) = fast {
                return Ok(v);
            }
        }
        self.walk(msg, origin, little, max_align)
    }

    /// The general walk over the ops.
    fn walk(
        &self,
        msg: &[u8],
        origin: usize,
        little: bool,
        max_align: usize,
    ) -> Result<ImuValues, String> {
        let mut r = Reader::new(msg, origin, little, max_align);
        let mut kept = Kept::default();
        r.run(&self.ops, &mut |slot, value| kept.keep(slot, value))?;
        Ok(kept.done())
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Value {
    int: i64,
    int2: i64,
    float: f64,
}

/// The first `N` bytes of `b`, in little-endian order.
#[inline(always)]
fn order<const N: usize, const LITTLE: bool>(b: &[u8]) -> Option<[u8; N]> {
    let mut a: [u8; N] = b.get(..N)?.try_into().ok()?;
    if !LITTLE {
        a.reverse();
    }
    Some(a)
}

/// The value of primitive `p` from its `p.size()` bytes `b` (`None` if fewer).
#[inline(always)]
fn value_of<const LITTLE: bool>(p: Prim, b: &[u8]) -> Option<Value> {
    let mut v = Value::default();
    match p {
        Prim::Bool | Prim::U8 => v.int = i64::from(*b.first()?),
        Prim::I8 => v.int = i64::from(*b.first()? as i8),
        Prim::U16 => v.int = i64::from(u16::from_le_bytes(order::<2, LITTLE>(b)?)),
        Prim::I16 => v.int = i64::from(i16::from_le_bytes(order::<2, LITTLE>(b)?)),
        Prim::U32 => v.int = i64::from(u32::from_le_bytes(order::<4, LITTLE>(b)?)),
        Prim::I32 => v.int = i64::from(i32::from_le_bytes(order::<4, LITTLE>(b)?)),
        Prim::F32 => v.float = f64::from(f32::from_le_bytes(order::<4, LITTLE>(b)?)),
        Prim::I64 | Prim::U64 => v.int = i64::from_le_bytes(order::<8, LITTLE>(b)?),
        Prim::F64 => v.float = f64::from_le_bytes(order::<8, LITTLE>(b)?),
        Prim::Time => {
            // Two u32 in file order (ROS 1 only, little-endian).
            let a = order::<8, LITTLE>(b)?;
            v.int = i64::from(u32::from_le_bytes([a[0], a[1], a[2], a[3]]));
            v.int2 = i64::from(u32::from_le_bytes([a[4], a[5], a[6], a[7]]));
        }
        Prim::Str => {}
    }
    Some(v)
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
        self.prim(Prim::U32).map(|v| v.int as u32)
    }

    fn prim(&mut self, p: Prim) -> Result<Value, String> {
        self.align(p.align());
        let b = self.take(p.size())?;
        let v = if self.little {
            value_of::<true>(p, b)
        } else {
            value_of::<false>(p, b)
        };
        Ok(v.unwrap_or_default())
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
        assert_eq!(v.values, [1.5, 2.5, 3.5, -1.0, -2.0, 9.81]);
        assert!(plan.decode(&msg[..msg.len() - 1]).is_err());
    }

    /// A small xorshift generator: the tests' messages vary but are reproducible.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }

        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// Writes a message of `ops` (random values, string lengths and sequence counts) as the
    /// writers lay it out, and what each slot holds.
    struct Writer<'a> {
        out: Vec<u8>,
        origin: usize,
        little: bool,
        max_align: usize,
        rng: &'a mut Rng,
        kept: Kept,
    }

    impl Writer<'_> {
        fn align(&mut self, n: usize) {
            let n = n.min(self.max_align);
            while (self.out.len() - self.origin) % n != 0 {
                self.out.push(0xAA);
            }
        }

        fn bytes(&mut self, b: &[u8]) {
            if self.little {
                self.out.extend(b);
            } else {
                self.out.extend(b.iter().rev());
            }
        }

        fn count(&mut self, n: u32) {
            self.align(4);
            self.bytes(&n.to_le_bytes());
        }

        fn prim(&mut self, p: Prim, slot: Option<Slot>) {
            self.align(p.align());
            let bits = self.rng.next();
            let mut v = Value::default();
            match p {
                Prim::F64 => {
                    let x = (bits % 2_000_001) as f64 / 1000.0 - 1000.0;
                    v.float = x;
                    self.bytes(&x.to_le_bytes());
                }
                Prim::F32 => {
                    let x = (bits % 2_000_001) as f32 / 1000.0 - 1000.0;
                    v.float = f64::from(x);
                    self.bytes(&x.to_le_bytes());
                }
                Prim::I32 => {
                    let x = bits as i32;
                    v.int = i64::from(x);
                    self.bytes(&x.to_le_bytes());
                }
                Prim::U32 => {
                    let x = (bits % 1_000_000_000) as u32;
                    v.int = i64::from(x);
                    self.bytes(&x.to_le_bytes());
                }
                Prim::Time => {
                    let (s, n) = ((bits >> 32) as u32, (bits % 1_000_000_000) as u32);
                    v.int = i64::from(s);
                    v.int2 = i64::from(n);
                    // Little-endian: sec then nsec (a ROS 1 `time` is never in CDR, where the
                    // reader takes it as one 64-bit word, sec in its low half).
                    self.bytes(&(u64::from(s) | u64::from(n) << 32).to_le_bytes());
                }
                p => self.bytes(&bits.to_le_bytes()[..p.size()]),
            }
            if let Some(slot) = slot {
                self.kept.keep(slot, v);
            }
        }

        fn ops(&mut self, ops: &[Op]) {
            for op in ops {
                match op {
                    Op::Read(p, slot) => self.prim(*p, *slot),
                    Op::Skip(p, n) => (0..*n).for_each(|_| self.prim(*p, None)),
                    Op::Str => {
                        let n = self.rng.below(13) as u32;
                        self.count(n + 1);
                        (0..n).for_each(|_| self.out.push(b'a'));
                        self.out.push(0); // the CDR string's NUL, counted in its length
                    }
                    Op::Sequence(elem) => {
                        let n = self.rng.below(5) as u32;
                        self.count(n);
                        (0..n).for_each(|_| self.ops(elem));
                    }
                }
            }
        }
    }

    /// A message of `plan` in this byte order and alignment cap, and the values it holds.
    fn message(
        plan: &ImuPlan,
        little: bool,
        max_align: usize,
        rng: &mut Rng,
    ) -> (Vec<u8>, ImuValues) {
        let mut w = Writer {
            out: Vec::new(),
            origin: 0,
            little,
            max_align,
            rng,
            kept: Kept::default(),
        };
        if plan.encoding == Encoding::Cdr {
            w.out.extend([
                0,
                u8::from(little) + if max_align == 4 { 6 } else { 0 },
                0,
                0,
            ]);
            w.origin = 4;
        }
        w.ops(&plan.ops);
        (w.out, w.kept.done())
    }

    /// Each message of `plan` read by its fixed layout equals the general walk and what was
    /// written, and every truncation of it fails in both with the same error.
    fn check_fast_equals_general(plan: &ImuPlan, seed: u64) {
        let mut rng = Rng(seed);
        let framings: &[(bool, usize)] = match plan.encoding {
            Encoding::Ros1 => &[(true, 1)],
            Encoding::Cdr => &[(true, 8), (false, 8), (true, 4), (false, 4)],
        };
        for &(little, max_align) in framings {
            for _ in 0..40 {
                let (msg, written) = message(plan, little, max_align, &mut rng);
                let (origin, l, m) = plan.framing(&msg).unwrap();
                assert_eq!((l, m), (little, max_align));
                let general = plan.walk(&msg, origin, little, max_align).unwrap();
                assert_eq!(general, written);
                assert_eq!(plan.decode(&msg).unwrap(), written);
                for cut in 0..msg.len() {
                    let short = &msg[..cut];
                    let walked = plan
                        .framing(short)
                        .and_then(|(o, l, m)| plan.walk(short, o, l, m));
                    assert_eq!(plan.decode(short), walked, "cut at {cut}");
                    assert!(walked.is_err(), "cut at {cut} of {}", msg.len());
                }
            }
        }
    }

    #[test]
    fn the_fixed_layout_reads_what_the_general_walk_reads() {
        for (text, encoding) in [
            (ROS2_IMU_DEFINITION, Encoding::Cdr),
            (ROS1_IMU, Encoding::Ros1),
        ] {
            let plan = ImuPlan::new("sensor_msgs/Imu", text, encoding).unwrap();
            let caps: Vec<usize> = plan.fixed.iter().map(|l| l.max_align).collect();
            let expected: &[usize] = if encoding == Encoding::Cdr {
                &[8, 4]
            } else {
                &[1]
            };
            assert_eq!(caps, expected);
            check_fast_equals_general(&plan, 7);
        }
    }

    #[test]
    fn the_fixed_layout_follows_frame_ids_of_every_length() {
        // Each length of frame_id moves the f64 fields to another residue of 8 (XCDR1) or 4.
        let plan = ImuPlan::new("sensor_msgs/msg/Imu", ROS2_IMU_DEFINITION, Encoding::Cdr).unwrap();
        for little in [true, false] {
            for xcdr2 in [false, true] {
                for len in 0..=17u32 {
                    let put = |out: &mut Vec<u8>, b: [u8; 8], n: usize| {
                        if little {
                            out.extend(&b[..n]);
                        } else {
                            out.extend(b[..n].iter().rev());
                        }
                    };
                    let mut msg = vec![0, u8::from(little) + if xcdr2 { 6 } else { 0 }, 0, 0];
                    put(&mut msg, (-5i64).to_le_bytes(), 4);
                    put(&mut msg, 999_999_999u64.to_le_bytes(), 4);
                    put(&mut msg, u64::from(len).to_le_bytes(), 4);
                    msg.extend((0..len).map(|i| b'a' + i as u8));
                    let cap = if xcdr2 { 4 } else { 8 };
                    let mut value = 0.0;
                    for _ in 0..(4 + 9 + 3 + 9 + 3 + 9) {
                        while (msg.len() - 4) % cap != 0 {
                            msg.push(0);
                        }
                        value += 0.25;
                        put(&mut msg, f64::to_le_bytes(value), 8);
                    }
                    let v = plan.decode(&msg).unwrap();
                    assert_eq!(v.stamp, -5_000_000_000 + 999_999_999);
                    assert_eq!(
                        v.values,
                        [3.5, 3.75, 4.0, 6.5, 6.75, 7.0],
                        "frame_id of {len}"
                    );
                    let (o, l, m) = plan.framing(&msg).unwrap();
                    assert_eq!(plan.walk(&msg, o, l, m).unwrap(), v);
                    assert!(plan.decode(&msg[..msg.len() - 1]).is_err());
                }
            }
        }
    }

    #[test]
    fn appendable_and_mutable_encapsulations_are_refused_not_read_as_plain() {
        // A message long enough for the plain layout: read as XCDR2 it would give values.
        let plan = ImuPlan::new("sensor_msgs/msg/Imu", ROS2_IMU_DEFINITION, Encoding::Cdr).unwrap();
        let mut msg = vec![0, 7, 0, 0];
        msg.extend([0u8; 8]);
        msg.extend(1u32.to_le_bytes());
        msg.extend([b'a', 0, 0, 0]);
        msg.extend([0u8; 37 * 8]);
        assert!(plan.decode(&msg).is_ok());
        for (kind, code) in [
            ("D_CDR2", 8),
            ("D_CDR2", 9),
            ("PL_CDR2", 10),
            ("PL_CDR2", 11),
        ] {
            msg[1] = code;
            let e = plan.decode(&msg).unwrap_err();
            assert!(
                e.contains(&format!("0x000{code:x}")) && e.contains(kind),
                "{code}: {e}"
            );
        }
    }

    #[test]
    fn varied_definitions_read_the_same_both_ways() {
        // Strings, primitive sequences, odd-sized fields and float32 leaves before and between
        // the wanted fields; ROS 1 time stamps; constants and defaults.
        let defs = [
            "Header header\nuint8[] blob\nint16 a\nVector3 angular_velocity\nstring s\nbool b\n\
             float32[] fs\nVector3 linear_acceleration\nstring[2] tail\n\
             ===\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n\
             ===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
            "int8 k\nstd_msgs/Header header\nint64 big\ngeometry_msgs/Vector3f angular_velocity\n\
             uint16[3] u\ngeometry_msgs/Vector3 linear_acceleration\nint32 BIG=3\n\
             ===\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring<=8 frame_id\n\
             ===\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
             ===\nMSG: geometry_msgs/Vector3f\nfloat32 x\nfloat32 y\nfloat32 z\n\
             ===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
            "float64[<=4] bounded\ngeometry_msgs/Vector3 angular_velocity\nstring a\nstring b\n\
             uint8 c\ngeometry_msgs/Vector3 linear_acceleration\n\
             ===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
        ];
        for (i, text) in defs.iter().enumerate() {
            for encoding in [Encoding::Cdr, Encoding::Ros1] {
                let plan = ImuPlan::new("geometry_msgs/Imu", text, encoding).unwrap();
                assert!(!plan.fixed.is_empty(), "definition {i}");
                check_fast_equals_general(&plan, 11 + i as u64);
            }
        }
    }

    #[test]
    fn a_sequence_of_messages_takes_the_general_path() {
        let text = "Header header\nKeyValue[] pairs\ngeometry_msgs/Vector3 angular_velocity\n\
             geometry_msgs/Vector3 linear_acceleration\n\
             ===\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
             ===\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
             ===\nMSG: diagnostic_msgs/KeyValue\nstring key\nfloat64 value\n\
             ===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
        let plan = ImuPlan::new("diagnostic_msgs/Imu", text, Encoding::Cdr).unwrap();
        assert!(plan.fixed.is_empty());
        check_fast_equals_general(&plan, 5);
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
