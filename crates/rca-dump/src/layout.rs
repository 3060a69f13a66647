//! Column layout of `compute pair/gran/local` and `compute wall/gran/local` output.
//!
//! `dump local` names its columns only `c_ID[k]`, so the meaning of each column must come from
//! the keywords the deck gave the compute. LIGGGHTS 3.8 writes them in a fixed order whatever
//! order the keywords are given in (`compute_pair_gran_local.cpp`; docs/liggghts.md §2b):
//!
//! `pos`(6) · `vel`(6) · `id`(3) · `force`(3) · `force_normal`(3) · `force_tangential`(3) ·
//! `torque`(3) · `torque_normal`(3) · `torque_tangential`(3) · `history`(3 for `tangential
//! history`) · `contactArea`(1) · `delta`(1) · `contactPoint`(3) · `ms_id`(2) · `heatFlux`(1,
//! always last).
//!
//! For the wall compute, `pos` is the contact point on the wall then the particle centre, `vel`
//! the wall then the particle velocity, and `id` is `mesh-id triangle-id particle-id`.

/// Which compute wrote the dump.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LocalSource {
    /// `compute pair/gran/local`.
    Pair,
    /// `compute wall/gran/local`.
    Wall,
}

/// Keywords of `compute pair/gran/local` when the deck gives none (25 columns).
pub const DEFAULT_PAIR_KEYWORDS: &[&str] = &[
    "pos",
    "vel",
    "id",
    "force",
    "torque",
    "history",
    "contactArea",
];
/// Keywords of `compute wall/gran/local` when the deck gives none.
pub const DEFAULT_WALL_KEYWORDS: &[&str] = &[
    "pos",
    "vel",
    "id",
    "force",
    "torque",
    "history",
    "contactArea",
];

const ORDER: &[(&str, usize)] = &[
    ("pos", 6),
    ("vel", 6),
    ("id", 3),
    ("force", 3),
    ("force_normal", 3),
    ("force_tangential", 3),
    ("torque", 3),
    ("torque_normal", 3),
    ("torque_tangential", 3),
    ("history", 3),
    ("contactArea", 1),
    ("delta", 1),
    ("contactPoint", 3),
    ("ms_id", 2),
    ("heatFlux", 1),
];

/// Why the columns of a dump, or the keywords that say what they are, do not give what rca
/// reads ([`LocalLayout::from_keywords`], [`LocalLayout::select`],
/// [`AtomColumns::find`](crate::AtomColumns::find)). The messages name no file: the caller
/// adds it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LayoutError {
    /// A keyword the LIGGGHTS compute does not have.
    #[error("unknown keyword {0:?}; LIGGGHTS knows {known}", known = keyword_list())]
    UnknownKeyword(String),
    /// A keyword listed twice.
    #[error("keyword {0:?} given twice")]
    DuplicateKeyword(String),
    /// The keywords lack `id`.
    #[error("keyword \"id\" is required: without it rows cannot be tied to particles")]
    NoIdKeyword,
    /// A dump column beyond the compute's columns.
    #[error("column {} of the compute is beyond the {width} columns its keywords give", column + 1)]
    ColumnBeyond {
        /// The compute column, 0-based.
        column: usize,
        /// The number of columns the keywords give.
        width: usize,
    },
    /// A local dump without the id columns.
    #[error(
        "the dump holds compute columns {} but not {} (compute columns {} and {} with these keywords); add them to the dump local command",
        columns.iter().map(|c| (c + 1).to_string()).collect::<Vec<_>>().join(" "),
        match compute {
            LocalSource::Pair => "the two particle ids",
            LocalSource::Wall => "the mesh id and the particle id",
        },
        ids[0] + 1,
        ids[1] + 1
    )]
    NoIds {
        /// Which compute.
        compute: LocalSource,
        /// The compute columns the dump holds, 0-based.
        columns: Vec<usize>,
        /// The compute columns of the ids, 0-based.
        ids: [usize; 2],
    },
    /// An atom dump without a column rca needs.
    #[error(
        "the dump has no `{name}` column (columns: {}); rca needs id, type, x, y, z and radius",
        columns.join(" ")
    )]
    NoAtomColumn {
        /// The column's usual name (`id`, `type`, `x`, `y`, `z`).
        name: &'static str,
        /// The columns the dump has.
        columns: Vec<String>,
    },
    /// An atom dump with scaled and unscaled position columns.
    #[error(
        "the dump mixes scaled and unscaled positions ({} {} {}); use x y z, xu yu zu, xs ys zs or xsu ysu zsu",
        .0[0], .0[1], .0[2]
    )]
    MixedScaling([String; 3]),
}

