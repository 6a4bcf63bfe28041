//! The bridge description file (`*.frame`): a 3D frame structure described by data.
//!
//! Nothing specific to any bridge lives in code: nodes, members, sections, element groups (each with
//! its own density, the calibration parameters), supports, springs, point masses, rails, sensors and
//! fatigue check members are all lines of this file. Error messages name the file, the line and the
//! field; structural errors (a dangling node, a member of zero length) name the node or member.
//!
//! ## Format (text, `#` starts a comment, fields separated by commas)
//! ```text
//! vbi-frame,1
//! name,<text>
//! element,euler-bernoulli            # or timoshenko (shear deformation, needs shear areas)
//! mass_matrix,consistent             # or lumped (HRZ diagonal scaling)
//! material,<name>,E=<Pa>,nu=<->,rho=<kg/m3>
//! section,<name>,box,b=,h=,tf=,tw=[,bending=<k>]   # closed box of plates (b wide along local y, h deep
//!                                    # along local z); bending: I_y, I_z × k (gussets, knee braces)
//! section,<name>,ishape,b=,h=,tf=,tw=[,bending=<k>]  # double T, flanges normal to local z
//! section,<name>,generic,A=,Iy=,Iz=,J=[,Iw=][,Asy=,Asz=][,ymax=,zmax=][,wall=closed|open]
//! group,<name>,material=<m>[,density=<kg/m3>][,added_mass=<kg/m>][,stiffness=<factor>]
//!       [,fixity=<r>|fixity_in=<r>,fixity_out=<r>][,plane=xz|xy|yz]   # joint fixity of the members' ends
//! node,<name>,x,y,z                  # m; x along the track, y lateral, z up
//! member,<name>,<node i>,<node j>,section=<s>,group=<g>[,ref=x|y|z|a:b:c][,divide=<n>]
//! support,<node>,hinge|roller-x|roller-y|fixed|dofs=ux;uy;uz;rx;ry;rz
//! spring,<node>,dof=<ux..rz>,k=<N/m or N m/rad>
//! mass,<node>,m=<kg>[,Ixx=,Iyy=,Izz=]
//! rail,<name>,y=<m>,z=<m>            # the nodes on this line (after division) carry a rail
//! sensor,<name>,<node>,<+x|-x|+y|-y|+z|-z>
//! check,<name>,member=<m>[,points=<n>]   # a member whose stresses are recovered (fatigue)
//! vary,thickness|width|bending,section=<s>,sigma=<ln>,range=<factor>  # what a reconstruction may vary,
//! vary,stiffness,group=<g>[+<g>],sigma=<ln>,range=<factor>[,min=<factor>]   # with its prior
//! vary,added_mass|density,group=<g>[+<g>],[mean=,]sigma=,[min=,]max=
//! vary,spring,node=<n>[+<n>],dof=<ux..rz>,mean=,sigma=,min=,max=   # log10 of a bearing's stiffness
//! vary,fixity|fixity_in|fixity_out,group=<g>[+<g>],[mean=,]sigma=,min=,max=   # joint fixity factor
//!   (any vary line: [,effect=<name>] — the parameters of an effect are added together, by BIC)
//! bound,<name>,group=<g>[+<g>],fixity_in=<r>|fixity_out=<r>|fixity=<r>   # an assessment bound
//! ```
//! * Section local axes: local x runs from node i to node j; local z is the component of the
//!   reference vector `ref` normal to the member (default: global z, or global x for a member parallel
//!   to z); local y = z × x. `Iy` resists bending in the local x–z plane, `Iz` in the x–y plane.
//! * `box`: A = bh − (b−2t_w)(h−2t_f); I_y = [bh³ − (b−2t_w)(h−2t_f)³]/12 (and alike for I_z);
//!   J by Bredt, 4A_m²/∮ds/t with the mid-line rectangle (b−t_w)×(h−t_f); shear areas 2h t_w (z) and
//!   2b t_f (y); fibre points at the four corners.
//! * `ishape`: A = 2bt_f + (h−2t_f)t_w; I_y = [bh³ − (b−t_w)(h−2t_f)³]/12; I_z = [2t_f b³ + (h−2t_f)t_w³]/12;
//!   J = [2bt_f³ + (h−2t_f)t_w³]/3 (open thin-walled), warping constant I_w = t_f b³ (h−t_f)²/24;
//!   shear areas h t_w (z) and 5/6·2bt_f (y);
//!   fibre points at the four flange tips.
//! * `generic`: properties as given; fibre points (±ymax, ±zmax) when given, else none; `wall`
//!   (default closed) says how J scales when the section is scaled ([`Section::scaled`]).
//! * A group's `density` overrides its material's ρ for the members of the group (the calibration
//!   varies it); `added_mass` is non-structural mass per metre spread over the group's members
//!   (translational only); `stiffness` multiplies the material's E and G for the group's members.
//! * A group's joint fixity: every member of the group is connected at both ends through
//!   rotational springs of fixity factor r (0 pinned, 1 rigid, the default; see
//!   [`crate::element`]) — `fixity_in` for bending in the group's plane (`plane`, default `xz`, the
//!   main trusses of a bridge along x), `fixity_out` out of it, `fixity` both. In-plane bending of
//!   a member is the one about its local axis (y or z) nearer to the plane's normal. Torsion and
//!   the axial force stay rigid.
//! * `vary`: a property a reconstruction from evidence may change (`vbi_update::reconstruct`),
//!   with its prior: for the factors a normal prior on ln(factor) with standard deviation `sigma`,
//!   centred on the file's value, bounded to `[min, range]` (min default 1/range); for masses (kg/m) and densities
//!   (kg/m³) a normal prior of mean `mean` (default the file's value) bounded to `[min, max]`; for
//!   a bearing spring on log10 of its stiffness (N/m, N m/rad), the spring replacing the support's
//!   fixity of that DOF at each node.
//! * `divide=n` splits a member into n elements with n−1 new nodes named `<member>@1..`.
use crate::error::{file_err, FrameError, Result};
use std::collections::HashMap;
use vbi_io::fields::Fields;

/// Beam theory of the elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Theory {
    /// Euler–Bernoulli (no shear deformation).
    EulerBernoulli,
    /// Timoshenko (shear deformation through the shear areas).
    Timoshenko,
}

/// Mass matrix kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassKind {
    /// Consistent (cubic Hermite bending, linear axial and torsion).
    Consistent,
    /// Lumped: HRZ diagonal scaling of the consistent matrix.
    Lumped,
}

/// An isotropic elastic material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name.
    pub name: String,
    /// Young's modulus (Pa).
    pub e: f64,
    /// Shear modulus (Pa), E/2(1+ν).
    pub g: f64,
    /// Density (kg/m³).
    pub rho: f64,
}

/// A cross-section.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Name.
    pub name: String,
    /// Area (m²).
    pub a: f64,
    /// Second moment about local y (m⁴): bending in the local x–z plane.
    pub iy: f64,
    /// Second moment about local z (m⁴): bending in the local x–y plane.
    pub iz: f64,
    /// Torsion constant (m⁴): St-Venant's.
    pub j: f64,
    /// Warping constant (m⁶): an open section's resistance to torsion through the bending of its
    /// flanges (0 for closed sections, where it is negligible). See [`crate::assemble`]: it enters
    /// each member as the equivalent `J + π²E·Iw/(G·L²)` over the member's length L.
    pub iw: f64,
    /// Shear area for shear along local y (m²), if known.
    pub asy: Option<f64>,
    /// Shear area for shear along local z (m²), if known.
    pub asz: Option<f64>,
    /// Fibre points (local y, local z) where normal stresses are recovered.
    pub fibres: Vec<(f64, f64)>,
    /// How the section was given, which is how it scales ([`Section::scaled`]).
    pub shape: Shape,
    /// The plates of a box or double-T section given as generic because its second moments were
    /// raised beyond its plates' ([`Section::with_bending`]: gussets, knee braces): the plates are
    /// unchanged, and the plate-slenderness check reads them ([`Section::plate_shape`]). None
    /// otherwise (a file's generic section has no plates to check). [`FrameSpec::to_text`] writes
    /// such a section as its plates with `bending=<factor>` when its other properties are its
    /// plates' (a section raised after it was scaled); else as generic, without plates.
    pub plates: Option<Shape>,
}

