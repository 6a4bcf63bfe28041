//! Where things are: the bridge's members, its check points and its sensors in global
//! coordinates, for the report's drawings and for point names an engineer can read.
//!
//! A check point's name `<check>.<station>.<fibre>` (e.g. `upper_chord.2.3`) is decoded into the
//! model's member and its end nodes (whose names carry the panel in a frame written panel by
//! panel), the distance from the first end node along the member, the global position (x from
//! the first support line, y across, z up) and the fibre's position in the section's local axes
//! in millimetres. The 2D equivalent beam's two points are its chords at midspan.
use crate::bridge::{StressChain, TRUSS_HEIGHT};

/// One member of the model: name, group (its family), ends (m), the check it carries (if any).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Segment {
    /// Name.
    pub name: String,
    /// Group.
    pub group: String,
    /// End positions (m).
    pub ends: [[f64; 3]; 2],
    /// The check on it.
    pub check: Option<String>,
}

/// Where a check point is (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Place {
    /// The point's name.
    pub point: String,
    /// Its check (the report's "member").
    pub check: String,
    /// The model member.
    pub member: String,
    /// Its end nodes.
    pub nodes: [String; 2],
    /// Distance from the first end node (m).
    pub along_m: f64,
    /// The member's length (m).
    pub length_m: f64,
    /// Global position (m).
    pub at: [f64; 3],
    /// The section.
    pub section: String,
    /// The fibre in the section's local (y, z), mm.
    pub fibre_mm: (f64, f64),
}

impl Place {
    /// The point in words (module docs).
    pub fn describe(&self) -> String {
        format!(
            "{} ({}–{}), {:.2} m of {:.2} m from {}; x = {:.2} m, y = {:+.2} m, z = {:.2} m; fibre (y, z) = ({:+.0}, {:+.0}) mm of section {}",
            self.member,
            self.nodes[0],
            self.nodes[1],
            self.along_m,
            self.length_m,
            self.nodes[0],
            self.at[0],
            self.at[1],
            self.at[2],
            self.fibre_mm.0,
            self.fibre_mm.1,
            self.section
        )
    }
}

/// A sensor: name, node, position (m), global direction (0 x, 1 y, 2 z).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensorPlace {
    /// Name.
    pub name: String,
    /// Node.
    pub node: String,
    /// Position (m).
    pub at: [f64; 3],
    /// Direction.
    pub dir: usize,
}

/// The bridge's layout (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Layout {
    /// Every member.
    pub members: Vec<Segment>,
    /// Every check point, in the assessment's order.
    pub points: Vec<Place>,
    /// Every sensor of the model.
    pub sensors: Vec<SensorPlace>,
}

impl Layout {
    /// The layout of a bridge's stress chain.
    pub fn of(chain: &StressChain) -> Self {
        match chain {
            StressChain::Frame { frame, stress, .. } => of_frame(&frame.model, &stress.points),
            StressChain::Beam { spec, .. } => of_beam(spec.span),
        }
    }

    /// The place of a point.
    pub fn place(&self, point: &str) -> Option<&Place> {
        self.points.iter().find(|p| p.point == point)
    }
}