/// The compute's keywords, in order, comma-separated.
fn keyword_list() -> String {
    ORDER.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

/// Column indices (0-based) of the quantities rca reads from a local dump.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LocalLayout {
    /// Which compute.
    pub source: LocalSource,
    /// Total number of columns per row.
    pub width: usize,
    /// Pair: `id_i`, `id_j`. Wall: `mesh-id`, `particle-id`.
    pub ids: [usize; 2],
    /// Overlap column (`delta`, m), if requested.
    pub delta: Option<usize>,
    /// Pair: centre of `i` (3 columns from here) and of `j` (+3). Wall: the particle centre.
    pub pos: Option<usize>,
}

impl LocalLayout {
    /// Builds the layout from the keywords given to the compute, in any order.
    ///
    /// Errors name the unknown or duplicated keyword, or say that `id` is missing (without
    /// it a row cannot be tied to particles).
    pub fn from_keywords<S: AsRef<str>>(
        source: LocalSource,
        keywords: &[S],
    ) -> Result<Self, LayoutError> {
        let mut seen = vec![false; ORDER.len()];
        for k in keywords {
            let k = k.as_ref();
            let Some(pos) = ORDER.iter().position(|(name, _)| *name == k) else {
                return Err(LayoutError::UnknownKeyword(k.to_string()));
            };
            if seen[pos] {
                return Err(LayoutError::DuplicateKeyword(k.to_string()));
            }
            seen[pos] = true;
        }
        let mut col = 0;
        let mut start = [None; 15];
        for (idx, (_, width)) in ORDER.iter().enumerate() {
            if seen[idx] {
                start[idx] = Some(col);
                col += width;
            }
        }
        let id = start[2].ok_or(LayoutError::NoIdKeyword)?;
        let ids = match source {
            LocalSource::Pair => [id, id + 1],
            LocalSource::Wall => [id, id + 2],
        };
        let pos = start[0].map(|p| {
            if source == LocalSource::Wall {
                p + 3
            } else {
                p
            }
        });
        Ok(LocalLayout {
            source,
            width: col,
            ids,
            delta: start[11],
            pos,
        })
    }
}

impl LocalLayout {
    /// The layout of a dump that holds only some of the compute's columns, in any order:
    /// `cols[k]` is the 0-based compute column of the dump's column `k` (from the header's
    /// `c_ID[n]` names). The ids must be among them; the overlap and the positions are used
    /// when present (the positions only as their whole block of six, in order).
    pub fn select(&self, cols: &[usize]) -> Result<LocalLayout, LayoutError> {
        if let Some(&c) = cols.iter().find(|&&c| c >= self.width) {
            return Err(LayoutError::ColumnBeyond {
                column: c,
                width: self.width,
            });
        }
        let at = |c: usize| cols.iter().position(|&x| x == c);
        let (Some(a), Some(b)) = (at(self.ids[0]), at(self.ids[1])) else {
            return Err(LayoutError::NoIds {
                compute: self.source,
                columns: cols.to_vec(),
                ids: self.ids,
            });
        };
        let wall = self.source == LocalSource::Wall;
        let base = self.pos.map(|p| if wall { p - 3 } else { p });
        let pos = base.and_then(|b| {
            let s = at(b)?;
            (0..6)
                .all(|k| at(b + k) == Some(s + k))
                .then_some(if wall { s + 3 } else { s })
        });
        Ok(LocalLayout {
            source: self.source,
            width: cols.len(),
            ids: [a, b],
            delta: self.delta.and_then(at),
            pos,
        })
    }
}