/// The shape a section was given by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A closed box of four plates: width b (local y), depth h (local z), flange and web thickness.
    Box {
        /// Width (m).
        b: f64,
        /// Depth (m).
        h: f64,
        /// Flange thickness (m).
        tf: f64,
        /// Web thickness (m).
        tw: f64,
    },
    /// A double T: flange width b, depth h, flange and web thickness.
    IShape {
        /// Flange width (m).
        b: f64,
        /// Depth (m).
        h: f64,
        /// Flange thickness (m).
        tf: f64,
        /// Web thickness (m).
        tw: f64,
    },
    /// Properties given directly; `wall` says how its torsion constant scales.
    Generic {
        /// Closed (J ∝ t·w³, a box or a laced section with plates) or open (J ∝ t³·w, battened
        /// angles, a double T).
        wall: Wall,
    },
}

/// Whether a thin-walled section is closed or open (for its torsion constant).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wall {
    /// Closed cells (Bredt).
    Closed,
    /// Open thin walls (St-Venant, Σ b t³/3).
    Open,
}

impl Section {
    /// The section with its second moments I_y, I_z multiplied by `factor` (area, torsion and mass
    /// unchanged): given as generic from then on, its wall kept.
    pub fn with_bending(&self, factor: f64) -> Section {
        let wall = match self.shape {
            Shape::Box { .. } => Wall::Closed,
            Shape::IShape { .. } => Wall::Open,
            Shape::Generic { wall } => wall,
        };
        let plates = match self.shape {
            Shape::Generic { .. } => self.plates,
            plated => Some(plated),
        };
        Section { iy: self.iy * factor, iz: self.iz * factor, shape: Shape::Generic { wall }, plates, ..self.clone() }
    }

    /// The shape whose plates the plate-slenderness check reads: the section's own, or for a
    /// plated section given as generic by [`Section::with_bending`], its plates.
    pub fn plate_shape(&self) -> &Shape {
        self.plates.as_ref().unwrap_or(&self.shape)
    }

    /// The section with every plate thickness multiplied by `thickness` and every plate width and
    /// the depth by `width` — the two ways a designer makes a riveted section heavier.
    ///
    /// Box and double-T sections are recomputed exactly from their scaled plates. A generic
    /// section scales by the thin-walled laws: A, shear areas ∝ t·w; I ∝ t·w³; J ∝ t·w³ (closed)
    /// or t³·w (open); fibre distances ∝ w. Both factors must be positive and finite (the
    /// caller's parameters are bounded).
    pub fn scaled(&self, thickness: f64, width: f64) -> Section {
        let (t, w) = (thickness, width);
        match self.shape {
            Shape::Box { b, h, tf, tw } => plate_section(&self.name, true, w * b, w * h, t * tf, t * tw),
            Shape::IShape { b, h, tf, tw } => plate_section(&self.name, false, w * b, w * h, t * tf, t * tw),
            Shape::Generic { wall } => Section {
                name: self.name.clone(),
                a: self.a * t * w,
                iy: self.iy * t * w.powi(3),
                iz: self.iz * t * w.powi(3),
                j: self.j * if wall == Wall::Closed { t * w.powi(3) } else { t.powi(3) * w },
                iw: self.iw * t * w.powi(5),
                asy: self.asy.map(|v| v * t * w),
                asz: self.asz.map(|v| v * t * w),
                fibres: self.fibres.iter().map(|&(y, z)| (y * w, z * w)).collect(),
                shape: self.shape,
                plates: self.plates.map(|p| match p {
                    Shape::Box { b, h, tf, tw } => Shape::Box { b: w * b, h: w * h, tf: t * tf, tw: t * tw },
                    Shape::IShape { b, h, tf, tw } => Shape::IShape { b: w * b, h: w * h, tf: t * tf, tw: t * tw },
                    generic => generic,
                }),
            },
        }
    }
}

/// A plated section's kind, plates and the factor by which its second moments were raised
/// ([`Section::with_bending`]), where the section is exactly its plates' with both second moments
/// raised by it — what a file line `box|ishape,…,bending=<k>` reads back; None otherwise (it is
/// written as generic, and a model read from that file has no plates for the plate check).
fn raised_plates(x: &Section) -> Option<(&'static str, [f64; 4], f64)> {
    let (kind, (b, h, tf, tw)) = match x.plates? {
        Shape::Box { b, h, tf, tw } => ("box", (b, h, tf, tw)),
        Shape::IShape { b, h, tf, tw } => ("ishape", (b, h, tf, tw)),
        Shape::Generic { .. } => return None,
    };
    let p = plate_section(&x.name, kind == "box", b, h, tf, tw);
    let (ky, kz) = (x.iy / p.iy, x.iz / p.iz);
    let same = p.a == x.a && p.j == x.j && p.iw == x.iw && p.asy == x.asy && p.asz == x.asz && p.fibres == x.fibres;
    (same && (ky - kz).abs() <= 1e-12 * ky).then_some((kind, [b, h, tf, tw], ky))
}

/// A box (`hollow`) or double-T section of plates (formulas in the module docs).
fn plate_section(name: &str, hollow: bool, b: f64, h: f64, tf: f64, tw: f64) -> Section {
    let fibres = vec![(b / 2.0, h / 2.0), (-b / 2.0, h / 2.0), (-b / 2.0, -h / 2.0), (b / 2.0, -h / 2.0)];
    if hollow {
        let (bi, hi) = (b - 2.0 * tw, h - 2.0 * tf);
        let am = (b - tw) * (h - tf);
        let circ = 2.0 * (b - tw) / tf + 2.0 * (h - tf) / tw;
        Section {
            name: name.into(),
            a: b * h - bi * hi,
            iy: (b * h.powi(3) - bi * hi.powi(3)) / 12.0,
            iz: (h * b.powi(3) - hi * bi.powi(3)) / 12.0,
            j: 4.0 * am * am / circ,
            iw: 0.0,
            asy: Some(2.0 * b * tf),
            asz: Some(2.0 * h * tw),
            fibres,
            shape: Shape::Box { b, h, tf, tw },
            plates: None,
        }
    } else {
        let hw = h - 2.0 * tf;
        Section {
            name: name.into(),
            a: 2.0 * b * tf + hw * tw,
            iy: (b * h.powi(3) - (b - tw) * hw.powi(3)) / 12.0,
            iz: (2.0 * tf * b.powi(3) + hw * tw.powi(3)) / 12.0,
            j: (2.0 * b * tf.powi(3) + hw * tw.powi(3)) / 3.0,
            // two flanges, each I_f = t_f b³/12, at (h − t_f)/2 from the shear centre
            iw: tf * b.powi(3) * (h - tf).powi(2) / 24.0,
            asy: Some(5.0 / 6.0 * 2.0 * b * tf),
            asz: Some(h * tw),
            fibres,
            shape: Shape::IShape { b, h, tf, tw },
            plates: None,
        }
    }
}

/// An element group: members sharing a material and a (calibratable) density.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Name.
    pub name: String,
    /// Material index.
    pub material: usize,
    /// Density used for the group's members (kg/m³).
    pub density: f64,
    /// Non-structural mass per metre of member (kg/m).
    pub added_mass: f64,
    /// Factor on the material's E and G for the group's members (effective stiffness, e.g. of
    /// riveted connections); 1 by default.
    pub stiffness: f64,
    /// Fixity factors of the members' end joints, [in the plane, out of it] (0 pinned, 1 rigid).
    pub fixity: [f64; 2],
    /// The global axis (0 x, 1 y, 2 z) normal to the group's plane (`plane=xz` → 1).
    pub plane_normal: usize,
}

