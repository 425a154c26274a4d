//! Reading NumPy `.npy` files: flowtank's own field stacks and a researcher's arrays (format
//! versions 1.0, 2.0 and 3.0; float32 or float64 in either byte order; C or Fortran order).
//!
//! The format (NumPy's `numpy.lib.format`): the magic `\x93NUMPY`, a major and a minor version
//! byte, the header's length (u16 little-endian in version 1, u32 in 2 and 3), the header (a
//! Python dict literal with `descr`, `fortran_order` and `shape`, padded with spaces and ended
//! by a newline), then the data. Everything read from the file is checked before it sizes an
//! allocation: a header that says more data than the file holds is refused, not trusted.

use std::path::Path;

/// Why a `.npy` file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin}: {detail}")]
pub struct NpyError {
    /// The file (or "<bytes>").
    pub origin: String,
    pub detail: String,
}

/// The values of an array, in C order, in the file's precision.
#[derive(Debug, Clone, PartialEq)]
pub enum NpyValues {
    F32(Vec<f32>),
    F64(Vec<f64>),
}

impl NpyValues {
    /// Number of values.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::F32(v) => v.len(),
            Self::F64(v) => v.len(),
        }
    }

    /// True for an array without values.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` as f64 (None past the end).
    #[must_use]
    pub fn get(&self, i: usize) -> Option<f64> {
        match self {
            Self::F32(v) => v.get(i).map(|x| f64::from(*x)),
            Self::F64(v) => v.get(i).copied(),
        }
    }
}

/// An array read from a `.npy` file.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// The shape as written (C order: the last index varies fastest in `values`).
    pub shape: Vec<usize>,
    pub values: NpyValues,
    /// Bytes after the array's data (a stack cut by a killed writer leaves part of a frame:
    /// its header counts only whole frames); NumPy ignores them too.
    pub trailing_bytes: usize,
}

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Largest header this reader accepts (NumPy itself refuses headers over 10000 bytes unless
/// told otherwise; flowtank writes 128).
const MAX_HEADER_LEN: usize = 1 << 20;

/// Reads `path`.
///
/// # Errors
/// The file cannot be read, or is not an array this reader takes (the detail says why).
pub fn read_npy(path: &Path) -> Result<NpyArray, NpyError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| NpyError {
        origin: origin.clone(),
        detail: format!("cannot read: {e}"),
    })?;
    parse_npy(&origin, &bytes)
}

