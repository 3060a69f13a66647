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
    ) -> Result<Self, String> {
        let mut seen = vec![false; ORDER.len()];
        for k in keywords {
            let k = k.as_ref();
            let Some(pos) = ORDER.iter().position(|(name, _)| *name == k) else {
                let names: Vec<&str> = ORDER.iter().map(|(n, _)| *n).collect();
                return Err(format!(
                    "unknown keyword {k:?}; LIGGGHTS knows {}",
                    names.join(", ")
                ));
            };
            if seen[pos] {
                return Err(format!("keyword {k:?} given twice"));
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
        let id = start[2]
            .ok_or("keyword \"id\" is required: without it rows cannot be tied to particles")?;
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
    pub fn select(&self, cols: &[usize]) -> Result<LocalLayout, String> {
        if let Some(&c) = cols.iter().find(|&&c| c >= self.width) {
            return Err(format!(
                "column {} of the compute is beyond the {} columns its keywords give",
                c + 1,
                self.width
            ));
        }
        let at = |c: usize| cols.iter().position(|&x| x == c);
        let (Some(a), Some(b)) = (at(self.ids[0]), at(self.ids[1])) else {
            let what = match self.source {
                LocalSource::Pair => "the two particle ids",
                LocalSource::Wall => "the mesh id and the particle id",
            };
            return Err(format!(
                "the dump holds compute columns {} but not {what} (compute columns {} and {} with these keywords); add them to the dump local command",
                cols.iter()
                    .map(|c| (c + 1).to_string())
                    .collect::<Vec<_>>()
                    .join(" "),
                self.ids[0] + 1,
                self.ids[1] + 1
            ));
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
        let e = full.select(&[0, 13]).unwrap_err();
        assert!(e.contains("particle ids") && e.contains("7 and 8"), "{e}");
        assert!(full.select(&[6, 7, 20]).unwrap_err().contains("beyond"));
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
                .contains("\"idd\"")
        );
        assert!(
            LocalLayout::from_keywords(LocalSource::Pair, &["pos"])
                .unwrap_err()
                .contains("\"id\"")
        );
        assert!(LocalLayout::from_keywords(LocalSource::Pair, &["id", "id"]).is_err());
    }
}
