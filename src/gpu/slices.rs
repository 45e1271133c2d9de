//! Work cut to the device's limits. An object too large for one flat dispatch
//! (maxComputeWorkGroupCount), one storage-buffer descriptor (maxStorageBufferRange) or one
//! indexed draw's index values (maxDrawIndexedIndexValue) is packed as several slices, each
//! drawn and dispatched on its own; and the storage buffers the pulling modes read (vertices,
//! indices, triangle colors) are bound in windows, each one descriptor set whose ranges fit
//! the limit, holding whole slices.
//!
//! A slice is a run of the object's triangles, in order, with its own copy of the vertices it
//! uses (re-indexed from 0), so it fits however the mesh orders its vertices; an object that
//! fits is packed as it always was, one slice sharing the object's vertices. Slices draw the
//! same triangles in the same order, so the image is the same as one draw's.

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// The most one slice may hold (from renderer/fit.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SliceLimits {
    /// Triangles: one flat dispatch, and the index and color windows.
    pub triangles: u32,
    /// Vertices: the vertex window, and the index values of one indexed draw.
    pub vertices: u32,
}

#[cfg(test)]
impl SliceLimits {
    /// No limit: every object is one slice.
    pub const NONE: SliceLimits = SliceLimits {
        triangles: u32::MAX,
        vertices: u32::MAX,
    };
}

/// Where one slice's triangles sit in the shared vertex and index buffers (global elements).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slice {
    /// The object it belongs to (its draw block).
    pub draw: usize,
    pub first_index: u32,
    pub index_count: u32,
    /// The slice's first vertex: its index values count from here.
    pub vertex_offset: u32,
    /// Its vertices: every index value is below this.
    pub vertex_count: u32,
}

impl Slice {
    /// Its first triangle, which is also its first slot in the triangle-color buffer.
    pub fn first_triangle(&self) -> u32 {
        self.first_index / 3
    }

    pub fn triangle_count(&self) -> u32 {
        self.index_count / 3
    }
}

/// Every object's triangles, packed into one vertex and one index array as slices.
pub struct Sliced<V> {
    pub vertices: Vec<V>,
    pub indices: Vec<u32>,
    pub slices: Vec<Slice>,
}

/// Pack `meshes` in order, each as slices within `limits`; `vertex` makes the packed vertex
/// from a mesh's vertex. Fails where the packed arrays outgrow 32-bit offsets.
pub fn pack<'m, V>(
    meshes: impl IntoIterator<Item = &'m Mesh>,
    limits: SliceLimits,
    vertex: impl Fn(&Mesh, usize) -> V,
) -> Result<Sliced<V>> {
    debug_assert!(limits.triangles >= 1 && limits.vertices >= 3);
    let mut out = Sliced {
        vertices: Vec::new(),
        indices: Vec::new(),
        slices: Vec::new(),
    };
    // Where each mesh vertex sits in the slice being built (UNSEEN: not yet in it).
    let mut local: Vec<u32> = Vec::new();
    for (draw, mesh) in meshes.into_iter().enumerate() {
        let triangles = mesh.indices.len() / 3;
        let count = mesh.positions.len();
        if triangles <= limits.triangles as usize && count <= limits.vertices as usize {
            let start = out.start(draw)?;
            out.vertices.extend((0..count).map(|v| vertex(mesh, v)));
            out.indices
                .extend_from_slice(&mesh.indices[..3 * triangles]);
            out.finish(start)?;
            continue;
        }
        local.clear();
        local.resize(count, UNSEEN);
        // The mesh vertices of the slice being built, in their slice order.
        let mut used: Vec<u32> = Vec::new();
        let mut slice = out.start(draw)?;
        let mut in_slice = 0u32;
        for t in mesh.indices.chunks_exact(3) {
            let corners = [t[0], t[1], t[2]].map(|i| i as usize);
            // A mesh index beyond its vertices is a loader bug; it must not panic here.
            if corners.iter().any(|&c| c >= count) {
                return Err(Error::Internal(format!(
                    "object {draw}: a triangle names a vertex beyond its {count}"
                )));
            }
            let mut new = 0;
            for (k, &c) in corners.iter().enumerate() {
                if local[c] == UNSEEN && !corners[..k].contains(&c) {
                    new += 1;
                }
            }
            if in_slice == limits.triangles || used.len() + new > limits.vertices as usize {
                out.close(mesh, &mut used, &mut local, &vertex);
                out.finish(slice)?;
                slice = out.start(draw)?;
                in_slice = 0;
            }
            for c in corners {
                if local[c] == UNSEEN {
                    local[c] = used.len() as u32;
                    used.push(c as u32);
                }
                out.indices.push(local[c]);
            }
            in_slice += 1;
        }
        out.close(mesh, &mut used, &mut local, &vertex);
        out.finish(slice)?;
    }
    Ok(out)
}

const UNSEEN: u32 = u32::MAX;