/// Parses the bytes of a `.npy` file; `origin` names it in errors.
///
/// # Errors
/// Not an array this reader takes (the detail says why).
pub fn parse_npy(origin: &str, bytes: &[u8]) -> Result<NpyArray, NpyError> {
    let err = |detail: String| NpyError {
        origin: origin.to_owned(),
        detail,
    };
    if bytes.len() < 8 || &bytes[..6] != MAGIC {
        return Err(err("not a .npy file (no \\x93NUMPY magic)".into()));
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (len_bytes, utf8) = match major {
        1 => (2, false),
        2 => (4, false),
        3 => (4, true),
        _ => {
            return Err(err(format!(
                "format version {major}.{minor}: this reader takes 1.0, 2.0 and 3.0"
            )));
        }
    };
    let start = 8 + len_bytes;
    let len_field = bytes
        .get(8..start)
        .ok_or_else(|| err("the file ends inside the header length".into()))?;
    let header_len = len_field
        .iter()
        .rev()
        .fold(0usize, |n, b| (n << 8) | usize::from(*b));
    if header_len > MAX_HEADER_LEN {
        return Err(err(format!(
            "a header of {header_len} bytes (at most {MAX_HEADER_LEN})"
        )));
    }
    let end = start + header_len;
    let header = bytes
        .get(start..end)
        .ok_or_else(|| err(format!("the file ends inside its {header_len}-byte header")))?;
    let header: String = if utf8 {
        std::str::from_utf8(header)
            .map_err(|_| err("the header is not UTF-8".into()))?
            .to_owned()
    } else {
        // latin-1: every byte is the code point of the same value
        header.iter().map(|&b| char::from(b)).collect()
    };
    let dict =
        Header::parse(&header).map_err(|d| err(format!("header `{}`: {d}", header.trim())))?;
    let count = dict
        .shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .ok_or_else(|| {
            err(format!(
                "shape {:?} holds more values than memory",
                dict.shape
            ))
        })?;
    let data = &bytes[end..];
    let need = count.checked_mul(dict.dtype.size).ok_or_else(|| {
        err(format!(
            "shape {:?} holds more bytes than memory",
            dict.shape
        ))
    })?;
    if data.len() < need {
        return Err(err(format!(
            "shape {:?} of {} needs {need} data bytes, the file has {}",
            dict.shape,
            dict.dtype.descr,
            data.len()
        )));
    }
    let words = data[..need].chunks_exact(dict.dtype.size);
    let mut values = match (dict.dtype.size, dict.dtype.little_endian) {
        (4, true) => NpyValues::F32(
            words
                .map(|w| f32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                .collect(),
        ),
        (4, false) => NpyValues::F32(
            words
                .map(|w| f32::from_be_bytes([w[0], w[1], w[2], w[3]]))
                .collect(),
        ),
        (_, little) => NpyValues::F64(
            words
                .map(|w| {
                    let a = [w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]];
                    if little {
                        f64::from_le_bytes(a)
                    } else {
                        f64::from_be_bytes(a)
                    }
                })
                .collect(),
        ),
    };
    if dict.fortran_order && dict.shape.len() > 1 {
        values = match values {
            NpyValues::F32(v) => NpyValues::F32(to_c_order(&v, &dict.shape)),
            NpyValues::F64(v) => NpyValues::F64(to_c_order(&v, &dict.shape)),
        };
    }
    Ok(NpyArray {
        shape: dict.shape,
        values,
        trailing_bytes: data.len() - need,
    })
}

/// Reorders Fortran-order (first index fastest) values into C order (last index fastest).
fn to_c_order<T: Copy>(fortran: &[T], shape: &[usize]) -> Vec<T> {
    let mut c = Vec::with_capacity(fortran.len());
    // strides of the Fortran layout
    let mut strides = Vec::with_capacity(shape.len());
    let mut s = 1usize;
    for &d in shape {
        strides.push(s);
        s = s.saturating_mul(d);
    }
    let mut index = vec![0usize; shape.len()];
    for _ in 0..fortran.len() {
        let at: usize = index.iter().zip(&strides).map(|(i, s)| i * s).sum();
        c.push(fortran[at]);
        // the next C-order index: the last dimension first
        for k in (0..shape.len()).rev() {
            index[k] += 1;
            if index[k] < shape[k] {
                break;
            }
            index[k] = 0;
        }
    }
    c
}

/// The element type of `descr`.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Dtype {
    descr: String,
    size: usize,
    little_endian: bool,
}

impl Dtype {
    fn of(descr: &str) -> Result<Self, String> {
        // by character: a header is latin-1 or UTF-8, and its first character may be wider
        // than a byte
        let mut chars = descr.chars();
        let order = chars.next();
        let size = match chars.as_str() {
            "f4" => 4,
            "f8" => 8,
            _ => 0,
        };
        let little_endian = match order {
            Some('<') => true,
            Some('>') => false,
            // the writer's native order
            Some('=') => cfg!(target_endian = "little"),
            _ => false,
        };
        if size == 0 || !matches!(order, Some('<' | '>' | '=')) {
            return Err(format!(
                "dtype `{descr}`: this reader takes float32 (`<f4`, `>f4`) and float64 \
                 (`<f8`, `>f8`)"
            ));
        }
        Ok(Self {
            descr: descr.to_owned(),
            size,
            little_endian,
        })
    }
}