/// The 0-based compute columns of a local dump's header when every column is `c_ID[n]` of one
/// compute, `None` otherwise.
pub(crate) fn compute_columns(names: &[String]) -> Option<Vec<usize>> {
    let mut id = None;
    let mut out = Vec::with_capacity(names.len());
    for n in names {
        let rest = n.strip_prefix("c_")?;
        let (name, k) = rest.strip_suffix(']')?.split_once('[')?;
        if *id.get_or_insert(name) != name {
            return None;
        }
        let k: usize = k.parse().ok()?;
        out.push(k.checked_sub(1)?);
    }
    (!out.is_empty()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_subset_of_the_columns_in_any_order() {
        let full = LocalLayout::from_keywords(
            LocalSource::Pair,
            &["pos", "id", "force", "contactArea", "delta"],
        )
        .unwrap();
        let names: Vec<String> = ["c_pgl[8]", "c_pgl[7]", "c_pgl[14]"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let cols = compute_columns(&names).unwrap();
        let l = full.select(&cols).unwrap();
        assert_eq!((l.width, l.ids, l.delta, l.pos), (3, [1, 0], Some(2), None));
        // The identity selection is the layout itself.
        assert_eq!(full.select(&(0..14).collect::<Vec<_>>()).unwrap(), full);
        // Without the ids: said so.
        let e = full.select(&[0, 13]).unwrap_err().to_string();
        assert!(e.contains("particle ids") && e.contains("7 and 8"), "{e}");
        assert!(
            full.select(&[6, 7, 20])
                .unwrap_err()
                .to_string()
                .contains("beyond")
        );
        let mixed: Vec<String> = ["c_pgl[7]", "c_other[8]"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(compute_columns(&mixed), None);
        let walls = LocalLayout::from_keywords(LocalSource::Wall, &["pos", "id", "delta"]).unwrap();
        // Contact point and particle centre, mesh id, particle id (no triangle id, no delta).
        let w = walls.select(&[0, 1, 2, 3, 4, 5, 6, 8]).unwrap();
        assert_eq!((w.width, w.ids, w.pos, w.delta), (8, [6, 7], Some(3), None));
    }

    #[test]
    fn measured_layouts() {
        // docs/liggghts.md §2b: pos id force contactArea delta → 14 columns:
        // xi yi zi xj yj zj id_i id_j periodic fx fy fz contactArea delta.
        let l = LocalLayout::from_keywords(
            LocalSource::Pair,
            &["delta", "pos", "id", "force", "contactArea"],
        )
        .unwrap();
        assert_eq!(
            (l.width, l.ids, l.delta, l.pos),
            (14, [6, 7], Some(13), Some(0))
        );
        // §2c: cx cy cz px py pz mesh tri pid fx fy fz area delta.
        let w = LocalLayout::from_keywords(
            LocalSource::Wall,
            &["pos", "id", "force", "contactArea", "delta"],
        )
        .unwrap();
        assert_eq!(
            (w.width, w.ids, w.delta, w.pos),
            (14, [6, 8], Some(13), Some(3))
        );
        let d = LocalLayout::from_keywords(LocalSource::Pair, DEFAULT_PAIR_KEYWORDS).unwrap();
        assert_eq!((d.width, d.delta), (25, None));
    }

    #[test]
    fn bad_keywords() {
        assert!(
            LocalLayout::from_keywords(LocalSource::Pair, &["pos", "idd"])
                .unwrap_err()
                .to_string()
                .contains("\"idd\"")
        );
        assert!(
            LocalLayout::from_keywords(LocalSource::Pair, &["pos"])
                .unwrap_err()
                .to_string()
                .contains("\"id\"")
        );
        assert!(LocalLayout::from_keywords(LocalSource::Pair, &["id", "id"]).is_err());
    }

    #[test]
    fn layout_messages() {
        let msg = |e: LayoutError| e.to_string();
        assert_eq!(
            msg(LocalLayout::from_keywords(LocalSource::Pair, &["pos", "idd"]).unwrap_err()),
            "unknown keyword \"idd\"; LIGGGHTS knows pos, vel, id, force, force_normal, force_tangential, torque, torque_normal, torque_tangential, history, contactArea, delta, contactPoint, ms_id, heatFlux"
        );
        assert_eq!(
            msg(LocalLayout::from_keywords(LocalSource::Pair, &["id", "id"]).unwrap_err()),
            "keyword \"id\" given twice"
        );
        assert_eq!(
            msg(LocalLayout::from_keywords(LocalSource::Pair, &["pos"]).unwrap_err()),
            "keyword \"id\" is required: without it rows cannot be tied to particles"
        );
        let pairs = LocalLayout::from_keywords(LocalSource::Pair, &["pos", "id", "delta"]).unwrap();
        assert_eq!(
            msg(pairs.select(&[0, 10]).unwrap_err()),
            "column 11 of the compute is beyond the 10 columns its keywords give"
        );
        assert_eq!(
            msg(pairs.select(&[0, 1, 2]).unwrap_err()),
            "the dump holds compute columns 1 2 3 but not the two particle ids (compute columns 7 and 8 with these keywords); add them to the dump local command"
        );
        let walls = LocalLayout::from_keywords(LocalSource::Wall, &["id", "delta"]).unwrap();
        assert_eq!(
            msg(walls.select(&[3]).unwrap_err()),
            "the dump holds compute columns 4 but not the mesh id and the particle id (compute columns 1 and 3 with these keywords); add them to the dump local command"
        );
        let cols = |s: &str| s.split(' ').map(String::from).collect::<Vec<_>>();
        assert_eq!(
            msg(crate::AtomColumns::find(&cols("id type x y radius")).unwrap_err()),
            "the dump has no `z` column (columns: id type x y radius); rca needs id, type, x, y, z and radius"
        );
        assert_eq!(
            msg(crate::AtomColumns::find(&cols("id type xs y zs radius")).unwrap_err()),
            "the dump mixes scaled and unscaled positions (xs y zs); use x y z, xu yu zu, xs ys zs or xsu ysu zsu"
        );
    }
}