fn of_frame(m: &vbi_frame::FrameSpec, points: &[vbi_frame::modes::StressPoint]) -> Layout {
    let members = m
        .members
        .iter()
        .enumerate()
        .map(|(i, mb)| Segment {
            name: mb.name.clone(),
            group: m.groups[mb.group].name.clone(),
            ends: [m.nodes[mb.nodes[0]].x, m.nodes[mb.nodes[1]].x],
            check: m.checks.iter().find(|c| c.member == i).map(|c| c.name.clone()),
        })
        .collect();
    let places = points
        .iter()
        .map(|p| {
            let ch = &m.checks[p.check_index];
            let mb = &m.members[ch.member];
            let (a, b) = (m.nodes[mb.nodes[0]].x, m.nodes[mb.nodes[1]].x);
            let len = (0..3).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>().sqrt();
            Place {
                point: p.name.clone(),
                check: p.check.clone(),
                member: mb.name.clone(),
                nodes: [m.nodes[mb.nodes[0]].name.clone(), m.nodes[mb.nodes[1]].name.clone()],
                along_m: p.xi * len,
                length_m: len,
                at: [0, 1, 2].map(|k| a[k] + p.xi * (b[k] - a[k])),
                section: m.sections[mb.section].name.clone(),
                fibre_mm: (1e3 * p.fibre.0, 1e3 * p.fibre.1),
            }
        })
        .collect();
    let sensors = m
        .sensors
        .iter()
        .map(|s| SensorPlace { name: s.name.clone(), node: m.nodes[s.node].name.clone(), at: m.nodes[s.node].x, dir: s.dir })
        .collect();
    Layout { members, points: places, sensors }
}

/// The equivalent beam drawn as its two chords [`TRUSS_HEIGHT`] apart, its points at midspan.
fn of_beam(span: f64) -> Layout {
    let h = TRUSS_HEIGHT;
    let seg = |name: &str, a: [f64; 3], b: [f64; 3], check: Option<&str>| Segment {
        name: name.into(),
        group: "equivalent beam".into(),
        ends: [a, b],
        check: check.map(String::from),
    };
    let members = vec![
        seg("lower chord", [0.0, 0.0, 0.0], [span, 0.0, 0.0], Some("lower chord")),
        seg("upper chord", [0.0, 0.0, h], [span, 0.0, h], Some("upper chord")),
        seg("left end", [0.0, 0.0, 0.0], [0.0, 0.0, h], None),
        seg("right end", [span, 0.0, 0.0], [span, 0.0, h], None),
    ];
    let place = |point: &str, check: &str, z: f64| Place {
        point: point.into(),
        check: check.into(),
        member: "equivalent beam".into(),
        nodes: ["left bearing".into(), "right bearing".into()],
        along_m: 0.5 * span,
        length_m: span,
        at: [0.5 * span, 0.0, z],
        section: "equivalent beam (W = 2 EI/(E h))".into(),
        fibre_mm: (0.0, 1e3 * (z - 0.5 * h)),
    };
    let points = vec![place("midspan lower chord", "lower chord", 0.0), place("midspan upper chord", "upper chord", h)];
    Layout { members, points, sensors: vec![] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_point_is_placed_on_its_member_with_its_fibre() {
        let spec = vbi_frame::model::pontelagoscuro_reconstructed();
        let frame = vbi_frame::Frame::new(spec.clone()).unwrap();
        let points = frame.check_points();
        let l = of_frame(&spec, &points);
        assert_eq!(l.points.len(), points.len());
        assert_eq!(l.members.len(), spec.members.len());
        let p = l.place("upper_chord.2.0").unwrap();
        let seg = l.members.iter().find(|s| s.name == p.member).unwrap();
        assert_eq!(seg.check.as_deref(), Some("upper_chord"));
        // station 2 of 5 is the member's middle
        for k in 0..3 {
            assert!((p.at[k] - 0.5 * (seg.ends[0][k] + seg.ends[1][k])).abs() < 1e-9);
        }
        assert!((p.along_m - 0.5 * p.length_m).abs() < 1e-9);
        let sec = spec.sections.iter().find(|s| s.name == p.section).unwrap();
        assert!((p.fibre_mm.0 - 1e3 * sec.fibres[0].0).abs() < 1e-9 && (p.fibre_mm.1 - 1e3 * sec.fibres[0].1).abs() < 1e-9);
        let d = p.describe();
        assert!(d.starts_with(&format!("{} ({}–{})", p.member, p.nodes[0], p.nodes[1])), "{d}");
        assert_eq!(l.sensors.len(), spec.sensors.len());
    }
}
