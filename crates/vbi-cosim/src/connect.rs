//! Links from a scenario: explicit `[[connection]]` entries, then outputs to inputs of the same
//! name.
//!
//! Rules (`docs/scenario.md`):
//! * an explicit connection names `<instance>.<variable>` on each side; a variable may carry one
//!   channel range `prefix[a..b]rest` (inclusive; both sides of equal length). With `rest` (e.g.
//!   `.Fz`) or without a range, `from` must be an output and `to` an input. A bare block
//!   (`train.contact[1..48]` ↔ `bridge.contact[49..96]`) links every field `prefix[i].<f>` the two
//!   sides share, each in the direction of its causality;
//! * then every input not fed explicitly, of an FMU with `connect_by_name = true`, is fed by the
//!   output of the same name of another such FMU; two candidates are an error
//!   ([`CosimError::AmbiguousSource`]);
//! * no input has two sources, and no link goes from an FMU to itself.
//!
//! The links are returned ordered by destination FMU, then by the destination variable's position
//! in its model description (the strong scheme's unknowns follow this order).
use crate::error::{CosimError, Result};
use crate::fmu::Vars;
use crate::master::Link;
use crate::scenario::Scenario;
use fmi::fmi2::schema::Causality;

/// The most channels one range may name: a train has at most a few hundred axles (a 750 m
/// freight train: 200 axles), a bridge FMU as many contact channels.
pub const MAX_CHANNELS: usize = 10_000;

/// One side of a connection: instance index, and the variable names it stands for (one per channel
/// of a range), or the field-less block form.
struct Side {
    inst: usize,
    /// `prefix`, the channel numbers, `rest` (empty for a block).
    prefix: String,
    channels: Option<Vec<usize>>,
    rest: String,
}

fn parse_side(text: &str, what: &str, slaves: &[impl Vars]) -> Result<Side> {
    let known = || slaves.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ");
    let (inst, var) = text.split_once('.').ok_or_else(|| CosimError::invalid(what, text, "must be <instance>.<variable>"))?;
    let i = slaves.iter().position(|s| s.name() == inst).ok_or_else(|| CosimError::UnknownInstance {
        context: format!("{what} = \"{text}\""),
        instance: inst.into(),
        known: known(),
    })?;
    if let Some(open) = var.find('[') {
        let close = var[open..].find(']').map(|c| open + c).ok_or_else(|| CosimError::invalid(what, text, "'[' without ']'"))?;
        let inside = &var[open + 1..close];
        if let Some((a, b)) = inside.split_once("..") {
            let parse =
                |x: &str| x.trim().parse::<usize>().map_err(|_| CosimError::invalid(what, text, format!("'{x}' is not a channel number")));
            let (a, b) = (parse(a)?, parse(b)?);
            if a > b {
                return Err(CosimError::invalid(what, text, format!("range {a}..{b} runs backwards")));
            }
            // checked before the channel list exists: `[1..99999999999]` asks for nothing
            vbi_io::Budget::new("channels", MAX_CHANNELS as f64)
                .check((b - a) as f64 + 1.0, 0.0)
                .map_err(|e| CosimError::invalid(what, text, format!("range {a}..{b}: {e}")))?;
            return Ok(Side { inst: i, prefix: var[..open].into(), channels: Some((a..=b).collect()), rest: var[close + 1..].into() });
        }
    }
    Ok(Side { inst: i, prefix: var.into(), channels: None, rest: String::new() })
}

impl Side {
    fn names(&self, field: &str) -> Vec<String> {
        match &self.channels {
            Some(ch) => ch.iter().map(|c| format!("{}[{c}]{}{field}", self.prefix, self.rest)).collect(),
            None => vec![format!("{}{field}", self.prefix)],
        }
    }

    fn is_block(&self) -> bool {
        self.channels.is_some() && self.rest.is_empty()
    }

    /// Fields `f` of the block: variables named `prefix[c]<f>` for the first channel.
    fn fields(&self, s: &impl Vars) -> Vec<String> {
        let c = self.channels.as_ref().and_then(|c| c.first()).copied().unwrap_or(0);
        let head = format!("{}[{c}]", self.prefix);
        s.vars().iter().filter_map(|v| v.name.strip_prefix(&head).map(str::to_string)).filter(|f| f.starts_with('.')).collect()
    }
}

fn link(slaves: &[impl Vars], s: usize, sv: &str, d: usize, dv: &str, context: &str) -> Result<Link> {
    let unknown = |inst: usize, v: &str, wanted| CosimError::UnknownVariable {
        context: context.into(),
        instance: slaves[inst].name().to_string(),
        variable: v.into(),
        wanted,
    };
    let o = slaves[s].var(sv).filter(|o| o.causality == Causality::Output).ok_or_else(|| unknown(s, sv, "output"))?;
    let i = slaves[d].var(dv).filter(|o| o.causality == Causality::Input).ok_or_else(|| unknown(d, dv, "input"))?;
    if s == d {
        return Err(CosimError::SelfLink { context: context.into(), instance: slaves[s].name().to_string(), variable: sv.into() });
    }
    Ok(Link {
        src: s,
        src_vr: o.vr,
        dst: d,
        dst_vr: i.vr,
        name: format!("{}.{sv}", slaves[s].name()),
        dst_name: format!("{}.{dv}", slaves[d].name()),
    })
}

