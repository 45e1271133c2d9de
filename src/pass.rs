//! What a frame runs, as plain data: the passes a shading mode declares in its row of the mode
//! table (`shading::MODES`). The renderer's bindings, descriptor layouts and pool, buffers and
//! their usages, pipelines, command recording, storage windows, limit checks and `--explain`
//! are all read off these declarations, so no code outside the table names a mode.
//!
//! The form is the small, static cousin of wgpu's pass descriptors and of an engine's render
//! graph: each mode is a fixed list, run in order, once per frame.

/// A scene buffer that a pass reads or writes as storage, beyond the frame, light and draw
/// uniforms that every pass sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Buffer {
    /// The mesh's vertices (position and normal), pulled by index.
    Vertices,
    /// The mesh's triangles as three indices each.
    Indices,
    /// One vec4 per triangle, written by a compute pass (flat's colors, adaptive's bounds).
    TriangleValues,
    /// The triangles a compute pass picked to shade per vertex, laid out as the index buffer...
    PerVertexList,
    /// ...and those it picked to shade per fragment.
    PerFragmentList,
}

impl Buffer {
    pub const ALL: [Buffer; 5] = [
        Buffer::Vertices,
        Buffer::Indices,
        Buffer::TriangleValues,
        Buffer::PerVertexList,
        Buffer::PerFragmentList,
    ];

    /// Its name in messages and in `--explain`.
    pub fn name(self) -> &'static str {
        match self {
            Buffer::Vertices => "vertices",
            Buffer::Indices => "indices",
            Buffer::TriangleValues => "per-triangle values",
            Buffer::PerVertexList => "triangles shaded per vertex",
            Buffer::PerFragmentList => "triangles shaded per fragment",
        }
    }

    /// Bytes of one element, and what there is one element of.
    pub fn element(self) -> (u64, Per) {
        match self {
            // Position and normal, 3 floats each (gpu/upload.rs's GpuVertex; a test holds them
            // equal).
            Buffer::Vertices => (24, Per::Vertex),
            Buffer::Indices | Buffer::PerVertexList | Buffer::PerFragmentList => (4, Per::Index),
            Buffer::TriangleValues => (16, Per::Triangle),
        }
    }

    /// A list of triangles as the index buffer lays them out, which a draw may take its
    /// triangles from.
    pub fn is_index_list(self) -> bool {
        self.element().1 == Per::Index
    }
}

/// What a buffer holds one element of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Per {
    Vertex,
    Index,
    Triangle,
}

/// How a draw gets its triangles' corners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fetch {
    /// The position attribute alone, through the index buffer.
    Positions,
    /// Position and normal attributes, through the index buffer.
    Attributes,
    /// The vertex shader pulls its whole triangle from the vertex and index storage buffers
    /// (drawn without an index buffer), so it can pass per-triangle values on `flat`.
    Pulled,
}

/// Where an indexed draw takes its triangles from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Triangles {
    /// The scene's index buffer: every triangle.
    Scene,
    /// An index list a compute pass of the same mode wrote.
    List(Buffer),
}

/// How a draw uses the depth buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// Test GREATER (reversed Z) and write: the ordinary z-buffer.
    Write,
    /// After the depth pre-pass over the same triangles: test GREATER_OR_EQUAL without
    /// writing, so each pixel is shaded once. Without a pre-pass (`--no-depth-prepass`), `Write`.
    AfterPrepass,
}

/// A compute pass: one invocation per triangle, over every slice of every object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Compute {
    /// `glsl/<shader>.comp` (and `<shader>-generic.comp` for the generic path, where build.rs
    /// made one).
    pub shader: &'static str,
    pub reads: &'static [Buffer],
    pub writes: &'static [Buffer],
}

/// A draw of every object with one graphics pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Draw {
    /// `glsl/<shaders>.vert` and `.frag`.
    pub shaders: &'static str,
    pub fetch: Fetch,
    pub triangles: Triangles,
    /// Storage buffers its vertex shader reads besides what `fetch` pulls.
    pub reads: &'static [Buffer],
    pub depth: Depth,
    /// Interpolates something across the triangle, so it has a screen-linear variant.
    pub interpolates: bool,
    /// Needs varyings of its own for two-sided lighting (Gouraud's back colors), so its shaders
    /// have a two-sided variant (`#ifdef TWO_SIDED_VARYINGS`) and the one-sided one goes without.
    pub two_sided_varyings: bool,
}

/// One step of a frame, in the order the mode lists them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    Compute(Compute),
    /// Depth alone (positions through `Triangles`), so the `Depth::AfterPrepass` draws that
    /// follow over the same triangles shade each pixel once. Left out without the pre-pass.
    DepthPrepass(Triangles),
    Draw(Draw),
    /// A buffer the host reads after the frame, besides the image (adaptive's bounds).
    Readback(Buffer),
}

/// The benchmark's unlit floor: the same geometry, transformed, rasterised and depth-tested,
/// with one constant color.
pub const FLOOR: &[Pass] = &[Pass::Draw(Draw {
    shaders: "floor",
    fetch: Fetch::Positions,
    triangles: Triangles::Scene,
    reads: &[],
    depth: Depth::Write,
    interpolates: false,
    two_sided_varyings: false,
})];