impl<V> Sliced<V> {
    /// A slice starting at the arrays' ends.
    fn start(&self, draw: usize) -> Result<Slice> {
        Ok(Slice {
            draw,
            first_index: offset(self.indices.len(), "indices")?,
            index_count: 0,
            vertex_offset: offset(self.vertices.len(), "vertices")?,
            vertex_count: 0,
        })
    }

    /// Close `slice` at the arrays' ends and keep it.
    fn finish(&mut self, mut slice: Slice) -> Result<()> {
        let end_index = offset(self.indices.len(), "indices")?;
        let end_vertex = offset(self.vertices.len(), "vertices")?;
        slice.index_count = end_index - slice.first_index;
        slice.vertex_count = end_vertex - slice.vertex_offset;
        self.slices.push(slice);
        Ok(())
    }

    /// Append the vertices `used` by the slice being built, and forget them for the next.
    fn close(
        &mut self,
        mesh: &Mesh,
        used: &mut Vec<u32>,
        local: &mut [u32],
        vertex: &impl Fn(&Mesh, usize) -> V,
    ) {
        for &v in used.iter() {
            self.vertices.push(vertex(mesh, v as usize));
            local[v as usize] = UNSEEN;
        }
        used.clear();
    }
}

/// An array length as a 32-bit offset: vertex offsets are signed in vkCmdDrawIndexed, so at
/// most `i32::MAX` vertices; indices are `u32`.
fn offset(len: usize, what: &str) -> Result<u32> {
    let limit = match what {
        "vertices" => i32::MAX as usize,
        _ => u32::MAX as usize,
    };
    if len > limit {
        return Err(Error::DeviceLimit {
            setting: "objects",
            message: format!(
                "the scene's meshes pack into more than {limit} {what}, beyond 32-bit offsets: \
                 use fewer or coarser objects"
            ),
        });
    }
    Ok(len as u32)
}

/// How large a window of one storage buffer may be, in elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowSize {
    /// Elements one descriptor may show (maxStorageBufferRange / element size).
    pub capacity: u64,
    /// A window starts at a multiple of this many elements (its byte offset then meets
    /// minStorageBufferOffsetAlignment).
    pub step: u64,
}

impl WindowSize {
    /// For elements of `element` bytes, `range` bytes per descriptor, offsets aligned to
    /// `align` bytes (a power of two).
    pub fn new(element: u64, range: u64, align: u64) -> Self {
        let lcm = element * align / gcd(element, align);
        WindowSize {
            capacity: range / element,
            step: lcm / element,
        }
    }

    /// The most elements a slice may have so that it fits a window starting at the step at or
    /// below its first element (0 where even one step does not fit).
    pub fn per_slice(&self) -> u64 {
        (self.capacity + 1).saturating_sub(self.step)
    }

