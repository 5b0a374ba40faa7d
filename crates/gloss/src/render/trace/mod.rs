//! A pixel trace (docs/trace.md): one pixel of a frame told in the order
//! the renderer computed it — which triangles each sample's depth test
//! saw, the visible triangle's vertices, its barycentrics, the lighting
//! term by term, the texture lookups, the reflection, the resolve and the
//! encoded bytes. Every number comes from the frame's own prepare, setup
//! and the scalar reference functions of the stages, and the trace's
//! colour is made from its own numbers by the frame's formulas: that its
//! bytes equal the frame's is the test that the explanation is the
//! computation (crates/gloss/tests/suite/trace.rs).

use serde::Serialize;

use crate::color::DisplayTransform;
use crate::error::{Error, Result};
use crate::framebuffer::Framebuffer;
use crate::model::Scene;
use crate::raster::{self, Chunk, Sample, Tiles, Viewport, NO_TRIANGLE, OFF_CENTRE, TILE};

use super::alpha::MaskTest;
use super::prepare::{blended, prepare_frame, Frame, Layer};
use super::scene_maps::scene_maps;
use super::shadows::shadow_maps;
use super::tile::Pass;
use super::{check, enlarged, sample_positions, setup, Progress};

mod surface;
mod text;

pub use surface::{
    ConstantTrace, EdgePoint, GouraudTrace, LevelTrace, LightTrace, LitTrace, LookupTrace,
    PerturbTrace, ReflectionTrace, Scanline, SurfaceTrace, TexelRead, VertexTrace,
};

/// One pixel of a frame, explained ([`Renderer::trace`], docs/trace.md).
/// Colours are linear RGBA; positions are world space unless named.
///
/// [`Renderer::trace`]: super::Renderer::trace
#[derive(Clone, Debug, Serialize)]
pub struct PixelTrace {
    /// The pixel (column, row from the top) and the frame's size.
    pub pixel: [u32; 2],
    /// The frame's width and height.
    pub size: [u32; 2],
    /// The sample positions of the pixel and what each one's depth test saw.
    pub samples: Vec<SampleTrace>,
    /// The pixel's fragments: each set of samples showing one surface (or
    /// the background), shaded once.
    pub fragments: Vec<FragmentTrace>,
    /// Σ (samples of the fragment / samples) × its colour, in fragment
    /// order (one fragment: its colour).
    pub resolved: [f32; 4],
    /// The blended layers laid over it, back to front.
    pub layers: Vec<LayerTrace>,
    /// The pixel's linear colour in the frame.
    pub linear: [f32; 4],
    /// Exposure, tone curve and encoding: the bytes of the picture.
    pub display: DisplayTrace,
    /// With `supersample = k`: the k × k pixels of the large frame this
    /// pixel averages (each traced the same way), empty otherwise.
    pub subpixels: Vec<PixelTrace>,
}

/// One sample position of a pixel.
#[derive(Clone, Debug, Serialize)]
pub struct SampleTrace {
    /// Its offset from the pixel centre, in pixels.
    pub offset: [f32; 2],
    /// Every triangle covering it, in the order they were drawn.
    pub tests: Vec<DepthTest>,
    /// (object, triangle) the sample shows at the end, if any.
    pub shows: Option<[u32; 2]>,
}

/// One triangle's depth test at a sample (test "less" against the
/// nearest depth so far, which starts at 1).
#[derive(Clone, Debug, Serialize)]
pub struct DepthTest {
    /// The object's index in the scene.
    pub object: u32,
    /// The triangle's index in the object's mesh.
    pub triangle: u32,
    /// Its window depth at the sample (0 near, 1 far).
    pub depth: f32,
    /// The depth it was tested against.
    pub against: f32,
    /// It passed the depth test.
    pub nearer: bool,
    /// A cut-out surface: whether its alpha at the sample reached the
    /// cutoff (asked only when the depth test passed).
    pub kept: Option<bool>,
}

/// One fragment of a pixel.
#[derive(Clone, Debug, Serialize)]
pub struct FragmentTrace {
    /// The samples it is made of, and its weight count / samples.
    pub samples: Vec<u32>,
    /// Its weight.
    pub weight: f32,
    /// Where it is shaded, from the pixel centre in pixels: the centre when
    /// its triangle covers it, else its samples' centroid.
    pub at: [f32; 2],
    /// The surface it shows (none: the background).
    pub surface: Option<Box<SurfaceTrace>>,
    /// Its colour.
    pub color: [f32; 4],
}

