//! A tiny hand-written CDR (XCDR1, little endian) encoder for test payloads: the 4-byte
//! encapsulation header 00 01 00 00, then the fields, each aligned to its size relative to
//! the end of that header.

#![allow(dead_code)]

pub struct Cdr {
    buf: Vec<u8>,
}

impl Default for Cdr {
    fn default() -> Self {
        Self::new()
    }
}

impl Cdr {
    pub fn new() -> Self {
        Cdr {
            buf: vec![0x00, 0x01, 0x00, 0x00],
        }
    }

    fn align(&mut self, n: usize) {
        while (self.buf.len() - 4) % n != 0 {
            self.buf.push(0);
        }
    }

    pub fn u8(mut self, v: u8) -> Self {
        self.buf.push(v);
        self
    }

    pub fn bool(self, v: bool) -> Self {
        self.u8(v as u8)
    }

    pub fn i32(mut self, v: i32) -> Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn u32(mut self, v: u32) -> Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn f64(mut self, v: f64) -> Self {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn string(mut self, s: &str) -> Self {
        self = self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        self
    }

    pub fn f64_seq(mut self, v: &[f64]) -> Self {
        self = self.u32(v.len() as u32);
        for x in v {
            self = self.f64(*x);
        }
        self
    }

    /// std_msgs/Header.
    pub fn header(self, sec: i32, nanosec: u32, frame_id: &str) -> Self {
        self.i32(sec).u32(nanosec).string(frame_id)
    }

    pub fn point(self, x: f64, y: f64, z: f64) -> Self {
        self.f64(x).f64(y).f64(z)
    }

    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}
