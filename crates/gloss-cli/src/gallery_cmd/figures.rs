//! The lecture's figures (../shared/reference/lecture-shading-and-texturing.txt),
//! in its order: for each, what the lecture says, a caption that says what
//! the pictures show and what to look at, and the sources that make the
//! pictures — scene files (`crates/gloss-cli/gallery/*.toml`, embedded, with
//! `@KEY@` placeholders filled per picture), `gloss mipmaps` runs and the
//! photographs. Captions are HTML written here; nothing in them comes from
//! the user.

use super::{Photos, Scale};

/// One figure of the page.
pub struct Figure {
    /// The HTML id (the figure's anchor).
    pub id: &'static str,
    pub title: &'static str,
    /// The lecture's words the figure illustrates (plain text).
    pub lecture: &'static str,
    /// What the pictures show and what to look at (HTML).
    pub caption: &'static str,
    pub sources: Vec<Source>,
    /// Lays the pictures out as a table, row by row, instead of a row.
    pub grid: Option<Grid>,
    /// Slots for what is still to come, and what was left out and why (HTML).
    pub notes: Vec<String>,
}

/// A table's headers: its columns', then its rows'.
pub struct Grid {
    pub corner: &'static str,
    pub columns: Vec<&'static str>,
    pub rows: Vec<&'static str>,
}

/// What makes a figure's pictures.
pub enum Source {
    /// A file a scene reads, written beside it.
    File {
        name: &'static str,
        text: &'static str,
    },
    /// A scene file written as `stem.toml`, rendered to `stem.png` by `gloss render`.
    Render(Render),
    /// `gloss mipmaps --procedural NAME --size N -o DIR`.
    Mipmaps(Mipmaps),
    /// The photographs, written as `photos/px.png` … `photos/nz.png`.
    Photos,
}

pub struct Render {
    pub stem: String,
    pub text: String,
    pub label: String,
    pub alt: String,
    /// Files beside the scene that it reads (linked with it; text files shown too).
    pub inputs: Vec<String>,
    /// Pixels whose first byte the label quotes, read from the picture.
    pub probes: Vec<(u32, u32)>,
    pub scale: Scale,
}

pub struct Mipmaps {
    pub dir: &'static str,
    pub procedural: &'static str,
    pub size: u32,
    /// Every level on the page (labelled by level), or level 0 alone (by `label`).
    pub all_levels: bool,
    pub label: &'static str,
    pub alt: &'static str,
    pub scale: Scale,
}

const SHADING: &str = include_str!("../../gallery/shading.toml");
const CLOSEUP: &str = include_str!("../../gallery/closeup.toml");
const MACH_BANDS: &str = include_str!("../../gallery/mach-bands.toml");
const EDGE: &str = include_str!("../../gallery/interpolation-edge.toml");
const ROW: &str = include_str!("../../gallery/interpolation-row.toml");
const EDGE_OBJ: &str = include_str!("../../gallery/lecture-edge.obj");
const ROW_OBJ: &str = include_str!("../../gallery/lecture-row.obj");
const CHECKER: &str = include_str!("../../gallery/checker.toml");
const TWO_PART: &str = include_str!("../../gallery/two-part.toml");
const MAGNIFICATION: &str = include_str!("../../gallery/magnification.toml");
const MINIFICATION: &str = include_str!("../../gallery/minification.toml");
const FILTERING: &str = include_str!("../../gallery/filtering.toml");
const BUMP: &str = include_str!("../../gallery/bump.toml");
const ENVIRONMENT: &str = include_str!("../../gallery/environment.toml");
const SURROUNDINGS: &str = include_str!("../../gallery/surroundings.toml");

/// `template` with each `@KEY@` replaced by its value.
pub fn fill(template: &str, keys: &[(&str, &str)]) -> String {
    keys.iter().fold(template.to_string(), |t, (k, v)| {
        t.replace(&format!("@{k}@"), v)
    })
}