/// One blended layer over the pixel.
#[derive(Clone, Debug, Serialize)]
pub struct LayerTrace {
    /// The object (and with `blend_order = triangles`, the triangle).
    pub object: u32,
    /// The triangle's index in the object's mesh.
    pub triangle: Option<u32>,
    /// What the layer's own depth test saw at each sample, against the
    /// opaque depths.
    pub samples: Vec<SampleTrace>,
    /// The layer's fragments on this pixel, each with its α.
    pub fragments: Vec<FragmentTrace>,
    /// α of each fragment, in fragment order (× its share of the samples when the pixel is mixed).
    pub alphas: Vec<f32>,
    /// Σ w α c and Σ w α, then C ← Σ w α c + C (1 − Σ w α).
    pub premultiplied: [f32; 3],
    /// Σ w α.
    pub coverage: f32,
    /// The pixel's colour after this layer.
    pub result: [f32; 4],
}

/// The display transform of one pixel.
#[derive(Clone, Debug, Serialize)]
pub struct DisplayTrace {
    /// Stops (×2^exposure), the tone curve and the encoding.
    pub exposure: f32,
    /// The tone curve: none, reinhard, aces or agx.
    pub tone_map: String,
    /// srgb or linear.
    pub encoding: String,
    /// The exposed, tone-mapped value before encoding.
    pub mapped: [f32; 4],
    /// The picture's RGBA bytes.
    pub bytes: [u8; 4],
}

impl PixelTrace {
    /// The trace as JSON (the schema of docs/trace.md).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a trace is plain numbers and strings")
    }

    /// The trace as aligned text with the formula beside each number.
    pub fn to_text(&self) -> String {
        text::render(self)
    }
}

/// The traces of `pixels` of `scene`'s frame, the frame prepared once.
pub(super) fn trace(
    scene: &Scene,
    pixels: &[(u32, u32)],
    four_wide: bool,
) -> Result<Vec<PixelTrace>> {
    let s = &scene.settings;
    if let Some((x, y)) = pixels.iter().find(|(x, y)| *x >= s.width || *y >= s.height) {
        return Err(Error::Invalid {
            what: "pixel",
            message: format!("({x}, {y}) is outside the {}×{} frame", s.width, s.height),
        });
    }
    if s.supersample > 1 {
        return supersampled(scene, pixels, four_wide);
    }
    check(scene)?;
    let samples = sample_positions(s)?;
    let progress = Progress::default();
    let made = scene_maps(scene, four_wide, &progress)?;
    let shadows = shadow_maps(scene, &progress)?;
    let mut fr = prepare_frame(scene, &made, &shadows, four_wide);
    let tiles = Tiles::new(s.width, s.height);
    let chunks = setup(
        &mut fr,
        &tiles,
        &Viewport::new(s.width, s.height).with_samples(s.samples_or_one()),
    );
    pixels
        .iter()
        .map(|&(x, y)| {
            let here = Here {
                fr: &fr,
                chunks: &chunks,
                tile: ((y / TILE) * tiles.cols + x / TILE) as usize,
                x,
                y,
                scene,
            };
            here.trace(&samples)
        })
        .collect()
}

/// `supersample = k`: each pixel's k × k pixels of the large frame, then
/// their mean as [`Framebuffer::downsample_from`] takes it.
fn supersampled(scene: &Scene, pixels: &[(u32, u32)], four_wide: bool) -> Result<Vec<PixelTrace>> {
    let s = &scene.settings;
    let k = s.supersample;
    let big = enlarged(scene)?;
    let subs: Vec<(u32, u32)> = pixels
        .iter()
        .flat_map(|&(x, y)| (0..k * k).map(move |i| (x * k + i % k, y * k + i / k)))
        .collect();
    let mut traces = trace(&big, &subs, four_wide)?.into_iter();
    let mut out = Vec::with_capacity(pixels.len());
    for &(x, y) in pixels {
        let subpixels: Vec<PixelTrace> = traces.by_ref().take((k * k) as usize).collect();
        let mut block = Framebuffer::new(k, k, [0.0; 4])?;
        for (c, sub) in block.color.iter_mut().zip(&subpixels) {
            *c = sub.linear;
        }
        let mut one = Framebuffer::new(1, 1, [0.0; 4])?;
        one.downsample_from(&block, k);
        let linear = one.color[0];
        out.push(PixelTrace {
            pixel: [x, y],
            size: [s.width, s.height],
            samples: Vec::new(),
            fragments: Vec::new(),
            resolved: linear,
            layers: Vec::new(),
            linear,
            display: display(scene, linear)?,
            subpixels,
        });
    }
    Ok(out)
}

/// The pixel being traced, in its frame.
struct Here<'a> {
    fr: &'a Frame<'a>,
    chunks: &'a [Chunk],
    tile: usize,
    x: u32,
    y: u32,
    scene: &'a Scene,
}

/// What one sample's depth tests left: the trace, the stored id (with
/// its [`OFF_CENTRE`] flag, as the raster stores it) and the depth.
struct Seen {
    trace: SampleTrace,
    raw: u32,
    depth: f32,
}