impl Pass {
    /// The storage buffers this pass binds, and whether it writes them.
    pub fn storage(&self) -> Vec<(Buffer, bool)> {
        match self {
            Pass::Compute(c) => c
                .reads
                .iter()
                .map(|&b| (b, false))
                .chain(c.writes.iter().map(|&b| (b, true)))
                .collect(),
            Pass::Draw(d) => {
                let mut v: Vec<(Buffer, bool)> = d.reads.iter().map(|&b| (b, false)).collect();
                if d.fetch == Fetch::Pulled {
                    v.push((Buffer::Vertices, false));
                    v.push((Buffer::Indices, false));
                }
                v
            }
            Pass::DepthPrepass(_) | Pass::Readback(_) => Vec::new(),
        }
    }

    /// Reads vertex attributes through an index buffer (a draw that does not pull, or the
    /// depth pre-pass).
    pub fn reads_attributes(&self) -> bool {
        match self {
            Pass::Draw(d) => d.fetch != Fetch::Pulled,
            Pass::DepthPrepass(_) => true,
            Pass::Compute(_) | Pass::Readback(_) => false,
        }
    }

    /// The index list this pass draws from, if it is not the scene's index buffer.
    pub fn index_list(&self) -> Option<Buffer> {
        match self {
            Pass::Draw(Draw {
                triangles: Triangles::List(b),
                fetch,
                ..
            }) if *fetch != Fetch::Pulled => Some(*b),
            Pass::DepthPrepass(Triangles::List(b)) => Some(*b),
            _ => None,
        }
    }

    /// One line for `--explain`.
    pub fn describe(&self) -> String {
        let triangles = |t: &Triangles| match t {
            Triangles::Scene => "every triangle".to_string(),
            Triangles::List(b) => format!("the {}", b.name()),
        };
        let names = |bs: &[Buffer]| bs.iter().map(|b| b.name()).collect::<Vec<_>>().join(", ");
        match self {
            Pass::Compute(c) => format!(
                "compute {}.comp per triangle: reads {}; writes {}",
                c.shader,
                names(c.reads),
                names(c.writes)
            ),
            Pass::DepthPrepass(t) => format!("depth pre-pass over {}", triangles(t)),
            Pass::Draw(d) => {
                let fetch = match d.fetch {
                    Fetch::Positions => "positions",
                    Fetch::Attributes => "vertex attributes",
                    Fetch::Pulled => "vertices pulled from storage",
                };
                let depth = match d.depth {
                    Depth::Write => "depth test and write",
                    Depth::AfterPrepass => "after the pre-pass: each pixel shaded once",
                };
                let reads = if d.reads.is_empty() {
                    String::new()
                } else {
                    format!(", reads {}", names(d.reads))
                };
                format!(
                    "draw {} over {}, {fetch}{reads}, {depth}",
                    d.shaders,
                    triangles(&d.triangles)
                )
            }
            Pass::Readback(b) => format!("read back the {}", b.name()),
        }
    }
}

/// The pipelines a renderer builds for `passes` (gpu/renderer/pipelines.rs): one per compute
/// pass and per draw, and one depth-only pipeline that every pre-pass shares.
pub fn pipeline_count(passes: &[Pass]) -> usize {
    let per_pass = passes
        .iter()
        .filter(|p| matches!(p, Pass::Compute(_) | Pass::Draw(_)))
        .count();
    let prepass = passes.iter().any(|p| matches!(p, Pass::DepthPrepass(_)));
    per_pass + usize::from(prepass)
}

/// Bytes of the buffers `passes`' compute passes write, for `vertices` vertices and
/// `triangles` triangles, with a host copy of each that is read back. The mesh's own buffers,
/// which no pass writes, are counted with its geometry (`budget::geometry_bytes`).
pub fn written_buffer_bytes(passes: &[Pass], vertices: u64, triangles: u64) -> u64 {
    let written = |b: Buffer| {
        passes
            .iter()
            .any(|p| matches!(p, Pass::Compute(c) if c.writes.contains(&b)))
    };
    Buffer::ALL
        .into_iter()
        .filter(|&b| written(b))
        .map(|b| {
            let (bytes, per) = b.element();
            let count = match per {
                Per::Vertex => vertices,
                Per::Index => triangles.saturating_mul(3),
                Per::Triangle => triangles,
            };
            let copies = if passes.contains(&Pass::Readback(b)) {
                2
            } else {
                1
            };
            bytes.saturating_mul(count).saturating_mul(copies)
        })
        .fold(0, u64::saturating_add)
}

/// A mode's passes as a plan runs them: without the depth pre-pass where it is not wanted,
/// its draws then testing and writing depth themselves.
pub fn resolve(passes: &[Pass], depth_prepass: bool) -> Vec<Pass> {
    passes
        .iter()
        .filter(|p| depth_prepass || !matches!(p, Pass::DepthPrepass(_)))
        .map(|&p| match p {
            Pass::Draw(d) if !depth_prepass => Pass::Draw(Draw {
                depth: Depth::Write,
                ..d
            }),
            p => p,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_the_prepass_draws_write_depth() {
        let passes = [
            Pass::DepthPrepass(Triangles::Scene),
            Pass::Draw(Draw {
                depth: Depth::AfterPrepass,
                ..match FLOOR[0] {
                    Pass::Draw(d) => d,
                    _ => unreachable!(),
                }
            }),
        ];
        assert_eq!(resolve(&passes, true), passes);
        let without = resolve(&passes, false);
        assert_eq!(without.len(), 1);
        assert!(matches!(
            without[0],
            Pass::Draw(Draw {
                depth: Depth::Write,
                ..
            })
        ));
    }
}