/// A render of `template` filled with `keys`, shown at its own size.
fn render(stem: &str, template: &str, keys: &[(&str, &str)], label: &str, alt: &str) -> Render {
    Render {
        stem: stem.to_string(),
        text: fill(template, keys),
        label: label.to_string(),
        alt: alt.to_string(),
        inputs: Vec::new(),
        probes: Vec::new(),
        scale: Scale::Natural,
    }
}

/// One variant of a template: its name (the stem is `PREFIX-NAME`), label,
/// alt text and the `@KEY@` values that make it.
type Variant<'a> = (&'a str, &'a str, &'a str, &'a [(&'a str, &'a str)]);

/// A render of `template` per variant, shown at `scale`.
fn variants(prefix: &str, template: &str, list: &[Variant], scale: Scale) -> Vec<Source> {
    list.iter()
        .map(|(name, label, alt, keys)| {
            let mut r = render(&format!("{prefix}-{name}"), template, keys, label, alt);
            r.scale = scale;
            Source::Render(r)
        })
        .collect()
}

/// Every figure, in the lecture's order.
pub fn all(photos: &Photos) -> Vec<Figure> {
    vec![
        shading(),
        closeup(),
        mach_bands(),
        interpolation(),
        checker(),
        two_part(),
        magnification(),
        minification(),
        mip_chain(),
        filtering(),
        bump(),
        environment_photos(photos),
        environment_scene(),
        environment_cylinder(),
    ]
}