impl Here<'_> {
    /// The pixel's trace: 1. visibility, sample by sample; 2. fragments;
    /// 3. their shading; 4. the resolve; 5. the blended layers, back to
    /// front, against the opaque depths; 6. the display transform.
    fn trace(&self, samples: &[Sample]) -> Result<PixelTrace> {
        let opaque: Vec<Seen> = samples
            .iter()
            .map(|&at| self.visibility(at, Pass::Opaque, 1.0))
            .collect();
        let fragments = self.fragments(samples, &opaque);
        let resolved = resolve(&fragments);
        let mut linear = resolved;
        let mut layers = Vec::new();
        for &layer in &self.fr.layers {
            let seen: Vec<Seen> = samples
                .iter()
                .zip(&opaque)
                .map(|(&at, o)| self.visibility(at, Pass::Layer(layer), o.depth))
                .collect();
            if seen.iter().all(|v| v.raw == NO_TRIANGLE) {
                continue;
            }
            let frags = self.fragments(samples, &seen);
            layers.push(self.blend(layer, seen, frags, &mut linear, samples.len()));
        }
        let s = &self.scene.settings;
        Ok(PixelTrace {
            pixel: [self.x, self.y],
            size: [s.width, s.height],
            samples: opaque.into_iter().map(|s| s.trace).collect(),
            fragments,
            resolved,
            layers,
            linear,
            display: display(self.scene, linear)?,
            subpixels: Vec::new(),
        })
    }

    /// Sample `at`'s depth tests, in primitive order, of the triangles
    /// pass `pass` draws, starting from depth `start` (the raster's).
    fn visibility(&self, at: Sample, pass: Pass, start: f32) -> Seen {
        let (x, y) = (self.x as i32, self.y as i32);
        let mut tests = Vec::new();
        let mut depth = start;
        let mut raw = NO_TRIANGLE;
        let mut shows = None;
        for (c, chunk) in self.chunks.iter().enumerate() {
            for &l in chunk.in_tile(self.tile) {
                let tri = &chunk.tris[l as usize];
                let p = &self.fr.objects[tri.object as usize];
                let layer = p.masked && blended(p.object, p.mesh, tri.triangle as usize);
                let drawn = match pass {
                    Pass::Opaque => !layer,
                    Pass::Layer(Layer::Object(o)) => layer && tri.object == o,
                    Pass::Layer(Layer::Triangle(o, t)) => {
                        layer && tri.object == o && tri.triangle == t
                    }
                };
                if !drawn || !raster::covers(tri, x, y, at) {
                    continue;
                }
                // The raster's depth at the sample and its test "less".
                let z = tri
                    .z
                    .at((x - tri.x0) as f32 + at.px.0, (y - tri.y0) as f32 + at.px.1);
                let nearer = z < depth;
                let mask = match p.masked && !layer {
                    true => MaskTest::of(p.object, p.mesh, tri.triangle as usize, p.eye),
                    false => None,
                };
                let kept = match (&mask, nearer) {
                    (Some(m), true) => Some(m.keeps(tri, x, y, at)),
                    _ => None,
                };
                tests.push(DepthTest {
                    object: tri.object,
                    triangle: tri.triangle,
                    depth: z,
                    against: depth,
                    nearer,
                    kept,
                });
                if nearer && kept != Some(false) {
                    depth = z;
                    raw = raster::sample_id(tri, x, y, at, raster::vis_id(c, l));
                    shows = Some([tri.object, tri.triangle]);
                }
            }
        }
        Seen {
            trace: SampleTrace {
                offset: [at.px.0, at.px.1],
                tests,
                shows,
            },
            raw,
            depth,
        }
    }

    /// The pixel's fragments (conventions §2, "Multisampling"): the samples
    /// showing one stored id, in sample order, each shaded once — at the
    /// centre when its triangle covers it (or the pixel is pure), else at
    /// its samples' centroid.
    fn fragments(&self, samples: &[Sample], seen: &[Seen]) -> Vec<FragmentTrace> {
        let mut groups: Vec<(u32, Vec<u32>, (i32, i32))> = Vec::new();
        for (k, s) in seen.iter().enumerate() {
            let sub = (samples[k].sub.0 as i32, samples[k].sub.1 as i32);
            match groups.iter_mut().find(|g| g.0 == s.raw) {
                Some(g) => {
                    g.1.push(k as u32);
                    g.2 = (g.2 .0 + sub.0, g.2 .1 + sub.1);
                }
                None => groups.push((s.raw, vec![k as u32], sub)),
            }
        }
        let pure = groups.len() == 1;
        let n = samples.len();
        groups
            .into_iter()
            .map(|(raw, members, sum)| {
                let count = members.len() as u32;
                let centre = raw != NO_TRIANGLE && raw & OFF_CENTRE == 0;
                let at = if pure || centre {
                    (0.0, 0.0)
                } else {
                    let d = (count * 256) as f32;
                    (sum.0 as f32 / d, sum.1 as f32 / d)
                };
                let (surface, color) = match raw {
                    NO_TRIANGLE => (None, self.background()),
                    id => {
                        let f = surface::Fragment {
                            fr: self.fr,
                            scene: self.scene,
                            tri: raster::lookup(self.chunks, id & !OFF_CENTRE),
                            x: self.x,
                            y: self.y,
                            at,
                        };
                        let s = f.shade();
                        let c = s.color;
                        (Some(Box::new(s)), [c[0], c[1], c[2], 1.0])
                    }
                };
                FragmentTrace {
                    samples: members,
                    weight: count as f32 * (1.0 / n as f32),
                    at: [at.0, at.1],
                    surface,
                    color,
                }
            })
            .collect()
    }

    /// The background behind the pixel: its colour, or the environment
    /// along its view ray.
    fn background(&self) -> [f32; 4] {
        match &self.fr.background {
            None => self.scene.settings.background,
            Some(b) => b.color(self.x, self.y),
        }
    }
}