/// A node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Name.
    pub name: String,
    /// Coordinates (m).
    pub x: [f64; 3],
}

/// A member between two nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Name.
    pub name: String,
    /// End nodes (indices into [`FrameSpec::nodes`]).
    pub nodes: [usize; 2],
    /// Section index.
    pub section: usize,
    /// Group index.
    pub group: usize,
    /// Orientation reference vector (global), if given.
    pub reference: Option<[f64; 3]>,
    /// Number of elements.
    pub divide: usize,
    /// Line in the file.
    pub line: usize,
}

/// A support: which of the node's six DOFs (ux, uy, uz, rx, ry, rz) are fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// Node index.
    pub node: usize,
    /// Fixed DOFs.
    pub fixed: [bool; 6],
}

/// A grounded spring on one DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// Node index.
    pub node: usize,
    /// DOF 0..6 (ux, uy, uz, rx, ry, rz).
    pub dof: usize,
    /// Stiffness.
    pub k: f64,
}

/// A point mass.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMass {
    /// Node index.
    pub node: usize,
    /// Mass (kg).
    pub m: f64,
    /// Rotary inertias about global x, y, z (kg m²).
    pub inertia: [f64; 3],
}

/// A rail line: the nodes at (y, z) carry the rail.
#[derive(Debug, Clone, PartialEq)]
pub struct Rail {
    /// Name.
    pub name: String,
    /// Lateral position (m).
    pub y: f64,
    /// Height (m).
    pub z: f64,
}

/// A sensor: one translational direction at a node.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Name (e.g. `B2a(z)`).
    pub name: String,
    /// Node index.
    pub node: usize,
    /// Global direction 0..3.
    pub dir: usize,
    /// +1 or −1.
    pub sign: f64,
}

/// A fatigue check member.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Name.
    pub name: String,
    /// Member index.
    pub member: usize,
    /// Number of stations along the member (≥ 2, ends included).
    pub points: usize,
}

/// What a `vary` line lets a reconstruction change.
#[derive(Debug, Clone, PartialEq)]
pub enum VaryWhat {
    /// The plate-thickness factor of a section ([`Section::scaled`]).
    Thickness(usize),
    /// The plate-width factor of a section.
    Width(usize),
    /// A factor on a section's second moments (I_y, I_z) alone: the effective bending stiffness
    /// of members that gussets, knee braces or battens stiffen beyond their bare section (the
    /// racking stiffness of cross-frames); mass and area unchanged.
    Bending(usize),
    /// The factor on E and G of groups.
    Stiffness(Vec<usize>),
    /// The non-structural mass per metre of groups (kg/m).
    AddedMass(Vec<usize>),
    /// The density of groups (kg/m³).
    Density(Vec<usize>),
    /// The joint fixity factor (0 pinned … 1 rigid) of groups' member ends: in their plane
    /// (`Some(0)`), out of it (`Some(1)`) or both (`None`).
    Fixity(Vec<usize>, Option<usize>),
    /// log10 of the stiffness (N/m or N m/rad) of a bearing: a grounded spring on one DOF of each
    /// of the nodes, replacing a support's fixity of that DOF.
    Spring {
        /// Nodes.
        nodes: Vec<usize>,
        /// DOF 0..6.
        dof: usize,
    },
}

/// A property a reconstruction may vary, with the prior the file states for it: for the factors
/// (thickness, width, stiffness) the prior is on ln(factor), centred on 1 (the file's value) with
/// standard deviation `sigma` and bounds `[1/range, range]`; for masses and densities on the value,
/// mean `mean` (default: the file's), bounds `[min, max]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// What.
    pub what: VaryWhat,
    /// Prior mean (own scale: 0 for the factors' logarithm).
    pub mean: f64,
    /// Prior standard deviation (own scale).
    pub sigma: f64,
    /// Bounds (own scale).
    pub lo: f64,
    /// Bounds (own scale).
    pub hi: f64,
    /// The effect it belongs to (`effect=<name>`): parameters of an effect are added together,
    /// and only when the evidence supports them (the staged loop); none = the base parameters,
    /// always fitted.
    pub effect: Option<String>,
    /// Line of the file.
    pub line: usize,
}

/// DOF names in node order.
pub const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

/// A 3D frame model (see module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSpec {
    /// The file it came from (for messages).
    pub file: String,
    /// Name.
    pub name: String,
    /// Beam theory.
    pub theory: Theory,
    /// Mass matrix kind.
    pub mass_kind: MassKind,
    /// Materials.
    pub materials: Vec<Material>,
    /// Sections.
    pub sections: Vec<Section>,
    /// Groups.
    pub groups: Vec<Group>,
    /// Nodes.
    pub nodes: Vec<Node>,
    /// Members.
    pub members: Vec<Member>,
    /// Supports.
    pub supports: Vec<Support>,
    /// Springs.
    pub springs: Vec<Spring>,
    /// Point masses.
    pub masses: Vec<PointMass>,
    /// Rails.
    pub rails: Vec<Rail>,
    /// Sensors.
    pub sensors: Vec<Sensor>,
    /// Fatigue check members.
    pub checks: Vec<Check>,
    /// What a reconstruction may vary (`vary` lines).
    pub vary: Vec<Vary>,
    /// The bounds an assessment is run on besides the model as given (`bound` lines).
    pub bounds: Vec<Bound>,
}

/// A bound of the assessment: the model with the joint fixity of some groups set to a limit the
/// evidence cannot exclude (web members pinned in their plane, stringer cleats released), run
/// beside the model as given ([`FrameSpec::bounded`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// Name (one word).
    pub name: String,
    /// Groups.
    pub groups: Vec<usize>,
    /// Fixity in the groups' plane and out of it (none: unchanged).
    pub fixity: [Option<f64>; 2],
    /// Line in the file.
    pub line: usize,
}

fn section_from(name: &str, kind: &str, f: &mut Fields) -> Result<Section> {
    let (file, line) = (f.file(), f.line());
    let s = match kind {
        "box" | "ishape" => {
            let b = f.positive("b")?;
            let h = f.positive("h")?;
            let tf = f.positive("tf")?;
            let tw = f.positive("tw")?;
            let hollow = kind == "box";
            let web_too_thick = if hollow { 2.0 * tw >= b } else { tw >= b };
            if 2.0 * tf >= h || web_too_thick {
                return Err(file_err(file, line, "tf", "plate thicknesses leave no section (t too large for b, h)"));
            }
            let plated = plate_section(name, hollow, b, h, tf, tw);
            match f.opt_positive("bending")? {
                Some(k) if k != 1.0 => plated.with_bending(k),
                _ => plated,
            }
        }
        "generic" => {
            let a = f.positive("A")?;
            let iy = f.positive("Iy")?;
            let iz = f.positive("Iz")?;
            let j = f.positive("J")?;
            let iw = f.num("Iw")?.unwrap_or(0.0);
            if iw < 0.0 {
                return Err(file_err(file, line, "Iw", format!("{iw} must be ≥ 0")));
            }
            let asy = f.opt_positive("Asy")?;
            let asz = f.opt_positive("Asz")?;
            let ym = f.opt_positive("ymax")?;
            let zm = f.opt_positive("zmax")?;
            let fibres = match (ym, zm) {
                (Some(y), Some(z)) => vec![(y, z), (-y, z), (-y, -z), (y, -z)],
                (None, None) => vec![],
                _ => return Err(file_err(file, line, "ymax", "give both ymax and zmax or neither")),
            };
            let wall = match f.get("wall") {
                None | Some("closed") => Wall::Closed,
                Some("open") => Wall::Open,
                Some(other) => return Err(file_err(file, line, "wall", format!("'{other}': closed or open"))),
            };
            Section { name: name.into(), a, iy, iz, j, iw, asy, asz, fibres, shape: Shape::Generic { wall }, plates: None }
        }
        other => return Err(file_err(file, line, "kind", format!("unknown section kind '{other}' (box, ishape, generic)"))),
    };
    Ok(s)
}