fn explicit(sc: &Scenario, slaves: &[impl Vars]) -> Result<Vec<Link>> {
    let mut links = Vec::new();
    for (k, c) in sc.connection.iter().enumerate() {
        let context = format!("connection[{k}] ({} → {})", c.from, c.to);
        let a = parse_side(&c.from, &format!("connection[{k}].from"), slaves)?;
        let b = parse_side(&c.to, &format!("connection[{k}].to"), slaves)?;
        let (na, nb) = (a.channels.as_ref().map_or(1, Vec::len), b.channels.as_ref().map_or(1, Vec::len));
        if na != nb {
            return Err(CosimError::invalid(
                format!("connection[{k}]"),
                format!("{} → {}", c.from, c.to),
                format!("{na} channels against {nb}"),
            ));
        }
        if a.is_block() != b.is_block() {
            return Err(CosimError::invalid(
                format!("connection[{k}]"),
                format!("{} → {}", c.from, c.to),
                "either both sides are channel blocks (no field after ']') or neither",
            ));
        }
        if !a.is_block() {
            for (sv, dv) in a.names("").iter().zip(b.names("")) {
                links.push(link(slaves, a.inst, sv, b.inst, &dv, &context)?);
            }
            continue;
        }
        let (fa, fb) = (a.fields(&slaves[a.inst]), b.fields(&slaves[b.inst]));
        for (side, fields, text) in [(&a, &fa, &c.from), (&b, &fb, &c.to)] {
            if fields.is_empty() {
                return Err(CosimError::UnknownVariable {
                    context: context.clone(),
                    instance: slaves[side.inst].name().to_string(),
                    variable: text.split_once('.').map(|x| x.1).unwrap_or(text).to_string(),
                    wanted: "channel block",
                });
            }
        }
        let mut any = false;
        for f in fa.into_iter().filter(|f| fb.contains(f)) {
            let causality = |inst: usize, name: &str| slaves[inst].var(name).map(|v| v.causality.clone());
            let (an, bn) = (a.names(&f), b.names(&f));
            // the field's causality on the first channel decides whether it is coupled at all
            let first = (causality(a.inst, &an[0]), causality(b.inst, &bn[0]));
            let forward = match first {
                (Some(Causality::Output), Some(Causality::Input)) => true,
                (Some(Causality::Input), Some(Causality::Output)) => false,
                _ => continue,
            };
            for (x, y) in an.iter().zip(&bn) {
                // every channel of the range must exist with the same causality (link() checks)
                let l = if forward { link(slaves, a.inst, x, b.inst, y, &context)? } else { link(slaves, b.inst, y, a.inst, x, &context)? };
                links.push(l);
                any = true;
            }
        }
        if !any {
            return Err(CosimError::invalid(
                format!("connection[{k}]"),
                format!("{} → {}", c.from, c.to),
                "the two blocks share no output/input field",
            ));
        }
    }
    Ok(links)
}

/// All links of a scenario over its loaded slaves (in the scenario's order).
pub fn links(sc: &Scenario, slaves: &[impl Vars]) -> Result<Vec<Link>> {
    let mut links = explicit(sc, slaves)?;
    let auto_ok = |i: usize| sc.fmu.get(i).map(|f| f.connect_by_name).unwrap_or(true);
    for (d, ds) in slaves.iter().enumerate().filter(|(d, _)| auto_ok(*d)) {
        for v in ds.vars().iter().filter(|v| v.causality == Causality::Input) {
            if links.iter().any(|l| l.dst == d && l.dst_vr == v.vr) {
                continue;
            }
            let sources: Vec<usize> = (0..slaves.len())
                .filter(|&s| s != d && auto_ok(s))
                .filter(|&s| slaves[s].var(&v.name).is_some_and(|o| o.causality == Causality::Output))
                .collect();
            match sources.as_slice() {
                [] => {}
                [s] => links.push(link(slaves, *s, &v.name, d, &v.name, "connect by name")?),
                many => {
                    return Err(CosimError::AmbiguousSource {
                        input: format!("{}.{}", ds.name(), v.name),
                        sources: many.iter().map(|&s| format!("{}.{}", slaves[s].name(), v.name)).collect::<Vec<_>>().join(", "),
                    })
                }
            }
        }
    }
    for (k, l) in links.iter().enumerate() {
        if let Some(o) = links[..k].iter().find(|o| o.dst == l.dst && o.dst_vr == l.dst_vr) {
            return Err(CosimError::AmbiguousSource { input: l.dst_name.clone(), sources: format!("{}, {}", o.name, l.name) });
        }
    }
    let pos = |l: &Link| slaves[l.dst].vars().iter().position(|v| v.vr == l.dst_vr).unwrap_or(usize::MAX);
    links.sort_by_key(|l| (l.dst, pos(l)));
    if links.is_empty() {
        return Err(CosimError::NoConnections);
    }
    Ok(links)
}