    /// Where a window holding element `first` starts.
    fn start(&self, first: u64) -> u64 {
        first / self.step * self.step
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The window sizes of the storage buffers a renderer binds (None: that buffer is not bound
/// as storage, so it needs no window).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowSizes {
    pub vertices: Option<WindowSize>,
    pub indices: Option<WindowSize>,
    pub triangles: Option<WindowSize>,
}

/// One window: where each storage buffer's descriptor starts, in elements.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Window {
    pub first_vertex: u64,
    pub first_index: u64,
    pub first_triangle: u64,
}

/// Group `slices`, in order, into windows: returns the windows and each slice's window. A
/// slice within the `per_slice` sizes always fits the window it starts.
pub fn windows(slices: &[Slice], sizes: &WindowSizes) -> (Vec<Window>, Vec<usize>) {
    let start = |s: &Slice| Window {
        first_vertex: sizes
            .vertices
            .map_or(0, |w| w.start(s.vertex_offset.into())),
        first_index: sizes.indices.map_or(0, |w| w.start(s.first_index.into())),
        first_triangle: sizes
            .triangles
            .map_or(0, |w| w.start(s.first_triangle().into())),
    };
    let within = |size: Option<WindowSize>, first: u64, begin: u32, count: u32| {
        size.is_none_or(|w| {
            u64::from(begin) >= first && u64::from(begin) + u64::from(count) <= first + w.capacity
        })
    };
    let fits = |w: &Window, s: &Slice| {
        // A slice without triangles reads nothing: any window serves it.
        s.index_count == 0
            || (within(
                sizes.vertices,
                w.first_vertex,
                s.vertex_offset,
                s.vertex_count,
            ) && within(sizes.indices, w.first_index, s.first_index, s.index_count)
                && within(
                    sizes.triangles,
                    w.first_triangle,
                    s.first_triangle(),
                    s.triangle_count(),
                ))
    };
    let mut windows: Vec<Window> = Vec::new();
    let mut of_slice = Vec::with_capacity(slices.len());
    for s in slices {
        match windows.last() {
            Some(w) if fits(w, s) => {}
            _ if windows.is_empty() && s.index_count == 0 => windows.push(Window::default()),
            _ => windows.push(start(s)),
        }
        of_slice.push(windows.len() - 1);
    }
    if windows.is_empty() {
        windows.push(Window::default());
    }
    (windows, of_slice)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{sphere, torus};

    fn positions(s: &Sliced<[f32; 3]>, slice: &Slice) -> Vec<[[f32; 3]; 3]> {
        let first = slice.first_index as usize;
        s.indices[first..first + slice.index_count as usize]
            .chunks_exact(3)
            .map(|t| [0, 1, 2].map(|k| s.vertices[(slice.vertex_offset + t[k]) as usize]))
            .collect()
    }

    /// Every triangle, in order, with its corner positions.
    fn triangles(s: &Sliced<[f32; 3]>, draw: usize) -> Vec<[[f32; 3]; 3]> {
        s.slices
            .iter()
            .filter(|x| x.draw == draw)
            .flat_map(|x| positions(s, x))
            .collect()
    }

    fn mesh_triangles(m: &Mesh) -> Vec<[[f32; 3]; 3]> {
        (0..m.triangle_count())
            .map(|t| m.triangle(t).map(|v| m.positions[v]))
            .collect()
    }

    #[test]
    fn slices_hold_every_triangle_in_order_within_the_limits() {
        let meshes = [sphere(16, 8), torus(1.0, 0.3, 12, 9), sphere(3, 2)];
        for limits in [
            SliceLimits::NONE,
            SliceLimits {
                triangles: 7,
                vertices: u32::MAX,
            },
            SliceLimits {
                triangles: u32::MAX,
                vertices: 3,
            },
            SliceLimits {
                triangles: 50,
                vertices: 20,
            },
        ] {
            let s = pack(&meshes, limits, |m, v| m.positions[v]).unwrap();
            for (draw, m) in meshes.iter().enumerate() {
                assert_eq!(triangles(&s, draw), mesh_triangles(m), "{limits:?}");
            }
            for x in &s.slices {
                assert!(x.triangle_count() <= limits.triangles);
                assert!(x.vertex_count <= limits.vertices);
                let first = x.first_index as usize;
                let indices = &s.indices[first..first + x.index_count as usize];
                assert!(indices.iter().all(|&i| i < x.vertex_count), "{limits:?}");
            }
            let ends: Vec<_> = s.slices.iter().map(|x| x.first_index).collect();
            assert!(ends.windows(2).all(|w| w[0] <= w[1]));
        }
        // An object that fits is packed as it always was.
        let s = pack(&meshes, SliceLimits::NONE, |m, v| m.positions[v]).unwrap();
        assert_eq!(s.slices.len(), 3);
        assert_eq!(s.indices[..meshes[0].indices.len()], meshes[0].indices[..]);
    }

    #[test]
    fn a_window_size_leaves_room_for_its_alignment() {
        // 24-byte vertices, 16-byte alignment: windows start every 2 vertices.
        let w = WindowSize::new(24, 1000, 16);
        assert_eq!((w.capacity, w.step), (41, 2));
        assert_eq!(w.per_slice(), 40);
        let w = WindowSize::new(4, 1 << 27, 64);
        assert_eq!(
            (w.capacity, w.step, w.per_slice()),
            (1 << 25, 16, (1 << 25) - 15)
        );
    }

    #[test]
    fn windows_hold_their_slices_within_capacity() {
        let meshes = [torus(1.0, 0.3, 40, 30), sphere(20, 10)];
        let limits = SliceLimits {
            triangles: 37,
            vertices: 29,
        };
        let s = pack(&meshes, limits, |m, v| m.positions[v]).unwrap();
        let sizes = WindowSizes {
            vertices: Some(WindowSize::new(24, 24 * 90, 16)),
            indices: Some(WindowSize::new(4, 4 * 200, 64)),
            triangles: Some(WindowSize::new(16, 16 * 100, 256)),
        };
        let (windows, of) = windows(&s.slices, &sizes);
        assert!(windows.len() > 1);
        for (x, &w) in s.slices.iter().zip(&of) {
            let w = windows[w];
            let (v, i, c) = (
                sizes.vertices.unwrap(),
                sizes.indices.unwrap(),
                sizes.triangles.unwrap(),
            );
            assert!(w.first_vertex % v.step == 0 && w.first_index % i.step == 0);
            assert!(w.first_triangle % c.step == 0);
            assert!(w.first_vertex <= x.vertex_offset.into());
            assert!(u64::from(x.vertex_offset + x.vertex_count) <= w.first_vertex + v.capacity);
            assert!(u64::from(x.first_index + x.index_count) <= w.first_index + i.capacity);
            let end = u64::from(x.first_triangle() + x.triangle_count());
            assert!(end <= w.first_triangle + c.capacity);
        }
        // Without storage bindings there is one window.
        let none = WindowSizes {
            vertices: None,
            indices: None,
            triangles: None,
        };
        assert_eq!(super::windows(&s.slices, &none).0.len(), 1);
    }
}
