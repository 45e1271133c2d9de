//! glTF files the tests write themselves: one binary buffer of accessors, a JSON document
//! around it, saved as `.gltf` (the buffer as a base64 data URI) or `.glb`.

use std::path::Path;

use base64::Engine as _;
use serde_json::{json, Value};

/// The buffer and its accessors; `document` puts them into a glTF JSON document.
#[derive(Default)]
pub struct Buffer {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffer {
    fn view(&mut self, data: &[u8], target: u32) -> usize {
        self.bytes.resize(self.bytes.len().next_multiple_of(4), 0);
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len(), "target": target
        }));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }

    /// A float VEC3 accessor (positions get min and max, as glTF requires).
    pub fn vec3(&mut self, v: &[[f32; 3]]) -> usize {
        let view = self.view(bytemuck::cast_slice(v), 34962);
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in v {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        self.accessors.push(json!({
            "bufferView": view, "componentType": 5126, "count": v.len(), "type": "VEC3",
            "min": lo, "max": hi
        }));
        self.accessors.len() - 1
    }

    /// A u32 index accessor.
    pub fn indices(&mut self, i: &[u32]) -> usize {
        let view = self.view(bytemuck::cast_slice(i), 34963);
        self.accessors.push(json!({
            "bufferView": view, "componentType": 5125, "count": i.len(), "type": "SCALAR"
        }));
        self.accessors.len() - 1
    }

    /// `rest` (nodes, meshes, ...) with asset, buffers, views and accessors added; the
    /// buffer's uri is left for `write_gltf`.
    pub fn document(&self, rest: Value) -> Value {
        let mut doc = rest;
        doc["asset"] = json!({"version": "2.0", "generator": "vkshade tests"});
        doc["buffers"] = json!([{"byteLength": self.bytes.len()}]);
        doc["bufferViews"] = Value::Array(self.views.clone());
        doc["accessors"] = Value::Array(self.accessors.clone());
        doc
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// `doc` as a `.gltf` with `bytes` as its first buffer's base64 data URI.
pub fn write_gltf(path: &Path, doc: &Value, bytes: &[u8]) {
    let mut doc = doc.clone();
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ));
    std::fs::write(path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
}

/// `doc` as a `.glb`: the 12-byte header, the JSON chunk and the BIN chunk, each padded to 4.
pub fn write_glb(path: &Path, doc: &Value, bytes: &[u8]) {
    let mut json = serde_json::to_vec(doc).unwrap();
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut bin = bytes.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    std::fs::write(path, out).unwrap();
}
