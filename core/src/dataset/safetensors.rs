//! A minimal safetensors writer (the format: an 8-byte little-endian header
//! length, a JSON header of name -> dtype/shape/offsets, then the raw
//! little-endian data). The trainer reads it with a few lines of NumPy.

use std::collections::BTreeMap;
use std::io::Write;

/// One tensor's data.
pub enum Data {
    F32(Vec<f32>),
    I32(Vec<i32>),
}

/// Tensors by name, written in name order (deterministic).
#[derive(Default)]
pub struct Tensors {
    tensors: BTreeMap<String, (Vec<usize>, Data)>,
}

impl Tensors {
    pub fn f32(&mut self, name: &str, shape: &[usize], data: Vec<f32>) {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len(), "{name}");
        self.tensors
            .insert(name.to_string(), (shape.to_vec(), Data::F32(data)));
    }

    pub fn i32(&mut self, name: &str, shape: &[usize], data: Vec<i32>) {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len(), "{name}");
        self.tensors
            .insert(name.to_string(), (shape.to_vec(), Data::I32(data)));
    }

    pub fn write(
        &self,
        w: &mut impl Write,
        metadata: &BTreeMap<String, String>,
    ) -> std::io::Result<()> {
        let mut header = serde_json::Map::new();
        if !metadata.is_empty() {
            header.insert("__metadata__".into(), serde_json::to_value(metadata)?);
        }
        let mut offset = 0usize;
        for (name, (shape, data)) in &self.tensors {
            let (dtype, len) = match data {
                Data::F32(v) => ("F32", v.len() * 4),
                Data::I32(v) => ("I32", v.len() * 4),
            };
            header.insert(
                name.clone(),
                serde_json::json!({"dtype": dtype, "shape": shape, "data_offsets": [offset, offset + len]}),
            );
            offset += len;
        }
        let mut json = serde_json::to_string(&header)?;
        while json.len() % 8 != 0 {
            json.push(' ');
        }
        w.write_all(&(json.len() as u64).to_le_bytes())?;
        w.write_all(json.as_bytes())?;
        for (_, data) in self.tensors.values() {
            match data {
                Data::F32(v) => {
                    for x in v {
                        w.write_all(&x.to_le_bytes())?;
                    }
                }
                Data::I32(v) => {
                    for x in v {
                        w.write_all(&x.to_le_bytes())?;
                    }
                }
            }
        }
        Ok(())
    }
}