fn shading() -> Figure {
    let sources = variants(
        "shading",
        SHADING,
        &[
            (
                "constant",
                "Constant shading",
                "A coarse orange teapot in constant shading: flat facets",
                &[("SHADING", "constant")],
            ),
            (
                "gouraud",
                "Gouraud shading",
                "The teapot in Gouraud shading: smooth, a blurred highlight",
                &[("SHADING", "gouraud")],
            ),
            (
                "phong",
                "Phong shading",
                "The teapot in Phong shading: smooth, a sharp round highlight",
                &[("SHADING", "phong")],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "shading",
        title: "Constant, Gouraud and Phong shading",
        lecture:
            "Constant shading: pick a point on the polygon, apply the lighting model with the \
                  polygon's normal, fill the projected polygon with that colour. “This example \
                  doesn't look too good. The difference with this object is that the mesh is an \
                  approximation of a curved surface.” Gouraud shading: calculate a colour at each \
                  vertex, with the average of the normals of the polygons that meet there, and \
                  interpolate.",
        caption: "One coarse teapot (its 32 Bézier patches cut into 5 × 5 quads each) lit by a \
                  near point light up and to the left, in the three ways of spreading the Phong \
                  lighting model over polygons. <strong>Constant</strong> lights each polygon \
                  once, at its centre with its own normal: every facet is flat, and the joins \
                  between them show. <strong>Gouraud</strong> lights each vertex and interpolates \
                  the colours: the facets are gone from the body, but the highlight is spread \
                  over whole polygons and takes their shape. <strong>Phong</strong> interpolates \
                  the normals and lights every pixel: the highlight is round and small. Look at \
                  the highlight on the body and at the outline, which stays a polygon in all \
                  three.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

fn closeup() -> Figure {
    let alt = "A close-up of the teapot's body in";
    let sources = variants(
        "closeup",
        CLOSEUP,
        &[
            (
                "constant",
                "Constant, enlarged 4×",
                &format!("{alt} constant shading, enlarged so that each pixel shows"),
                &[("SHADING", "constant")],
            ),
            (
                "gouraud",
                "Gouraud, enlarged 4×",
                &format!("{alt} Gouraud shading, enlarged so that each pixel shows"),
                &[("SHADING", "gouraud")],
            ),
        ],
        Scale::Pixels(4),
    );
    Figure {
        id: "closeup",
        title: "A close-up of the facets",
        lecture:
            "“Picture below is a close-up of part of the previous image. It shows clearly the \
                  Gouraud shading on a pixel by pixel basis.”",
        caption: "A small part of the body above, near the highlight, seen through a narrow lens \
                  at one sample per pixel and shown four times enlarged, every pixel a square. \
                  <strong>Constant</strong>: each facet is one colour, and its edges are the \
                  rasteriser's staircases. <strong>Gouraud</strong>: the colour changes pixel by \
                  pixel across every polygon; where two polygons meet the colour is continuous \
                  but its gradient turns.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

fn mach_bands() -> Figure {
    let alt = "A grey 16-sided cylinder lit from the side, in";
    let sources = variants(
        "mach-bands",
        MACH_BANDS,
        &[
            (
                "constant",
                "Constant shading",
                &format!("{alt} constant shading: flat bands"),
                &[("SHADING", "constant")],
            ),
            (
                "gouraud",
                "Gouraud shading",
                &format!("{alt} Gouraud shading"),
                &[("SHADING", "gouraud")],
            ),
            (
                "phong",
                "Phong shading",
                &format!("{alt} Phong shading"),
                &[("SHADING", "phong")],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "mach-bands",
        title: "Mach bands",
        lecture:
            "“Problems are made worse by the Mach band effect. This is when our visual system \
                  accentuates the boundaries between areas of slightly different colour. The Mach \
                  band effect results in polygon boundaries looking like raised edges.”",
        caption: "A matte 16-sided cylinder (no highlight) lit from the front left. \
                  <strong>Constant</strong>: a staircase of flat bands, and each step looks like \
                  a ridge — lighter just before it, darker just after — though every band is one \
                  flat grey: that is the Mach band effect. <strong>Gouraud</strong>: the \
                  brightness is continuous, but its slope changes at every edge, and faint bands \
                  still show there. <strong>Phong</strong>: the interpolated normal turns \
                  smoothly, and the cylinder looks round but for its outline.",
        sources,
        grid: None,
        // TODO(issue 14 §4, `gloss profile`): plot the intensity along row 96
        // of the three pictures, overlaid, and show it here (the note's
        // command draws it from the scene written beside the pictures).
        notes: vec![
            "<strong>Slot:</strong> the intensity along row 96 of these three pictures, in one \
             plot — <code>gloss profile mach-bands-phong.toml --row 96 --vary \
             shading=constant,gouraud,phong -o mach-bands-profile.png</code> (issue 14 §4) — is to \
             be added here; the gallery does not draw it yet."
                .to_string(),
        ],
    }
}

fn interpolation() -> Figure {
    let mut edge = render(
        "interpolation-edge",
        EDGE,
        &[],
        "The edge example",
        "A triangle, Gouraud-shaded from grey 50 at its top-left corner to 211 below it, enlarged so that each pixel shows",
    );
    edge.inputs = vec!["lecture-edge.obj".to_string()];
    edge.probes = vec![(10, 15)];
    edge.scale = Scale::Pixels(8);
    let mut row = render(
        "interpolation-row",
        ROW,
        &[],
        "The row example",
        "A triangle, Gouraud-shaded from grey 123 at its left corner to 200 at its right, enlarged so that each pixel shows",
    );
    row.inputs = vec!["lecture-row.obj".to_string()];
    row.probes = vec![(15, 5)];
    row.scale = Scale::Pixels(8);
    Figure {
        id: "interpolation",
        title: "Gouraud interpolation, with the lecture's numbers",
        lecture: "I1 = 50, I2 = 211, y1 = 20, y2 = 9, yp = 15: Ip = (15 − 9)/(20 − 9) · 50 + \
                  (20 − 15)/(20 − 9) · 211 = 27.27 + 95.90 = 123.17 ≈ 123. Along a row: \
                  Ileft = 123 at xleft = 10, Iright = 200 at xright = 18: at xp = 15, Ip = 3/8 · \
                  123 + 5/8 · 200 = 46.125 + 125 = 171.",
        caption: "The lecture's two worked examples drawn by the renderer: each a triangle whose \
                  vertex colours are the lecture's intensities (the scene's vertex normals make \
                  N·L = I/255 for a light straight at it), Gouraud-shaded with the lecture's \
                  screen-space interpolation and written as linear bytes, so that a pixel's value \
                  is the lecture's I. One world unit is one pixel and the vertices sit on the \
                  lecture's points; the page quotes the pixels it reads from the pictures: 123 at \
                  (10, 15) — exactly 1355/11 = 123.18, which the lecture prints as 123.17 — and \
                  171 at (15, 5), from 171.125.",
        sources: vec![
            Source::File {
                name: "lecture-edge.obj",
                text: EDGE_OBJ,
            },
            Source::Render(edge),
            Source::File {
                name: "lecture-row.obj",
                text: ROW_OBJ,
            },
            Source::Render(row),
        ],
        grid: None,
        // TODO(issue 14 §1, `gloss trace`): show the trace of pixel (10, 15)
        // of interpolation-edge.toml and (15, 5) of interpolation-row.toml.
        notes: vec![
            "<strong>Slot:</strong> the trace of these pixels — <code>gloss trace \
             interpolation-edge.toml --pixel 10,15</code> (issue 14 §1): the vertex colours, \
             I<sub>a</sub>, I<sub>b</sub> and I<sub>p</sub> with their interpolation parameters, \
             as the lecture writes them — is to be added here; the gallery does not show it yet."
                .to_string(),
        ],
    }
}

fn checker() -> Figure {
    let sources = variants(
        "checker",
        CHECKER,
        &[
            (
                "plane",
                "Plane",
                "A red and white checker mapped on a plane",
                &[("SHAPE", "plane"), ("SHAPE_WORDS", "a plane")],
            ),
            (
                "cube",
                "Cube",
                "A red and white checker mapped on a cube",
                &[("SHAPE", "cube"), ("SHAPE_WORDS", "a cube")],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "checker",
        title: "A checker on a plane and on a cube",
        lecture: "“We replace the constant diffuse colour value across the surface with a \
                  different diffuse colour value for each point. These are picked directly from \
                  the bitmap.” Texture space T(u, v) is mapped onto a point of the object O(xw, \
                  yw, zw), which becomes the basis of a pixel's colour S(xs, ys).",
        caption: "A generated 8 × 8 checker as the diffuse colour, through the shapes' own \
                  texture coordinates: the plane carries the square [0, 1]² once, and so does \
                  each face of the cube. Look at the squares: straight and evenly spaced on \
                  every face, smaller with distance — the interpolation of (u, v) is \
                  perspective-correct.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

const SURFACES: [&str; 4] = ["plane", "cylinder", "sphere", "box"];
const VIAS: [&str; 4] = ["normal", "centroid", "surface_normal", "reflection"];

fn two_part() -> Figure {
    let mut sources = Vec::new();
    for surface in SURFACES {
        for via in VIAS {
            sources.push(Source::Render(render(
                &format!("two-part-{surface}-{via}"),
                TWO_PART,
                &[("SURFACE", surface), ("VIA", via)],
                &format!("{surface} × {via}"),
                &format!("The teapot with a UV grid through a {surface} by the O-mapping {via}, magenta where it misses"),
            )));
        }
    }
    Figure {
        id: "two-part",
        title: "Two-part mapping: four S-surfaces × four O-mappings",
        lecture: "Two-part mapping projects the texture onto an easy intermediate surface (the S \
                  mapping: cylinder, plane, sphere or box), then from it onto the object (the O \
                  mapping): 1. along the object's surface normal; 2. along the line from the \
                  object's centroid; 3. along the intermediate surface's own normal; 4. along the \
                  reflection of the viewing direction. “Suppose we are using the cylinder that is \
                  open at the top. Then all of the O mappings might fail to find texture \
                  coordinates for points along the top of the teapot.”",
        caption: "The teapot with a UV grid (hue along u, brightness along v) through each \
                  intermediate surface (rows; its frame fitted to the teapot's bounding box) by \
                  each O-mapping (columns, numbered as in the lecture). \
                  <strong>Magenta marks a miss</strong>: the O-mapping found no point on the \
                  surface. <strong>Plane</strong> (the front of the bounding box): only \
                  O-mapping 3 projects the grid straight, like a slide projector; the rays of 1 \
                  and 2 reach the plane only from the points that face it, and smear the grid \
                  into streaks where they run nearly along it (the lid, the spout); the \
                  reflected rays of 4 miss it over most of the body. <strong>Cylinder</strong>, \
                  open at both ends: the rays of 1, 2 and 4 leave through the ends at the lid and \
                  the bottom — the lecture's warning — while 3 goes straight out from the axis \
                  and never misses. <strong>Sphere</strong>: closed, no misses. \
                  <strong>Box</strong>: closed too, but the grid jumps where its faces meet. \
                  Column 4 depends on where the eye is: it is environment mapping.",
        sources,
        grid: Some(Grid {
            corner: "S-surface \\ O-mapping",
            columns: vec![
                "1 · normal",
                "2 · centroid",
                "3 · surface_normal",
                "4 · reflection",
            ],
            rows: SURFACES.to_vec(),
        }),
        notes: Vec::new(),
    }
}

fn magnification() -> Figure {
    let alt = "A 16 by 16 texel colour grid seen close, magnified";
    let sources = variants(
        "magnification",
        MAGNIFICATION,
        &[
            (
                "nearest",
                "Nearest",
                &format!("{alt} to the nearest texel: square blocks"),
                &[
                    ("FILTER", "nearest"),
                    ("MAG", "nearest"),
                    ("FILTER_WORDS", "to the nearest texel"),
                ],
            ),
            (
                "linear",
                "Bilinear",
                &format!("{alt} bilinearly: smooth blends"),
                &[
                    ("FILTER", "linear"),
                    ("MAG", "linear"),
                    ("FILTER_WORDS", "bilinearly"),
                ],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "magnification",
        title: "Magnification: nearest and bilinear",
        lecture: "“Texture magnification happens in the opposite case. Suppose we are zoomed in \
                  close to an object and hence one texel value has to be applied to more than \
                  one pixel. This gives the close-up blocky effect.”",
        caption: "A 16 × 16-texel texture across a square that fills the picture, so that one \
                  texel covers about 14 × 14 pixels. <strong>Nearest</strong>: every pixel takes \
                  the texel its centre falls in — the blocks are the texels (“big square = \
                  texel, small square = pixel”). <strong>Bilinear</strong>: every pixel blends \
                  the four texels around it by its distance to their centres — no blocks, but \
                  no detail finer than a texel either: the lines blur.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

fn minification() -> Figure {
    let (without, with) = (
        "without mip-maps (bilinear from the full-size texture)",
        "with mip-maps (trilinear: the two nearest levels, blended)",
    );
    let alt = "A checker floor receding to the horizon,";
    let sources = variants(
        "minification",
        MINIFICATION,
        &[
            (
                "linear",
                "Without mip-maps",
                &format!("{alt} {without}: moiré in the distance"),
                &[("FILTER", "linear"), ("FILTER_WORDS", without)],
            ),
            (
                "trilinear",
                "With mip-maps (trilinear)",
                &format!("{alt} {with}: grey in the distance"),
                &[("FILTER", "trilinear"), ("FILTER_WORDS", with)],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "minification",
        title: "Minification: without and with mip-maps",
        lecture: "“Only one colour can be used for the pixel, so the area of texels has to be \
                  averaged or filtered in some way to get the most representative colour for the \
                  pixel. This is known as texture minification.” Mip-mapping “involves \
                  pre-filtering the texture and storing successively smaller and smaller versions \
                  of it, all the way down to one pixel in size.”",
        caption: "A checker floor receding to the horizon: far away one pixel covers many \
                  texels. <strong>Without mip-maps</strong> each pixel still reads only the four \
                  texels nearest its centre, so the far squares break into moiré and noise — the \
                  texture is sampled too sparsely (and the pattern would crawl as the camera \
                  moved). <strong>With mip-maps</strong> each pixel reads the pre-filtered level \
                  whose texels match its footprint, and the distance fades to the checker's mean \
                  grey, as it should.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

fn mip_chain() -> Figure {
    Figure {
        id: "mip-chain",
        title: "The mip chain, down to 1 × 1",
        lecture: "“If the texture has a basic size of 256 by 256 pixels then the associated \
                  mipmap set may contain a series of 8 images, each one-fourth the size of the \
                  previous one: 128×128, 64×64, 32×32, 16×16, 8×8, 4×4, 2×2, 1×1 (a single \
                  pixel).”",
        caption: "The floor's texture above — the 256 × 256 checker — with every level of its mip \
                  chain at its own size (the smallest enlarged, every texel a square, so that \
                  they can be seen), each the average of 2 × 2 texels of the one before, \
                  computed in linear light. Look at level 5 (8 × 8), where each texel is one \
                  square, and at level 6 (4 × 4), where the squares are averaged away: from there \
                  down the level is the checker's mean, the grey the far floor fades to.",
        sources: vec![Source::Mipmaps(Mipmaps {
            dir: "mip-chain",
            procedural: "checker",
            size: 256,
            all_levels: true,
            label: "",
            alt: "The 256 by 256 checker",
            scale: Scale::AtLeast(32),
        })],
        grid: None,
        notes: Vec::new(),
    }
}

fn filtering() -> Figure {
    let alt = "A checker floor seen at a grazing angle, filtered";
    let (aniso, ewa) = (
        "anisotropically (up to 16 probes)",
        "by an elliptical weighted average (EWA)",
    );
    let sources = variants(
        "filtering",
        FILTERING,
        &[
            (
                "trilinear",
                "Trilinear",
                &format!("{alt} trilinearly"),
                &[("FILTER", "trilinear"), ("FILTER_WORDS", "trilinearly")],
            ),
            (
                "anisotropic",
                "Anisotropic",
                &format!("{alt} {aniso}"),
                &[("FILTER", "anisotropic"), ("FILTER_WORDS", aniso)],
            ),
            (
                "ewa",
                "EWA",
                &format!("{alt} {ewa}"),
                &[("FILTER", "ewa"), ("FILTER_WORDS", ewa)],
            ),
        ],
        Scale::Natural,
    );
    Figure {
        id: "filtering",
        title: "Trilinear, anisotropic and EWA filtering",
        lecture: "“Since the textured surface can be at any distance or orientation with respect \
                  to the viewer, one pixel does not directly correspond to one texel.”",
        caption: "The same floor from low down, where a pixel's footprint on the texture is a \
                  long thin ellipse. <strong>Trilinear</strong> picks the mip level for the \
                  footprint's long side, so the floor goes grey early. \
                  <strong>Anisotropic</strong> filtering takes several probes along the long axis \
                  from a level that suits the short one. <strong>EWA</strong> weighs the texels \
                  under the ellipse with a Gaussian — the reference the other two approximate. \
                  Look at the middle distance: squares that trilinear smears away stay visible in \
                  the other two.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

fn bump() -> Figure {
    let table = "[objects.bump]                     # the height map: the lecture's noise\n\
                 procedural = \"lecture_bump\"\n\
                 size = 300\n\
                 strength = 0.02                    # Blinn's displacement, in world units\n";
    let spheres = [
        ("smooth", ", smooth.", "", "Smooth", "A smooth orange sphere"),
        (
            "bumped",
            ", bump-mapped with the lecture's\n# height map: a white bitmap with noise added (lecture_bump, 300 x 300).",
            table,
            "Bump-mapped",
            "The orange sphere bump-mapped with the noise height map: its surface looks rough",
        ),
    ];
    let mut sources = vec![Source::Mipmaps(Mipmaps {
        dir: "bump-map",
        procedural: "lecture_bump",
        size: 300,
        all_levels: false,
        label: "The height map",
        alt: "The lecture's bump map: white with grey noise",
        scale: Scale::Width(192),
    })];
    for (name, words, bump, label, alt) in spheres {
        sources.push(Source::Render(render(
            &format!("bump-{name}"),
            BUMP,
            &[("NAME", name), ("BUMP_WORDS", words), ("BUMP", bump)],
            label,
            alt,
        )));
    }
    Figure {
        id: "bump",
        title: "Bump mapping: a sphere and its height map",
        lecture: "“The following 300x300 bitmap was created in Photoshop by creating a white \
                  bitmap and then using the Add Noise filter on it.” “The surface normal at each \
                  point is angularly perturbed according to information in a two-dimensional \
                  texture map, and this 'tricks' the illumination model into producing what looks \
                  like geometric variations.”",
        caption: "Left, the height map: the lecture's 300 × 300 white bitmap with noise added \
                  (the procedural texture <code>lecture_bump</code>, written by <code>gloss \
                  mipmaps</code>). Middle, the smooth orange sphere; right, the same sphere with \
                  its normal tilted per pixel by the map's slopes (Blinn's bump mapping). The \
                  geometry is the same: look at the outline, still smooth, while the highlight \
                  and the shading break up into bumps.",
        sources,
        grid: None,
        notes: Vec::new(),
    }
}

/// The environment-mapped teapot of `environment.toml`.
fn environment(name: &str, env: &str, background: &str, words: &str, alt: &str) -> Render {
    let surroundings = match name {
        "scene" => SURROUNDINGS,
        _ => "",
    };
    render(
        &format!("environment-{name}"),
        ENVIRONMENT,
        &[
            ("NAME", name),
            ("ENVIRONMENT", env),
            ("BACKGROUND", background),
            ("ENV_WORDS", words),
            ("SURROUNDINGS", surroundings),
        ],
        "The mirror teapot",
        alt,
    )
}

fn environment_photos(photos: &Photos) -> Figure {
    let mut notes = Vec::new();
    let mut sources = Vec::new();
    match photos {
        Photos::Found { .. } => {
            sources.push(Source::Photos);
            let teapot = environment(
                "photos",
                "{ cube = \"photos/\" }",
                "environment = { cube = \"photos/\" }   # also drawn behind the teapot\n",
                "a cube map of six photographs (photos/px.png ... photos/nz.png,\n# beside this file).",
                "A mirror teapot reflecting the photographed landscape around it",
            );
            sources.push(Source::Render(teapot));
            notes.push(
                "Photographs: the “Magnum” cube map by Emil Persson (Humus), licensed CC BY 3.0."
                    .to_string(),
            );
        }
        Photos::Missing(why) => notes.push(format!(
            "<strong>Left out:</strong> the teapot and its six photographs are not on this page: \
             {}.",
            super::page::escape(why)
        )),
    }
    Figure {
        id: "environment-photos",
        title: "Environment mapping from six photographs",
        lecture: "“The maps for the inside of the box might be constructed either by taking six \
                  photographs of a room interior, or rendering 6 views of the computer graphics \
                  scene from different viewpoints.” “Environment mapping is really a cheap and \
                  cheerful means of carrying out ray tracing.”",
        caption: "The six faces of a cube map (“initial environment maps”), photographs taken \
                  from one point in six directions, and a mirror teapot that looks its specular \
                  colour up in them along the reflected view ray (O-mapping 4 through a box), \
                  the same map drawn behind it. Look at the spout and the lid: they show the sky \
                  and the ground from where the eye is — move the eye and the reflection \
                  moves.",
        sources,
        grid: None,
        notes,
    }
}

fn environment_scene() -> Figure {
    Figure {
        id: "environment-scene",
        title: "Environment mapping from six rendered views",
        lecture: "“… or rendering 6 views of the computer graphics scene from different \
                  viewpoints.”",
        caption: "The mirror teapot among a checker floor, a brick wall, a red ball and a blue \
                  box: before the frame, the renderer draws six 90° views of the scene from the \
                  teapot's centre, without the teapot, and uses them as the cube map. Look at the \
                  ball and the box in the teapot's body, and at how the floor's checker bends \
                  around it; the teapot cannot see itself, so the spout does not show in the \
                  body.",
        sources: vec![Source::Render(environment(
            "scene",
            "\"scene\", face_size = 128",
            "background = [0.4, 0.55, 0.8]     # a blue sky, in the six views too\n",
            "a cube map rendered from the scene itself: six 90-degree views\n# from the teapot's centre, without the teapot.",
            "A mirror teapot reflecting a checker floor, a brick wall, a red ball and a blue box",
        ))],
        grid: None,
        notes: Vec::new(),
    }
}

fn environment_cylinder() -> Figure {
    let map = format!(
        "cylinder-map/{}",
        crate::mipmaps_cmd::level_file_name(0, 512, 512)
    );
    let env = format!("{{ cylinder = \"{map}\" }}");
    let background = format!("environment = {env}   # also drawn behind the teapot\n");
    let words = format!(
        "a cylinder panorama ({map},\n# a UV grid): directions more than 45 degrees above or below the horizon\n\
         # miss the cylinder and take the teapot's miss_color, magenta."
    );
    let mut teapot = environment(
        "cylinder",
        &env,
        &background,
        &words,
        "A mirror teapot reflecting a colour grid on a cylinder around it, magenta where it looks up or down",
    );
    teapot.inputs = vec![map];
    Figure {
        id: "environment-cylinder",
        title: "Environment mapping from a cylinder",
        lecture: "“It uses the form of two-part mapping whereby the O mapping uses the reflection \
                  of the view vector.” “Bitmap of the environment pasted to the inside of the \
                  cylinder.”",
        caption: "Left, the bitmap (a generated UV grid, written by <code>gloss mipmaps</code>) \
                  pasted to the inside of a cylinder around the scene; right, the mirror teapot \
                  reflecting it, with the cylinder behind it. Look at the lid and the bottom: the \
                  reflected rays there point up or down, out of the cylinder's open ends, and \
                  find nothing — magenta, the miss colour.",
        sources: vec![
            Source::Mipmaps(Mipmaps {
                dir: "cylinder-map",
                procedural: "uv_grid",
                size: 512,
                all_levels: false,
                label: "The cylinder's bitmap",
                alt: "The cylinder's bitmap: a grid of coloured cells",
                scale: Scale::Width(192),
            }),
            Source::Render(teapot),
        ],
        grid: None,
        notes: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every scene the gallery writes is complete (no `@KEY@` left) and
    /// parses as a scene file.
    #[test]
    fn every_scene_is_filled_and_parses() {
        let photos = Photos::Found {
            dir: "photos".into(),
            flip: false,
        };
        let mut scenes = 0;
        for figure in all(&photos) {
            for source in &figure.sources {
                let Source::Render(r) = source else { continue };
                assert!(
                    !r.text.contains('@'),
                    "{}: a placeholder is left:\n{}",
                    r.stem,
                    r.text
                );
                let path = std::path::Path::new("gallery").join(format!("{}.toml", r.stem));
                if let Err(e) =
                    gloss::scene_file::parse(&r.text, gloss::scene_file::Format::Toml, &path)
                {
                    panic!("{}: {e}\n{}", r.stem, r.text);
                }
                scenes += 1;
            }
        }
        assert!(scenes >= 30, "only {scenes} scenes");
    }
}