/// The header dict.
#[derive(Debug)]
struct Header {
    dtype: Dtype,
    fortran_order: bool,
    shape: Vec<usize>,
}

/// One value of the header's Python literal.
#[derive(Debug, PartialEq)]
enum Literal {
    Str(String),
    Bool(bool),
    Tuple(Vec<usize>),
}

impl Header {
    fn parse(text: &str) -> Result<Self, String> {
        let mut p = Parser {
            chars: text.trim().chars().collect(),
            at: 0,
        };
        p.expect('{')?;
        let (mut descr, mut fortran, mut shape) = (None, None, None);
        loop {
            p.skip_space();
            if p.eat('}') {
                break;
            }
            let key = p.string()?;
            p.skip_space();
            p.expect(':')?;
            p.skip_space();
            let value = p.literal()?;
            let slot_taken = match (key.as_str(), value) {
                ("descr", Literal::Str(s)) => descr.replace(s).is_some(),
                ("fortran_order", Literal::Bool(b)) => fortran.replace(b).is_some(),
                ("shape", Literal::Tuple(t)) => shape.replace(t).is_some(),
                ("descr" | "fortran_order" | "shape", v) => {
                    return Err(format!("`{key}` has the wrong kind of value ({v:?})"));
                }
                _ => return Err(format!("unknown key `{key}`")),
            };
            if slot_taken {
                return Err(format!("`{key}` is given twice"));
            }
            p.skip_space();
            if !p.eat(',') {
                p.skip_space();
                p.expect('}')?;
                break;
            }
        }
        p.skip_space();
        if p.at != p.chars.len() {
            return Err("text after the dict".into());
        }
        Ok(Self {
            dtype: Dtype::of(&descr.ok_or("no `descr`")?)?,
            fortran_order: fortran.ok_or("no `fortran_order`")?,
            shape: shape.ok_or("no `shape`")?,
        })
    }
}

struct Parser {
    chars: Vec<char>,
    at: usize,
}