fn dof_index(s: &str) -> Option<usize> {
    DOF_NAMES.iter().position(|d| *d == s)
}

impl FrameSpec {
    /// Read a description file from disk.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let file = path.display().to_string();
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES).map_err(|e| file_err(&file, 0, "file", format!("cannot read: {e}")))?;
        Self::parse(&text, &file)
    }

    /// Parse and validate a description (see module docs). `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let mut p = Parser::new(file);
        let mut seen_header = false;
        for (ln, _, items) in vbi_io::fields::rows(text) {
            if !seen_header {
                if items[0] != "vbi-frame" || items.get(1) != Some(&"1") {
                    return Err(file_err(file, ln, "header", "the first line must be 'vbi-frame,1'"));
                }
                seen_header = true;
                continue;
            }
            p.line(ln, &items)?;
        }
        if !seen_header {
            return Err(file_err(file, 0, "header", "empty file (expected 'vbi-frame,1')"));
        }
        let Parser { m, node_line, .. } = p;
        m.validate(&node_line)?;
        m.check_budget()?;
        Ok(m)
    }

    /// The nodes of the mesh: the model's plus `divide − 1` per member.
    pub fn mesh_nodes(&self) -> f64 {
        self.nodes.len() as f64 + self.members.iter().map(|m| m.divide as f64 - 1.0).sum::<f64>()
    }

    /// The mesh within [`MAX_DOFS`] (checked before anything is meshed or allocated; a
    /// sparse frame costs about 1 kB a DOF in assembly, factorisation and Lanczos vectors).
    pub fn check_budget(&self) -> Result<()> {
        vbi_io::Budget::new("DOFs", MAX_DOFS as f64)
            .check(6.0 * self.mesh_nodes(), 1000.0)
            .map(|_| ())
            .map_err(|source| FrameError::Budget { file: self.file.clone(), source })
    }

    fn validate(&self, node_line: &[usize]) -> Result<()> {
        let file = &self.file;
        if self.members.is_empty() {
            return Err(file_err(file, 0, "member", "no members"));
        }
        let mut used = vec![false; self.nodes.len()];
        for mb in &self.members {
            used[mb.nodes[0]] = true;
            used[mb.nodes[1]] = true;
            let (a, b) = (self.nodes[mb.nodes[0]].x, self.nodes[mb.nodes[1]].x);
            let l = dist(a, b);
            if l < 1e-9 {
                return Err(FrameError::Member {
                    file: file.clone(),
                    member: mb.name.clone(),
                    reason: format!(
                        "zero length (nodes '{}' and '{}' coincide; line {})",
                        self.nodes[mb.nodes[0]].name, self.nodes[mb.nodes[1]].name, mb.line
                    ),
                });
            }
            if self.theory == Theory::Timoshenko {
                let s = &self.sections[mb.section];
                if s.asy.is_none() || s.asz.is_none() {
                    return Err(FrameError::Member {
                        file: file.clone(),
                        member: mb.name.clone(),
                        reason: format!("Timoshenko elements need shear areas; section '{}' has no Asy/Asz (line {})", s.name, mb.line),
                    });
                }
            }
        }
        for (i, u) in used.iter().enumerate() {
            if !u {
                return Err(FrameError::Node {
                    file: file.clone(),
                    node: self.nodes[i].name.clone(),
                    reason: format!("dangling: no member connects it (line {})", node_line[i]),
                });
            }
        }
        if self.supports.is_empty() && self.springs.is_empty() {
            return Err(FrameError::Singular { file: file.clone(), reason: "no supports and no springs".into() });
        }
        Ok(())
    }

    /// Index of a group by name.
    pub fn group(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }

    /// Index of a node by name.
    pub fn node(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|g| g.name == name)
    }

    /// Index of a member by name.
    pub fn member(&self, name: &str) -> Option<usize> {
        self.members.iter().position(|m| m.name == name)
    }

    /// Total structural + non-structural mass (kg) of the members, plus point masses.
    pub fn total_mass(&self) -> f64 {
        let mut t: f64 = self.masses.iter().map(|p| p.m).sum();
        for mb in &self.members {
            let g = &self.groups[mb.group];
            let l = dist(self.nodes[mb.nodes[0]].x, self.nodes[mb.nodes[1]].x);
            t += (g.density * self.sections[mb.section].a + g.added_mass) * l;
        }
        t
    }

    /// Multiply every member's division count by `factor` (mesh refinement), within the DOF
    /// budget (nothing changes when the refined mesh would exceed it).
    pub fn refine(&mut self, factor: usize) -> Result<()> {
        let f = factor.max(1) as f64;
        let refined = self.nodes.len() as f64 + self.members.iter().map(|m| m.divide as f64 * f - 1.0).sum::<f64>();
        vbi_io::Budget::new("DOFs", MAX_DOFS as f64)
            .check(6.0 * refined, 1000.0)
            .map_err(|source| FrameError::Budget { file: format!("{} refined {factor} times", self.file), source })?;
        for mb in &mut self.members {
            mb.divide *= factor.max(1);
        }
        Ok(())
    }
}

/// The most DOFs of a frame mesh: 2·10⁶, twenty times the finest mesh the project runs (86 210
/// DOFs, the eigensolver benchmark) and about 2 GB of memory.
pub const MAX_DOFS: usize = 2_000_000;

pub(crate) fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The built-in Pontelagoscuro side span (`data/pontelagoscuro.frame`, see that file's header).
pub fn pontelagoscuro() -> FrameSpec {
    FrameSpec::parse(include_str!("../data/pontelagoscuro.frame"), "vbi-frame/data/pontelagoscuro.frame")
        .expect("the built-in model is valid")
}

impl FrameSpec {
    /// The smallest and the largest x of the nodes: the structure's extent along the track.
    pub fn x_range(&self) -> (f64, f64) {
        self.nodes.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), n| (lo.min(n.x[0]), hi.max(n.x[0])))
    }

    /// The supported nodes at the `x_end` end: those whose x is within 1 mm of it.
    pub fn supported_at(&self, x_end: f64) -> Vec<usize> {
        self.supports.iter().map(|s| s.node).filter(|&n| (self.nodes[n].x[0] - x_end).abs() < 1e-3).collect()
    }

    /// Replace the supports of the nodes at the `x_end` end by the given kind (for support studies):
    /// every node of [`FrameSpec::supported_at`] gets `fixed`.
    pub fn set_supports_at(&mut self, x_end: f64, fixed: [bool; 6]) {
        let at = self.supported_at(x_end);
        for s in &mut self.supports {
            if at.contains(&s.node) {
                s.fixed = fixed;
            }
        }
    }

    /// Set a group's density (kg/m³); a non-positive or non-finite value is ignored and
    /// reported as `false`.
    pub fn set_density(&mut self, group: usize, density: f64) -> bool {
        if density.is_finite() && density > 0.0 {
            self.groups[group].density = density;
            true
        } else {
            false
        }
    }
}

impl FrameSpec {
    /// Put a grounded spring of stiffness `k` on DOF `dof` of `node`, releasing a support's fixity
    /// of that DOF and replacing an earlier spring there.
    pub fn set_spring(&mut self, node: usize, dof: usize, k: f64) {
        for s in self.supports.iter_mut().filter(|s| s.node == node) {
            s.fixed[dof] = false;
        }
        match self.springs.iter_mut().find(|s| s.node == node && s.dof == dof) {
            Some(s) => s.k = k,
            None => self.springs.push(Spring { node, dof, k }),
        }
    }