impl Here<'_> {
    /// Lays one blended layer over `linear` (conventions §2, "Blending"):
    /// C ← Σ w α c + C (1 − Σ w α) over the layer's fragments, α each
    /// one's alpha at its shading point (a pure pixel's at its centre).
    fn blend(
        &self,
        layer: Layer,
        seen: Vec<Seen>,
        fragments: Vec<FragmentTrace>,
        linear: &mut [f32; 4],
        n: usize,
    ) -> LayerTrace {
        let (object, triangle) = match layer {
            Layer::Object(o) => (o, None),
            Layer::Triangle(o, t) => (o, Some(t)),
        };
        let alpha_of = |f: &FragmentTrace, at: Sample| -> f32 {
            let Some(s) = &f.surface else { return 0.0 };
            let tri = raster::lookup(self.chunks, seen[f.samples[0] as usize].raw & !OFF_CENTRE);
            let p = &self.fr.objects[s.object as usize];
            MaskTest::of(p.object, p.mesh, s.triangle as usize, p.eye)
                .map_or(1.0, |m| m.alpha(tri, self.x as i32, self.y as i32, at))
        };
        let (mut rgb, mut a) = ([0.0f32; 3], 0.0f32);
        let mut alphas = Vec::new();
        if fragments.len() == 1 {
            let f = &fragments[0];
            let alpha = alpha_of(f, Sample::CENTRE);
            rgb = [0, 1, 2].map(|k| alpha * f.color[k]);
            a = alpha;
            alphas.push(alpha);
        } else {
            let inv = 1.0 / n as f32;
            for f in &fragments {
                let at = Sample {
                    sub: (0, 0),
                    px: (f.at[0], f.at[1]),
                };
                let alpha = alpha_of(f, at) * f.samples.len() as f32 * inv;
                alphas.push(alpha);
                if f.surface.is_some() {
                    for (c, v) in rgb.iter_mut().zip(f.color) {
                        *c += alpha * v;
                    }
                    a += alpha;
                }
            }
        }
        let keep = 1.0 - a;
        for k in 0..3 {
            linear[k] = rgb[k] + linear[k] * keep;
        }
        linear[3] = a + linear[3] * keep;
        LayerTrace {
            object,
            triangle,
            samples: seen.into_iter().map(|s| s.trace).collect(),
            fragments,
            alphas,
            premultiplied: rgb,
            coverage: a,
            result: *linear,
        }
    }
}

/// The fragments' coverage-weighted mean (conventions §2, "Multisampling").
fn resolve(fragments: &[FragmentTrace]) -> [f32; 4] {
    if fragments.len() == 1 {
        return fragments[0].color;
    }
    let mut acc = [0.0f32; 4];
    for f in fragments {
        for (a, v) in acc.iter_mut().zip(f.color) {
            *a += f.weight * v;
        }
    }
    acc
}

/// The display transform of `linear`, by the frame's own encoder.
fn display(scene: &Scene, linear: [f32; 4]) -> Result<DisplayTrace> {
    let t: DisplayTransform = scene.settings.display();
    let b = Framebuffer::new(1, 1, linear)?.to_rgba8(t);
    Ok(DisplayTrace {
        exposure: t.exposure,
        tone_map: format!("{:?}", t.tone_map).to_lowercase(),
        encoding: format!("{:?}", t.encoding).to_lowercase(),
        mapped: t.apply(linear),
        bytes: [b[0], b[1], b[2], b[3]],
    })
}
