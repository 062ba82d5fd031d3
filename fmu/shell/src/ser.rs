//! Little-endian byte writer and bounds-checked reader for serialized FMU states, and the part
//! of a serialized state both standards share (the variable values and the model's own state).

use crate::model::{Env, Model};
use crate::vars::{Kind, Values, Var};
use std::ffi::CString;

/// Append values to a byte vector.
pub trait Put {
    /// u8.
    fn put_u8(&mut self, v: u8);
    /// u32.
    fn put_u32(&mut self, v: u32);
    /// u64.
    fn put_u64(&mut self, v: u64);
    /// f64 (bit pattern, so NaN payloads and signed zeros round-trip).
    fn put_f64(&mut self, v: f64);
    /// Length-prefixed bytes.
    fn put_bytes(&mut self, v: &[u8]);
}

impl Put for Vec<u8> {
    fn put_u8(&mut self, v: u8) {
        self.push(v);
    }
    fn put_u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_f64(&mut self, v: f64) {
        self.put_u64(v.to_bits());
    }
    fn put_bytes(&mut self, v: &[u8]) {
        self.put_u32(v.len() as u32);
        self.extend_from_slice(v);
    }
}

/// Reads what [`Put`] wrote; every read checks the remaining length.
#[derive(Debug)]
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.data.len() - self.pos < n {
            return Err(format!(
                "serialized state truncated: needed {n} more bytes at offset {} of {}",
                self.pos,
                self.data.len()
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// u8.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    /// u32.
    pub fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// u64.
    pub fn u64(&mut self) -> Result<u64, String> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    /// f64.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }

    /// Length-prefixed bytes.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()? as usize;
        self.take(n)
    }

    /// All bytes consumed.
    pub fn finish(&self) -> Result<(), String> {
        if self.pos == self.data.len() {
            Ok(())
        } else {
            Err(format!(
                "serialized state has {} unexpected trailing bytes",
                self.data.len() - self.pos
            ))
        }
    }
}

/// Append the variable values of table `vars` and the model's own state.
pub fn put_values_and_model<M: Model>(out: &mut Vec<u8>, vars: &[Var], values: &Values, model: &M) {
    out.put_u32(vars.len() as u32);
    for (i, v) in vars.iter().enumerate() {
        match v.kind {
            Kind::Real => out.put_f64(values.real[i]),
            Kind::Integer => out.put_u32(values.int[i] as u32),
            Kind::Boolean => out.put_u8(values.boolean[i] as u8),
            Kind::String => out.put_bytes(values.string[i].as_bytes()),
        }
    }
    let mut blob = Vec::new();
    model.write_state(&mut blob);
    out.put_bytes(&blob);
}

/// Read what [`put_values_and_model`] wrote; the model starts as a copy of `current` and reads
/// its state with the values read (so it may rebuild itself from their parameters).
pub fn read_values_and_model<M: Model>(
    r: &mut Reader,
    vars: &[Var],
    current: &M,
    env: &Env,
) -> Result<(Values, M), String> {
    let n = r.u32()? as usize;
    if n != vars.len() {
        return Err(format!("serialized state has {n} variables, this FMU {}", vars.len()));
    }
    let mut values = Values::start(vars);
    for (i, v) in vars.iter().enumerate() {
        match v.kind {
            Kind::Real => values.real[i] = r.f64()?,
            Kind::Integer => values.int[i] = r.u32()? as i32,
            Kind::Boolean => values.boolean[i] = r.u8()? != 0,
            Kind::String => {
                values.string[i] =
                    CString::new(r.bytes()?.to_vec()).map_err(|_| format!("string {} contains NUL", v.name))?
            }
        }
    }
    let blob = r.bytes()?;
    r.finish()?;
    let mut model = current.clone();
    let mut mr = Reader::new(blob);
    model.read_state(&mut mr, &values, env)?;
    mr.finish()?;
    Ok((values, model))
}