    /// The `section` lines of [`FrameSpec::to_text`].
    fn write_sections(&self, s: &mut String) {
        use std::fmt::Write;
        for x in &self.sections {
            match x.shape {
                Shape::Box { b, h, tf, tw } | Shape::IShape { b, h, tf, tw } => {
                    let kind = if matches!(x.shape, Shape::Box { .. }) { "box" } else { "ishape" };
                    let _ = writeln!(s, "section,{},{kind},b={b},h={h},tf={tf},tw={tw}", x.name);
                    continue;
                }
                Shape::Generic { .. } => {}
            }
            if let Some((kind, [b, h, tf, tw], k)) = raised_plates(x) {
                let _ = writeln!(s, "section,{},{kind},b={b},h={h},tf={tf},tw={tw},bending={k}", x.name);
                continue;
            }
            let _ = write!(s, "section,{},generic,A={:e},Iy={:e},Iz={:e},J={:e}", x.name, x.a, x.iy, x.iz, x.j);
            if let Shape::Generic { wall: Wall::Open } = x.shape {
                s.push_str(",wall=open");
            }
            if x.iw > 0.0 {
                let _ = write!(s, ",Iw={:e}", x.iw);
            }
            if let Some(v) = x.asy {
                let _ = write!(s, ",Asy={v:e}");
            }
            if let Some(v) = x.asz {
                let _ = write!(s, ",Asz={v:e}");
            }
            if let Some(&(y, z)) = x.fibres.first() {
                let _ = write!(s, ",ymax={},zmax={}", y.abs(), z.abs());
            }
            s.push('\n');
        }
    }

    /// The `vary` lines of [`FrameSpec::to_text`].
    fn write_vary(&self, s: &mut String) {
        use std::fmt::Write;
        let groups = |g: &[usize]| g.iter().map(|&k| self.groups[k].name.as_str()).collect::<Vec<_>>().join("+");
        for v in &self.vary {
            let _ = match &v.what {
                VaryWhat::Thickness(k) | VaryWhat::Width(k) | VaryWhat::Bending(k) => {
                    let w = match v.what {
                        VaryWhat::Thickness(_) => "thickness",
                        VaryWhat::Width(_) => "width",
                        _ => "bending",
                    };
                    write!(s, "vary,{w},section={},sigma={},range={},min={}", self.sections[*k].name, v.sigma, v.hi.exp(), v.lo.exp())
                }
                VaryWhat::Stiffness(g) => {
                    write!(s, "vary,stiffness,group={},sigma={},range={},min={}", groups(g), v.sigma, v.hi.exp(), v.lo.exp())
                }
                VaryWhat::Spring { nodes, dof } => {
                    let names: Vec<&str> = nodes.iter().map(|&k| self.nodes[k].name.as_str()).collect();
                    write!(
                        s,
                        "vary,spring,node={},dof={},mean={},sigma={},min={},max={}",
                        names.join("+"),
                        DOF_NAMES[*dof],
                        v.mean,
                        v.sigma,
                        v.lo,
                        v.hi
                    )
                }
                VaryWhat::AddedMass(g) | VaryWhat::Density(g) => {
                    let w = if matches!(v.what, VaryWhat::AddedMass(_)) { "added_mass" } else { "density" };
                    write!(s, "vary,{w},group={},mean={},sigma={},min={},max={}", groups(g), v.mean, v.sigma, v.lo, v.hi)
                }
                VaryWhat::Fixity(g, which) => {
                    let w = ["fixity_in", "fixity_out"].get(which.unwrap_or(2)).copied().unwrap_or("fixity");
                    write!(s, "vary,{w},group={},mean={},sigma={},min={},max={}", groups(g), v.mean, v.sigma, v.lo, v.hi)
                }
            };
            if let Some(e) = &v.effect {
                let _ = write!(s, ",effect={e}");
            }
            s.push('\n');
        }
    }

    /// The model as a description file (box and double-T sections by their plates, others as
    /// `generic` with their computed properties and fibre extremes; parsing it back gives the
    /// same model).
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("vbi-frame,1\n");
        let _ = writeln!(s, "name,{}", self.name);
        let _ = writeln!(s, "element,{}", if self.theory == Theory::Timoshenko { "timoshenko" } else { "euler-bernoulli" });
        let _ = writeln!(s, "mass_matrix,{}", if self.mass_kind == MassKind::Lumped { "lumped" } else { "consistent" });
        for m in &self.materials {
            let nu = m.e / (2.0 * m.g) - 1.0;
            let _ = writeln!(s, "material,{},E={:e},nu={},rho={}", m.name, m.e, nu, m.rho);
        }
        self.write_sections(&mut s);
        for g in &self.groups {
            let _ = write!(
                s,
                "group,{},material={},density={},added_mass={},stiffness={}",
                g.name, self.materials[g.material].name, g.density, g.added_mass, g.stiffness
            );
            if g.fixity != [1.0; 2] {
                let _ = write!(s, ",fixity_in={},fixity_out={}", g.fixity[0], g.fixity[1]);
            }
            if g.plane_normal != 1 {
                let _ = write!(s, ",plane={}", ["yz", "xz", "xy"][g.plane_normal]);
            }
            s.push('\n');
        }
        for n in &self.nodes {
            let _ = writeln!(s, "node,{},{},{},{}", n.name, n.x[0], n.x[1], n.x[2]);
        }
        for m in &self.members {
            let _ = write!(
                s,
                "member,{},{},{},section={},group={}",
                m.name, self.nodes[m.nodes[0]].name, self.nodes[m.nodes[1]].name, self.sections[m.section].name, self.groups[m.group].name
            );
            if let Some(r) = m.reference {
                let _ = write!(s, ",ref={}:{}:{}", r[0], r[1], r[2]);
            }
            if m.divide > 1 {
                let _ = write!(s, ",divide={}", m.divide);
            }
            s.push('\n');
        }
        for sp in &self.supports {
            let d: Vec<&str> = (0..6).filter(|&i| sp.fixed[i]).map(|i| DOF_NAMES[i]).collect();
            if !d.is_empty() {
                let _ = writeln!(s, "support,{},dofs={}", self.nodes[sp.node].name, d.join(";"));
            }
        }
        for sp in &self.springs {
            let _ = writeln!(s, "spring,{},dof={},k={:e}", self.nodes[sp.node].name, DOF_NAMES[sp.dof], sp.k);
        }
        for p in &self.masses {
            let _ =
                writeln!(s, "mass,{},m={},Ixx={},Iyy={},Izz={}", self.nodes[p.node].name, p.m, p.inertia[0], p.inertia[1], p.inertia[2]);
        }
        for r in &self.rails {
            let _ = writeln!(s, "rail,{},y={},z={}", r.name, r.y, r.z);
        }
        for x in &self.sensors {
            let d = ["x", "y", "z"][x.dir];
            let _ = writeln!(s, "sensor,{},{},{}{d}", x.name, self.nodes[x.node].name, if x.sign < 0.0 { "-" } else { "+" });
        }
        for c in &self.checks {
            let _ = writeln!(s, "check,{},member={},points={}", c.name, self.members[c.member].name, c.points);
        }
        self.write_vary(&mut s);
        for b in &self.bounds {
            let groups: Vec<&str> = b.groups.iter().map(|&k| self.groups[k].name.as_str()).collect();
            let _ = write!(s, "bound,{},group={}", b.name, groups.join("+"));
            for (k, r) in b.fixity.iter().enumerate() {
                if let Some(r) = r {
                    let _ = write!(s, ",{}={r}", ["fixity_in", "fixity_out"][k]);
                }
            }
            s.push('\n');
        }
        s
    }

    /// The model under a bound: its groups' fixities set.
    pub fn bounded(&self, b: &Bound) -> FrameSpec {
        let mut m = self.clone();
        for &g in &b.groups {
            for k in 0..2 {
                if let Some(r) = b.fixity[k] {
                    m.groups[g].fixity[k] = r;
                }
            }
        }
        m.name = format!("{} — bound {}", self.name, b.name);
        m
    }
}