impl Parser {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.at).copied()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.at += 1;
        }
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char) -> Result<(), String> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(format!("expected `{c}` at character {}", self.at))
        }
    }

    fn string(&mut self) -> Result<String, String> {
        let quote = match self.peek() {
            Some(q @ ('\'' | '"')) => q,
            _ => return Err(format!("expected a quoted string at character {}", self.at)),
        };
        self.at += 1;
        let mut s = String::new();
        loop {
            match self.peek() {
                None => return Err("a string that does not end".into()),
                Some(c) if c == quote => {
                    self.at += 1;
                    return Ok(s);
                }
                Some(c) => {
                    s.push(c);
                    self.at += 1;
                }
            }
        }
    }

    fn literal(&mut self) -> Result<Literal, String> {
        match self.peek() {
            Some('\'' | '"') => self.string().map(Literal::Str),
            Some('(') => self.tuple().map(Literal::Tuple),
            _ => {
                let word: String = self.chars[self.at..]
                    .iter()
                    .take_while(|c| c.is_ascii_alphabetic())
                    .collect();
                self.at += word.chars().count();
                match word.as_str() {
                    "True" => Ok(Literal::Bool(true)),
                    "False" => Ok(Literal::Bool(false)),
                    _ => Err(format!("unexpected value at character {}", self.at)),
                }
            }
        }
    }

    /// `()`, `(n,)`, `(n, m, ...)` with an optional trailing comma.
    fn tuple(&mut self) -> Result<Vec<usize>, String> {
        self.expect('(')?;
        let mut dims = Vec::new();
        loop {
            self.skip_space();
            if self.eat(')') {
                return Ok(dims);
            }
            let digits: String = self.chars[self.at..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .collect();
            if digits.is_empty() {
                return Err(format!("expected a dimension at character {}", self.at));
            }
            self.at += digits.len();
            dims.push(
                digits
                    .parse()
                    .map_err(|_| format!("dimension {digits} does not fit in memory"))?,
            );
            self.skip_space();
            if !self.eat(',') {
                self.skip_space();
                self.expect(')')?;
                return Ok(dims);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::npy::{NpyDtype, NpyStackWriter, write_npy};

    fn file(header: &str, data: &[u8]) -> Vec<u8> {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&u16::try_from(header.len()).unwrap().to_le_bytes());
        b.extend_from_slice(header.as_bytes());
        b.extend_from_slice(data);
        b
    }

    #[test]
    fn flowtanks_own_files_read_back_exactly() {
        let dir = std::env::temp_dir().join(format!("flowtank-npy-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plain = dir.join("plain.npy");
        let values: Vec<f32> = (0..24).map(|i| i as f32 * 0.25 - 1.0).collect();
        write_npy(&plain, &[2, 3, 4], &values).unwrap();
        let a = read_npy(&plain).unwrap();
        assert_eq!(a.shape, vec![2, 3, 4]);
        assert_eq!(a.values, NpyValues::F32(values));
        assert_eq!(a.trailing_bytes, 0);
        let stack = dir.join("stack.npy");
        let mut w = NpyStackWriter::create(&stack, &[2], NpyDtype::F64).unwrap();
        w.append_f64(&[0.1, 1e-300]).unwrap();
        w.append_f64(&[f64::MAX, -0.0]).unwrap();
        w.finish().unwrap();
        let s = read_npy(&stack).unwrap();
        assert_eq!(s.shape, vec![2, 2]);
        assert_eq!(s.values, NpyValues::F64(vec![0.1, 1e-300, f64::MAX, -0.0]));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn fortran_order_and_big_endian_arrays_come_out_in_c_order() {
        // the 2 x 3 array [[0, 1, 2], [3, 4, 5]] stored column by column, big-endian
        let data: Vec<u8> = [0.0f32, 3.0, 1.0, 4.0, 2.0, 5.0]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let a = parse_npy(
            "f.npy",
            &file(
                "{'descr': '>f4', 'fortran_order': True, 'shape': (2, 3), }\n",
                &data,
            ),
        )
        .unwrap();
        assert_eq!(a.values, NpyValues::F32(vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]));
    }

    #[test]
    fn a_file_that_claims_more_than_it_holds_is_refused_with_the_reason() {
        // a descr whose first character is wider than a byte (found by fuzzing: it panicked)
        let header = b"{'descr': '\xff\xff<f4', 'fortran_order': False, 'shape': (1,), }";
        let mut wide = MAGIC.to_vec();
        wide.extend_from_slice(&[1, 0]);
        wide.extend_from_slice(&u16::try_from(header.len()).unwrap().to_le_bytes());
        wide.extend_from_slice(header);
        wide.extend_from_slice(&[0; 4]);
        let cases: [(&[u8], &str); 8] = [
            (&wide, "this reader takes float32"),
            (b"not numpy", "magic"),
            (b"\x93NUMPY\x09\x00\x10\x00", "format version 9.0"),
            (
                b"\x93NUMPY\x01\x00\xff\xff{",
                "ends inside its 65535-byte header",
            ),
            (
                &file(
                    "{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000000, 1000000000000), }",
                    b"",
                ),
                "more values than memory",
            ),
            (
                &file(
                    "{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }",
                    &[0; 31],
                ),
                "needs 32 data bytes, the file has 31",
            ),
            (
                &file(
                    "{'descr': '|O', 'fortran_order': False, 'shape': (1,), }",
                    &[0; 8],
                ),
                "float32",
            ),
            (
                &file(
                    "{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (), }",
                    &[0; 4],
                ),
                "given twice",
            ),
        ];
        for (bytes, why) in cases {
            let e = parse_npy("x.npy", bytes).unwrap_err();
            assert!(e.to_string().contains(why), "{e} (expected {why})");
        }
    }
}