/// The Pontelagoscuro side span as calibrated against the measured modes by `vbi explain --frame`
/// (`data/pontelagoscuro.calibrated.frame`, written by that command; `vbi-update`'s tests re-run the
/// calibration and compare).
pub fn pontelagoscuro_calibrated() -> FrameSpec {
    FrameSpec::parse(include_str!("../data/pontelagoscuro.calibrated.frame"), "vbi-frame/data/pontelagoscuro.calibrated.frame")
        .expect("the built-in model is valid")
}

/// The Pontelagoscuro side span reconstructed from all the evidence by `vbi explain --frame
/// --evidence` (`data/pontelagoscuro.reconstructed.frame`, written by that command from the base
/// model's `vary` lines and `vbi-update`'s shipped evidence; `vbi-update`'s tests re-run the
/// reconstruction and compare). The default bridge of the 3D assessment.
pub fn pontelagoscuro_reconstructed() -> FrameSpec {
    FrameSpec::parse(include_str!("../data/pontelagoscuro.reconstructed.frame"), "vbi-frame/data/pontelagoscuro.reconstructed.frame")
        .expect("the built-in model is valid")
}

/// The state of [`FrameSpec::parse`]: the model so far and the names seen, one method per kind
/// of line.
struct Parser<'f> {
    file: &'f str,
    m: FrameSpec,
    node_ix: HashMap<String, usize>,
    member_ix: HashMap<String, usize>,
    node_line: Vec<usize>,
}

/// One line of a description: its number and its comma-separated items (the kind first).
struct Line<'a, 'b> {
    ln: usize,
    items: &'b [&'a str],
}

impl<'a> Line<'a, '_> {
    fn key(&self) -> &'a str {
        self.items[0]
    }
    /// At least `n` items, else an error naming the expected form.
    fn need(&self, file: &str, n: usize, what: &str) -> Result<()> {
        if self.items.len() < n {
            Err(file_err(file, self.ln, self.key(), format!("expected {what}")))
        } else {
            Ok(())
        }
    }
}

impl<'f> Parser<'f> {
    fn new(file: &'f str) -> Self {
        let m = FrameSpec {
            file: file.into(),
            name: String::new(),
            theory: Theory::EulerBernoulli,
            mass_kind: MassKind::Consistent,
            materials: vec![],
            sections: vec![],
            groups: vec![],
            nodes: vec![],
            members: vec![],
            supports: vec![],
            springs: vec![],
            masses: vec![],
            rails: vec![],
            sensors: vec![],
            checks: vec![],
            vary: vec![],
            bounds: vec![],
        };
        Self { file, m, node_ix: HashMap::new(), member_ix: HashMap::new(), node_line: Vec::new() }
    }

    fn err(&self, ln: usize, field: &str, reason: impl Into<String>) -> FrameError {
        file_err(self.file, ln, field, reason)
    }

    fn node_of(&self, ln: usize, name: &str, field: &str) -> Result<usize> {
        self.node_ix.get(name).copied().ok_or_else(|| self.err(ln, field, format!("unknown node '{name}'")))
    }

    /// One line after the header.
    fn line(&mut self, ln: usize, items: &[&str]) -> Result<()> {
        let l = Line { ln, items };
        match l.key() {
            "name" => {
                l.need(self.file, 2, "name,<text>")?;
                self.m.name = items[1..].join(", ");
            }
            "element" => {
                l.need(self.file, 2, "element,euler-bernoulli|timoshenko")?;
                self.m.theory = match items[1] {
                    "euler-bernoulli" => Theory::EulerBernoulli,
                    "timoshenko" => Theory::Timoshenko,
                    o => return Err(self.err(ln, "element", format!("unknown theory '{o}'"))),
                };
            }
            "mass_matrix" => {
                l.need(self.file, 2, "mass_matrix,consistent|lumped")?;
                self.m.mass_kind = match items[1] {
                    "consistent" => MassKind::Consistent,
                    "lumped" => MassKind::Lumped,
                    o => return Err(self.err(ln, "mass_matrix", format!("unknown kind '{o}'"))),
                };
            }
            "material" => self.material(&l)?,
            "section" => self.section(&l)?,
            "group" => self.group(&l)?,
            "node" => self.node(&l)?,
            "member" => self.member(&l)?,
            "support" => self.support(&l)?,
            "spring" => self.spring(&l)?,
            "mass" => self.mass(&l)?,
            "rail" => self.rail(&l)?,
            "sensor" => self.sensor(&l)?,
            "check" => self.check(&l)?,
            "vary" => self.vary(&l)?,
            "bound" => self.bound(&l)?,
            other => return Err(self.err(ln, "keyword", format!("unknown line kind '{other}'"))),
        }
        Ok(())
    }

    fn material(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 2, "material,<name>,E=,nu=,rho=")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let e = f.positive("E")?;
        let nu = f.req_num("nu")?;
        if !(-1.0..0.5).contains(&nu) || nu <= -1.0 {
            return Err(self.err(ln, "nu", format!("{nu} must be in (-1, 0.5)")));
        }
        let rho = f.positive("rho")?;
        f.finish()?;
        if self.m.materials.iter().any(|x| x.name == items[1]) {
            return Err(self.err(ln, "name", format!("material '{}' defined twice", items[1])));
        }
        self.m.materials.push(Material { name: items[1].into(), e, g: e / (2.0 * (1.0 + nu)), rho });
        Ok(())
    }

    fn section(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 3, "section,<name>,<kind>,...")?;
        let mut f = Fields::new(file, ln, &items[3..])?;
        let s = section_from(items[1], items[2], &mut f)?;
        f.finish()?;
        if self.m.sections.iter().any(|x| x.name == items[1]) {
            return Err(self.err(ln, "name", format!("section '{}' defined twice", items[1])));
        }
        self.m.sections.push(s);
        Ok(())
    }

    fn group(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 2, "group,<name>,material=...")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let mat = f.get("material").ok_or_else(|| self.err(ln, "material", "missing"))?;
        let mi = self
            .m
            .materials
            .iter()
            .position(|x| x.name == mat)
            .ok_or_else(|| self.err(ln, "material", format!("unknown material '{mat}'")))?;
        let density = f.opt_positive("density")?.unwrap_or(self.m.materials[mi].rho);
        let added = f.num("added_mass")?.unwrap_or(0.0);
        if added < 0.0 {
            return Err(self.err(ln, "added_mass", format!("{added} must be >= 0")));
        }
        let stiffness = f.opt_positive("stiffness")?.unwrap_or(1.0);
        let both = f.num("fixity")?;
        let mut fixity = [1.0; 2];
        for (k, key) in ["fixity_in", "fixity_out"].iter().enumerate() {
            let v = f.num(key)?;
            if both.is_some() && v.is_some() {
                return Err(self.err(ln, key, "give fixity (both planes) or fixity_in/fixity_out, not both"));
            }
            fixity[k] = v.or(both).unwrap_or(1.0);
            if !(0.0..=1.0).contains(&fixity[k]) {
                return Err(self.err(ln, key, format!("{} must be in [0, 1] (0 pinned, 1 rigid)", fixity[k])));
            }
        }
        let plane_normal = match f.get("plane").unwrap_or("xz") {
            "xz" | "zx" => 1,
            "xy" | "yx" => 2,
            "yz" | "zy" => 0,
            o => return Err(self.err(ln, "plane", format!("'{o}' is not one of xz, xy, yz"))),
        };
        f.finish()?;
        if self.m.groups.iter().any(|x| x.name == items[1]) {
            return Err(self.err(ln, "name", format!("group '{}' defined twice", items[1])));
        }
        self.m.groups.push(Group { name: items[1].into(), material: mi, density, added_mass: added, stiffness, fixity, plane_normal });
        Ok(())
    }

    fn node(&mut self, l: &Line) -> Result<()> {
        let (ln, items) = (l.ln, l.items);
        l.need(self.file, 5, "node,<name>,x,y,z")?;
        let mut x = [0.0; 3];
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            let v = items[2 + k];
            x[k] = v.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| self.err(ln, c, format!("'{v}' is not a number")))?;
        }
        if items.len() > 5 {
            return Err(self.err(ln, "node", "too many fields (node,<name>,x,y,z)"));
        }
        if self.node_ix.insert(items[1].into(), self.m.nodes.len()).is_some() {
            return Err(self.err(ln, "name", format!("node '{}' defined twice", items[1])));
        }
        self.m.nodes.push(Node { name: items[1].into(), x });
        self.node_line.push(ln);
        Ok(())
    }

    fn member(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 4, "member,<name>,<node i>,<node j>,section=,group=")?;
        let a = self.node_of(ln, items[2], "node i")?;
        let b = self.node_of(ln, items[3], "node j")?;
        let mut f = Fields::new(file, ln, &items[4..])?;
        let sec = f.get("section").ok_or_else(|| self.err(ln, "section", "missing"))?;
        let si = self
            .m
            .sections
            .iter()
            .position(|x| x.name == sec)
            .ok_or_else(|| self.err(ln, "section", format!("unknown section '{sec}'")))?;
        let grp = f.get("group").ok_or_else(|| self.err(ln, "group", "missing"))?;
        let gi = self.m.groups.iter().position(|x| x.name == grp).ok_or_else(|| self.err(ln, "group", format!("unknown group '{grp}'")))?;
        let reference = reference_vector(file, ln, f.get("ref"))?;
        let divide = match f.get("divide") {
            None => 1,
            Some(v) => v
                .parse::<usize>()
                .ok()
                .filter(|n| *n >= 1 && *n <= 100_000)
                .ok_or_else(|| self.err(ln, "divide", format!("'{v}' must be an integer from 1 to 100000")))?,
        };
        f.finish()?;
        if a == b {
            return Err(FrameError::Member {
                file: file.into(),
                member: items[1].into(),
                reason: format!("both ends are node '{}' (zero length)", items[2]),
            });
        }
        if self.member_ix.insert(items[1].into(), self.m.members.len()).is_some() {
            return Err(self.err(ln, "name", format!("member '{}' defined twice", items[1])));
        }
        self.m.members.push(Member { name: items[1].into(), nodes: [a, b], section: si, group: gi, reference, divide, line: ln });
        Ok(())
    }

    fn support(&mut self, l: &Line) -> Result<()> {
        let (ln, items) = (l.ln, l.items);
        l.need(self.file, 3, "support,<node>,hinge|roller-x|roller-y|fixed|dofs=...")?;
        let n = self.node_of(ln, items[1], "node")?;
        let fixed = match items[2] {
            "hinge" => [true, true, true, false, false, false],
            "roller-x" => [false, true, true, false, false, false],
            "roller-y" => [true, false, true, false, false, false],
            "fixed" => [true; 6],
            s if s.starts_with("dofs=") => {
                let mut fx = [false; 6];
                for d in s["dofs=".len()..].split(';') {
                    let i = dof_index(d.trim()).ok_or_else(|| self.err(ln, "dofs", format!("unknown dof '{d}' (ux uy uz rx ry rz)")))?;
                    fx[i] = true;
                }
                fx
            }
            o => return Err(self.err(ln, "kind", format!("unknown support '{o}'"))),
        };
        if items.len() > 3 {
            return Err(self.err(ln, "support", "too many fields"));
        }
        self.m.supports.push(Support { node: n, fixed });
        Ok(())
    }

    fn spring(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 4, "spring,<node>,dof=,k=")?;
        let n = self.node_of(ln, items[1], "node")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let d = f.get("dof").ok_or_else(|| self.err(ln, "dof", "missing"))?;
        let dof = dof_index(d).ok_or_else(|| self.err(ln, "dof", format!("unknown dof '{d}'")))?;
        let k = f.positive("k")?;
        f.finish()?;
        self.m.springs.push(Spring { node: n, dof, k });
        Ok(())
    }

    fn mass(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 3, "mass,<node>,m=")?;
        let n = self.node_of(ln, items[1], "node")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let mm = f.positive("m")?;
        let mut inertia = [0.0; 3];
        for (k, key) in ["Ixx", "Iyy", "Izz"].iter().enumerate() {
            inertia[k] = f.num(key)?.unwrap_or(0.0);
            if inertia[k] < 0.0 {
                return Err(self.err(ln, key, "must be >= 0"));
            }
        }
        f.finish()?;
        self.m.masses.push(PointMass { node: n, m: mm, inertia });
        Ok(())
    }

    fn rail(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 4, "rail,<name>,y=,z=")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let y = f.req_num("y")?;
        let z = f.req_num("z")?;
        f.finish()?;
        self.m.rails.push(Rail { name: items[1].into(), y, z });
        Ok(())
    }

    fn sensor(&mut self, l: &Line) -> Result<()> {
        let (ln, items) = (l.ln, l.items);
        l.need(self.file, 4, "sensor,<name>,<node>,<+x|-x|+y|-y|+z|-z>")?;
        let n = self.node_of(ln, items[2], "node")?;
        let (sign, dir) = match items[3] {
            "+x" => (1.0, 0),
            "-x" => (-1.0, 0),
            "+y" => (1.0, 1),
            "-y" => (-1.0, 1),
            "+z" => (1.0, 2),
            "-z" => (-1.0, 2),
            o => return Err(self.err(ln, "direction", format!("'{o}' is not one of +x -x +y -y +z -z"))),
        };
        if items.len() > 4 {
            return Err(self.err(ln, "sensor", "too many fields (sensor,<name>,<node>,<direction>)"));
        }
        self.m.sensors.push(Sensor { name: items[1].into(), node: n, dir, sign });
        Ok(())
    }

    fn groups_of(&self, ln: usize, list: &str) -> Result<Vec<usize>> {
        list.split('+').map(|g| self.m.group(g.trim()).ok_or_else(|| self.err(ln, "group", format!("unknown group '{g}'")))).collect()
    }

    fn vary(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 2, "vary,thickness|width|stiffness|added_mass|density,...")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let section = |p: &Self, f: &mut Fields| -> Result<usize> {
            let s = f.get("section").ok_or_else(|| p.err(ln, "section", "missing"))?;
            p.m.sections.iter().position(|x| x.name == s).ok_or_else(|| p.err(ln, "section", format!("unknown section '{s}'")))
        };
        let group = |p: &Self, f: &mut Fields| -> Result<Vec<usize>> {
            let g = f.get("group").ok_or_else(|| p.err(ln, "group", "missing"))?;
            p.groups_of(ln, g)
        };
        let what = match items[1] {
            "thickness" => VaryWhat::Thickness(section(self, &mut f)?),
            "width" => VaryWhat::Width(section(self, &mut f)?),
            "bending" => VaryWhat::Bending(section(self, &mut f)?),
            "stiffness" => VaryWhat::Stiffness(group(self, &mut f)?),
            "added_mass" => VaryWhat::AddedMass(group(self, &mut f)?),
            "density" => VaryWhat::Density(group(self, &mut f)?),
            "fixity" => VaryWhat::Fixity(group(self, &mut f)?, None),
            "fixity_in" => VaryWhat::Fixity(group(self, &mut f)?, Some(0)),
            "fixity_out" => VaryWhat::Fixity(group(self, &mut f)?, Some(1)),
            "spring" => {
                let list = f.get("node").ok_or_else(|| self.err(ln, "node", "missing"))?;
                let nodes = list.split('+').map(|n| self.node_of(ln, n.trim(), "node")).collect::<Result<Vec<_>>>()?;
                let d = f.get("dof").ok_or_else(|| self.err(ln, "dof", "missing"))?;
                let dof = dof_index(d).ok_or_else(|| self.err(ln, "dof", format!("unknown DOF '{d}' (ux, uy, uz, rx, ry, rz)")))?;
                VaryWhat::Spring { nodes, dof }
            }
            o => {
                return Err(self.err(
                    ln,
                    "vary",
                    format!("'{o}': thickness, width, bending, stiffness, added_mass, density, fixity, fixity_in, fixity_out or spring"),
                ))
            }
        };
        let sigma = f.positive("sigma")?;
        let effect = f.get("effect").map(str::to_string);
        if effect.as_deref().is_some_and(|e| e.is_empty() || e.contains(char::is_whitespace)) {
            return Err(self.err(ln, "effect", "an effect name is one word"));
        }
        let mut v = self.vary_prior(ln, &mut f, what, sigma)?;
        v.effect = effect;
        f.finish()?;
        if let Some(prev) = self.m.vary.iter().find(|x| x.what == v.what) {
            return Err(self.err(ln, "vary", format!("the same property is varied on line {}", prev.line)));
        }
        self.m.vary.push(v);
        Ok(())
    }

    /// The prior and bounds of a `vary` line (see the module docs), in the parameter's own scale.
    fn vary_prior(&self, ln: usize, f: &mut Fields, what: VaryWhat, sigma: f64) -> Result<Vary> {
        Ok(match &what {
            VaryWhat::Thickness(_) | VaryWhat::Width(_) | VaryWhat::Bending(_) | VaryWhat::Stiffness(_) => {
                let range = f.positive("range")?;
                if range <= 1.0 {
                    return Err(self.err(ln, "range", format!("{range} must be > 1 (the factor's bounds are [1/range, range])")));
                }
                let min = f.opt_positive("min")?.unwrap_or(1.0 / range);
                if min > 1.0 {
                    return Err(self.err(ln, "min", format!("{min} must be ≤ 1 (the file's value is the factor 1)")));
                }
                Vary { what, mean: 0.0, sigma, lo: min.ln(), hi: range.ln(), effect: None, line: ln }
            }
            VaryWhat::Spring { .. } => {
                let (mean, lo, hi) = (f.req_num("mean")?, f.req_num("min")?, f.req_num("max")?);
                if !(lo <= mean && mean <= hi && lo < hi) {
                    return Err(self.err(
                        ln,
                        "max",
                        format!("needs min ≤ mean ≤ max, min < max (log10 k: min {lo}, mean {mean}, max {hi})"),
                    ));
                }
                Vary { what, mean, sigma, lo, hi, effect: None, line: ln }
            }
            VaryWhat::AddedMass(g) | VaryWhat::Density(g) => {
                let now =
                    |k: usize| if matches!(what, VaryWhat::AddedMass(_)) { self.m.groups[k].added_mass } else { self.m.groups[k].density };
                let mean = f.num("mean")?.unwrap_or_else(|| now(g[0]));
                let (lo, hi) = (f.num("min")?.unwrap_or(0.0), f.req_num("max")?);
                if !(lo <= mean && mean <= hi && lo < hi) || lo < 0.0 {
                    return Err(self.err(ln, "max", format!("needs 0 ≤ min ≤ mean ≤ max, min < max (min {lo}, mean {mean}, max {hi})")));
                }
                Vary { what, mean, sigma, lo, hi, effect: None, line: ln }
            }
            VaryWhat::Fixity(g, which) => {
                let now = self.m.groups[g[0]].fixity[which.unwrap_or(0)];
                let mean = f.num("mean")?.unwrap_or(now);
                let (lo, hi) = (f.req_num("min")?, f.req_num("max")?);
                if !(0.0 <= lo && lo <= mean && mean <= hi && hi <= 1.0 && lo < hi) {
                    return Err(self.err(
                        ln,
                        "max",
                        format!("needs 0 ≤ min ≤ mean ≤ max ≤ 1, min < max (min {lo}, mean {mean}, max {hi})"),
                    ));
                }
                Vary { what, mean, sigma, lo, hi, effect: None, line: ln }
            }
        })
    }

    fn bound(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 3, "bound,<name>,group=<g>[+<g>],fixity_in=|fixity_out=|fixity=")?;
        let name = items[1];
        if name.is_empty() || name.contains(char::is_whitespace) || name.contains('=') {
            return Err(self.err(ln, "name", "a bound's name is one word"));
        }
        if let Some(prev) = self.m.bounds.iter().find(|b| b.name == name) {
            return Err(self.err(ln, "name", format!("bound '{name}' is already defined on line {}", prev.line)));
        }
        let mut f = Fields::new(file, ln, &items[2..])?;
        let groups = self.groups_of(ln, f.req("group")?)?;
        let both = f.num("fixity")?;
        let mut fixity = [f.num("fixity_in")?, f.num("fixity_out")?];
        if both.is_some() && fixity.iter().any(Option::is_some) {
            return Err(self.err(ln, "fixity", "give fixity (both planes) or fixity_in/fixity_out, not both"));
        }
        if both.is_some() {
            fixity = [both, both];
        }
        if fixity.iter().all(Option::is_none) {
            return Err(self.err(ln, "fixity_in", "a bound sets fixity, fixity_in or fixity_out"));
        }
        for (k, r) in fixity.iter().enumerate() {
            if r.is_some_and(|r| !(0.0..=1.0).contains(&r)) {
                return Err(self.err(
                    ln,
                    ["fixity_in", "fixity_out"][k],
                    format!("{} must be in [0, 1] (0 pinned, 1 rigid)", r.unwrap_or(0.0)),
                ));
            }
        }
        f.finish()?;
        self.m.bounds.push(Bound { name: name.into(), groups, fixity, line: ln });
        Ok(())
    }

    fn check(&mut self, l: &Line) -> Result<()> {
        let (file, ln, items) = (self.file, l.ln, l.items);
        l.need(file, 3, "check,<name>,member=[,points=]")?;
        let mut f = Fields::new(file, ln, &items[2..])?;
        let mem = f.get("member").ok_or_else(|| self.err(ln, "member", "missing"))?;
        let mi = *self.member_ix.get(mem).ok_or_else(|| self.err(ln, "member", format!("unknown member '{mem}'")))?;
        let points = match f.get("points") {
            None => 5,
            Some(v) => v
                .parse::<usize>()
                .ok()
                .filter(|n| *n >= 2)
                .ok_or_else(|| self.err(ln, "points", format!("'{v}' must be an integer >= 2")))?,
        };
        f.finish()?;
        if points > 1000 {
            return Err(self.err(ln, "points", format!("{points} stations: at most 1000")));
        }
        let sec = &self.m.sections[self.m.members[mi].section];
        if sec.fibres.is_empty() {
            return Err(self.err(
                ln,
                "member",
                format!(
                    "section '{}' of member '{mem}' has no fibre points (give ymax and zmax): its bending stresses could not be recovered",
                    sec.name
                ),
            ));
        }
        self.m.checks.push(Check { name: items[1].into(), member: mi, points });
        Ok(())
    }
}

/// A member's `ref=` orientation vector: x, y, z or a:b:c (not zero).
fn reference_vector(file: &str, ln: usize, v: Option<&str>) -> Result<Option<[f64; 3]>> {
    Ok(match v {
        None => None,
        Some("x") => Some([1.0, 0.0, 0.0]),
        Some("y") => Some([0.0, 1.0, 0.0]),
        Some("z") => Some([0.0, 0.0, 1.0]),
        Some(v) => {
            let c: Vec<f64> = v.split(':').map(|s| s.trim().parse().unwrap_or(f64::NAN)).collect();
            if c.len() != 3 || c.iter().any(|x| !x.is_finite()) || c.iter().all(|x| *x == 0.0) {
                return Err(file_err(file, ln, "ref", format!("'{v}' is not x, y, z or a:b:c")));
            }
            Some([c[0], c[1], c[2]])
        }
    })
}
