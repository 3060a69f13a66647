//! Reading the CSVs of `rca process` (single mode, wide or long multi-mode) and `rca sweep`
//! into one normalised form: a list of records, each one timestep of one group (mode, or
//! parameter value and mode), with a value per numeric column.
//!
//! A wide file becomes one record per line and mode: the mode's `M/…` columns plus the
//! common columns (`n_particles`, …), so a wide and a long file of the same run give the
//! same table.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::ReportError;
use crate::csv::{numbered_lines, split_line};
use rca_schema as schema;

/// Which of rca's layouts a file has, detected from its header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// One mode: `timestep,time_s,resistance_ohm,…` (`rca process` with one mode).
    Single,
    /// Several modes side by side: common columns, then `CATHODE:ANODE/column` per mode.
    Wide,
    /// One row per timestep and mode: `timestep,time_s,mode,resistance_ohm,…`.
    Long,
    /// `rca sweep`: `timestep,time_s,parameter,value,mode,…` (long) or
    /// `timestep,time_s,parameter,value,…,CATHODE:ANODE/column,…` (wide).
    Sweep,
}

/// What the rows of one group share. Fields the format does not have are `None`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GroupKey {
    /// Swept parameter, e.g. `materials.reductant.conductivity` (sweep only).
    pub parameter: Option<String>,
    /// Its value as written in the file (sweep only).
    pub value: Option<String>,
    /// `cathode:anode` (wide, long and sweep).
    pub mode: Option<String>,
}

/// One group of records.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The key fields.
    pub key: GroupKey,
    /// `key.value` as a number (sweep only).
    pub value: Option<f64>,
}

impl Group {
    /// Short label for legends: the mode, else `all`.
    pub fn mode_label(&self) -> &str {
        self.key.mode.as_deref().unwrap_or("all")
    }
}

/// One timestep of one group.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// 1-based line of the file it came from.
    pub line: usize,
    /// DEM step.
    pub timestep: u64,
    /// Time in s, when the file has it.
    pub time_s: Option<f64>,
    /// Index into [`Table::groups`].
    pub group: usize,
    /// One entry per [`Table::columns`]: `None` if this group has no such column, `Some(NaN)`
    /// for an empty field, otherwise the number (possibly `inf`).
    pub values: Vec<Option<f64>>,
    /// The `status` field (`ok`, `open`, `short`, `inaccurate`), when the file has one.
    pub status: Option<String>,
}

/// A whole file, normalised.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The file it was read from (for messages).
    pub path: PathBuf,
    /// Its layout.
    pub format: Format,
    /// Numeric columns (without a mode prefix): rca's own in rca's order, then unknown
    /// numeric ones in header order.
    pub columns: Vec<String>,
    /// Groups in order of first appearance.
    pub groups: Vec<Group>,
    /// Records in file order (wide: modes of a line in header order).
    pub records: Vec<Record>,
}

/// What one header column is.
#[derive(Clone, Debug)]
enum Role {
    Timestep,
    Time,
    Mode,
    Parameter,
    Value,
    /// `status` of the mode (index into the wide modes, 0 otherwise).
    Status(usize),
    /// Ignored text.
    Text,
    /// A numeric column: slot in the table's columns, wide mode index (`None`: applies to
    /// every mode of the line), and whether a malformed value is an error.
    Numeric {
        slot: usize,
        mode: Option<usize>,
        strict: bool,
    },
}

impl Table {
    /// Read and parse `path`.
    pub fn read(path: &Path) -> Result<Table, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Table::parse(path, &text)
    }

    /// Parse the text of a CSV; `path` is only used in messages.
    pub fn parse(path: &Path, text: &str) -> Result<Table, ReportError> {
        let mut lines = numbered_lines(text);
        let header_err = |message: String| ReportError::Header {
            path: path.to_path_buf(),
            message,
        };
        let (_, header) = lines
            .next()
            .ok_or_else(|| header_err("empty file".to_string()))?;
        let names = split_line(header);
        let layout = Layout::new(&names).map_err(header_err)?;
        let mut groups = Groups::default();
        let mut records = Vec::new();
        let mut is_text = vec![false; layout.columns.len()];
        for (line, text) in lines {
            let row = Row::parse(path, &names, &layout, line, text, &mut is_text)?;
            row.into_records(&layout.modes, &mut groups, &mut records);
        }
        let mut table = Table {
            path: path.to_path_buf(),
            format: layout.format,
            columns: layout.columns,
            groups: groups.list,
            records,
        };
        table.drop_columns(&is_text);
        Ok(table)
    }

    /// Remove the columns whose `drop` entry is true (unknown columns holding text).
    fn drop_columns(&mut self, drop: &[bool]) {
        if !drop.contains(&true) {
            return;
        }
        let keep = |i: &usize| !drop[*i];
        self.columns = (0..self.columns.len())
            .filter(keep)
            .map(|i| self.columns[i].clone())
            .collect();
        for r in &mut self.records {
            r.values = (0..r.values.len())
                .filter(keep)
                .map(|i| r.values[i])
                .collect();
        }
    }

    /// Index of a numeric column.
    pub fn column(&self, name: &str) -> Result<usize, ReportError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| ReportError::NoColumn {
                path: self.path.clone(),
                column: name.to_string(),
                available: self.columns.join(", "),
            })
    }

    /// Whether any record has a `time_s` value.
    pub fn has_time(&self) -> bool {
        self.records.iter().any(|r| r.time_s.is_some())
    }

    /// Names of the key columns this format has, in output order.
    pub fn key_columns(&self) -> &'static [&'static str] {
        match self.format {
            Format::Single => &[],
            Format::Wide | Format::Long => &[schema::MODE],
            Format::Sweep => schema::KEY_COLUMNS,
        }
    }
}

/// A number as rca writes it (`1.5e-5`, `inf`, `nan`); `None` if it is not one.
fn parse_number(s: &str) -> Option<f64> {
    s.parse::<f64>().ok()
}

/// A numeric field's value: NaN when empty; `None` when it is not a number and `strict`
/// (one of rca's columns), else NaN with `is_text` set (an unknown column holding text).
fn numeric_field(field: &str, strict: bool, is_text: &mut bool) -> Option<f64> {
    if field.is_empty() {
        return Some(f64::NAN);
    }
    match parse_number(field) {
        Some(v) => Some(v),
        None if strict => None,
        None => {
            *is_text = true;
            Some(f64::NAN)
        }
    }
}

/// The groups of a table being read, with their index by key.
#[derive(Default)]
struct Groups {
    /// In order of first appearance.
    list: Vec<Group>,
    index: HashMap<GroupKey, usize>,
}

impl Groups {
    /// Index of the group of `key`, added with the numeric `value` on first appearance.
    fn index_of(&mut self, key: GroupKey, value: Option<f64>) -> usize {
        *self.index.entry(key.clone()).or_insert_with(|| {
            self.list.push(Group { key, value });
            self.list.len() - 1
        })
    }
}

/// One data line, before it is split into records (one per wide mode, else one).
struct Row {
    /// 1-based line of the file.
    line: usize,
    timestep: u64,
    time_s: Option<f64>,
    /// Parameter, value and `mode` column; a wide file's modes are added per record.
    key: GroupKey,
    /// `key.value` as a number.
    value: Option<f64>,
    /// Per record: one entry per table column.
    values: Vec<Vec<Option<f64>>>,
    /// Per record: the `status` field.
    status: Vec<Option<String>>,
}

impl Row {
    /// Parse data line `line`, `text`, of a file whose header is `names` with `layout`. A
    /// malformed timestep, time, value or value of one of rca's columns is an error naming
    /// line and column; text in an unknown numeric column marks it in `is_text`.
    fn parse(
        path: &Path,
        names: &[String],
        layout: &Layout,
        line: usize,
        text: &str,
        is_text: &mut [bool],
    ) -> Result<Row, ReportError> {
        let fields = split_line(text);
        if fields.len() != names.len() {
            return Err(ReportError::FieldCount {
                path: path.to_path_buf(),
                line,
                found: fields.len(),
                expected: names.len(),
            });
        }
        let bad = |col: usize, expected: &'static str| ReportError::Number {
            path: path.to_path_buf(),
            line,
            column: col + 1,
            name: names[col].clone(),
            value: fields[col].clone(),
            expected,
        };
        let n_rec = layout.modes.len().max(1);
        // `Layout::new` guarantees a timestep column, so the 0 never stays.
        let mut row = Row {
            line,
            timestep: 0,
            time_s: None,
            key: GroupKey {
                parameter: None,
                value: None,
                mode: None,
            },
            value: None,
            values: vec![vec![None; layout.columns.len()]; n_rec],
            status: vec![None; n_rec],
        };
        for (col, (role, field)) in layout.roles.iter().zip(&fields).enumerate() {
            let field = field.trim();
            match role {
                Role::Timestep => {
                    row.timestep = field
                        .parse::<u64>()
                        .map_err(|_| bad(col, "non-negative integer"))?
                }
                Role::Time if field.is_empty() => {}
                Role::Time => row.time_s = Some(parse_number(field).ok_or(bad(col, "number"))?),
                Role::Mode => row.key.mode = Some(field.to_string()),
                Role::Parameter => row.key.parameter = Some(field.to_string()),
                Role::Value => {
                    row.value = Some(parse_number(field).ok_or(bad(col, "number"))?);
                    row.key.value = Some(field.to_string());
                }
                Role::Status(m) => row.status[*m] = Some(field.to_string()),
                Role::Text => {}
                Role::Numeric { slot, mode, strict } => {
                    let v = numeric_field(field, *strict, &mut is_text[*slot])
                        .ok_or_else(|| bad(col, "number"))?;
                    match mode {
                        Some(m) => row.values[*m][*slot] = Some(v),
                        None => row.values.iter_mut().for_each(|r| r[*slot] = Some(v)),
                    }
                }
            }
        }
        Ok(row)
    }

    /// Append the row's records to `records` (wide: one per mode of `modes`, in header
    /// order), each in its group of `groups`.
    fn into_records(self, modes: &[String], groups: &mut Groups, records: &mut Vec<Record>) {
        for (m, (values, status)) in self.values.into_iter().zip(self.status).enumerate() {
            let mut key = self.key.clone();
            if let Some(mode) = modes.get(m) {
                key.mode = Some(mode.clone());
            }
            records.push(Record {
                line: self.line,
                timestep: self.timestep,
                time_s: self.time_s,
                group: groups.index_of(key, self.value),
                values,
                status,
            });
        }
    }
}

/// The roles of a header's columns.
struct Layout {
    format: Format,
    roles: Vec<Role>,
    /// Wide only: the modes in header order.
    modes: Vec<String>,
    /// The numeric columns (table slots), canonical order.
    columns: Vec<String>,
}

impl Layout {
    fn new(names: &[String]) -> Result<Layout, String> {
        let mut seen = std::collections::HashSet::new();
        for n in names {
            if !seen.insert(n.as_str()) {
                return Err(format!("column {n:?} appears twice"));
            }
        }
        let has = |n: &str| names.iter().any(|c| c == n);
        for required in [schema::TIMESTEP, schema::TIME] {
            if !has(required) {
                return Err(format!(
                    "no {required} column; expected a CSV written by rca process or rca sweep (header {:?})",
                    names.join(",")
                ));
            }
        }
        let wide = names.iter().any(|n| n.contains('/'));
        let format = if has(schema::PARAMETER) || has(schema::VALUE) {
            for k in [schema::PARAMETER, schema::VALUE] {
                if !has(k) {
                    return Err(format!("sweep header without a {k} column"));
                }
            }
            if !has(schema::MODE) && !wide {
                return Err("sweep header without a mode column or mode/column names".to_string());
            }
            Format::Sweep
        } else if has(schema::MODE) {
            Format::Long
        } else if wide {
            Format::Wide
        } else {
            Format::Single
        };
        if wide && has(schema::MODE) {
            return Err("both a mode column and mode/column names".to_string());
        }
        // Columns as (mode, base name).
        let split: Vec<(Option<&str>, &str)> = names
            .iter()
            .map(|n| match n.rsplit_once('/') {
                Some((m, c)) => (Some(m), c),
                None => (None, n.as_str()),
            })
            .collect();
        let mut modes: Vec<String> = Vec::new();
        for (m, _) in &split {
            if let Some(m) = m
                && !modes.iter().any(|x| x == m)
            {
                modes.push(m.to_string());
            }
        }
        // Numeric slots: rca's known columns first, in rca's order, then unknown ones.
        let is_text = |c: &str| schema::kind_of(c) == Some(schema::Kind::Text);
        let known = schema::numeric_columns();
        let mut columns: Vec<String> = known
            .iter()
            .filter(|k| split.iter().any(|(_, c)| c == *k))
            .map(|k| k.to_string())
            .collect();
        for (m, c) in &split {
            let keyword = m.is_none() && schema::is_key(c) || is_text(c);
            if !keyword && !columns.iter().any(|x| x == c) {
                columns.push(c.to_string());
            }
        }
        let roles = split
            .iter()
            .map(|(m, c)| {
                let mode = m.map(|m| modes.iter().position(|x| x == m).unwrap_or_default());
                match (mode, *c) {
                    (None, schema::TIMESTEP) => Role::Timestep,
                    (None, schema::TIME) => Role::Time,
                    (None, schema::MODE) => Role::Mode,
                    (None, schema::PARAMETER) => Role::Parameter,
                    (None, schema::VALUE) => Role::Value,
                    (m, schema::STATUS) => Role::Status(m.unwrap_or_default()),
                    (_, c) if is_text(c) => Role::Text,
                    (mode, c) => Role::Numeric {
                        slot: columns.iter().position(|x| x == c).unwrap_or_default(),
                        mode,
                        strict: known.contains(&c),
                    },
                }
            })
            .collect();
        Ok(Layout {
            format,
            roles,
            modes,
            columns,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Table, ReportError> {
        Table::parse(Path::new("t.csv"), text)
    }

    const SINGLE: &str = "timestep,time_s,resistance_ohm,resistance_full_ohm,connected,n_particles,n_conductive,n_contacts,n_cathode,n_anode,n_network,n_deep,current_imbalance,residual,status,solver,error_estimate\n\
        100,1.0,0.5,0.25,true,800,477,518,28,46,131,0,0.0,1e-33,ok,cholesky,1.1e-16\n\
        200,2.0,inf,inf,false,800,477,518,0,46,0,0,,,open,,\n";

    #[test]
    fn single_format() {
        let t = parse(SINGLE).expect("parses");
        assert_eq!(t.format, Format::Single);
        assert_eq!(t.groups.len(), 1);
        assert_eq!(t.records.len(), 2);
        assert_eq!(t.columns[0], "resistance_ohm");
        assert_eq!(t.records[0].values[0], Some(0.5));
        assert_eq!(t.records[1].values[0], Some(f64::INFINITY));
        assert!(t.records[1].values[t.column("residual").expect("col")].is_some_and(f64::is_nan));
        assert_eq!(t.records[1].status.as_deref(), Some("open"));
        assert_eq!(t.records[1].line, 3);
        assert!(!t.columns.iter().any(|c| c == "connected" || c == "status"));
    }

    #[test]
    fn wide_format_one_record_per_mode_with_common_columns() {
        let text = "timestep,time_s,n_particles,n_conductive,n_contacts,a:b/resistance_ohm,a:b/status,c:d/resistance_ohm,c:d/status\n\
            10,,5,4,3,1.5,ok,2.5,ok\n";
        let t = parse(text).expect("parses");
        assert_eq!(t.format, Format::Wide);
        assert_eq!(t.records.len(), 2);
        assert_eq!(t.groups[1].key.mode.as_deref(), Some("c:d"));
        assert_eq!(
            t.columns,
            [
                "resistance_ohm",
                "n_particles",
                "n_conductive",
                "n_contacts"
            ]
        );
        assert_eq!(
            t.records[1].values,
            [Some(2.5), Some(5.0), Some(4.0), Some(3.0)]
        );
        assert_eq!(t.records[0].time_s, None);
    }

    #[test]
    fn wide_sweep_takes_modes_from_prefixes() {
        let text = "timestep,time_s,parameter,value,n_particles,a:b/resistance_ohm,a:b/status,c:d/resistance_ohm,c:d/status\n\
            10,1.0,k,100.0,5,1.5,ok,2.5,ok\n10,1.0,k,1000.0,5,1.0,ok,,error\n";
        let t = parse(text).expect("parses");
        assert_eq!(t.format, Format::Sweep);
        assert_eq!(t.groups.len(), 4);
        let g = &t.groups[3];
        assert_eq!(
            (
                g.key.parameter.as_deref(),
                g.key.value.as_deref(),
                g.key.mode.as_deref(),
                g.value
            ),
            (Some("k"), Some("1000.0"), Some("c:d"), Some(1000.0))
        );
        assert_eq!(t.records[3].status.as_deref(), Some("error"));
    }

    #[test]
    fn unknown_columns_numeric_or_ignored() {
        let text =
            "timestep,time_s,resistance_ohm,new_ratio,new_note\n1,0.1,2,0.5,hello\n2,0.2,3,,x\n";
        let t = parse(text).expect("parses");
        assert_eq!(t.columns, ["resistance_ohm", "new_ratio"]);
        assert_eq!(t.records[0].values, [Some(2.0), Some(0.5)]);
    }

    #[test]
    fn malformed_number_names_line_and_column() {
        let text = "timestep,time_s,resistance_ohm\n1,0.1,2\n\n2,0.2,2.x\n";
        let e = parse(text).expect_err("must fail").to_string();
        assert_eq!(
            e,
            "t.csv: line 4, column 3 (resistance_ohm): \"2.x\" is not a number"
        );
        let e = parse("timestep,time_s\n-1,0\n")
            .expect_err("must fail")
            .to_string();
        assert!(e.contains("line 2, column 1 (timestep)"), "{e}");
        let e = parse("timestep,time_s\n1\n")
            .expect_err("must fail")
            .to_string();
        assert!(e.contains("line 2: 1 fields, the header has 2"), "{e}");
    }

    #[test]
    fn bad_headers() {
        for (text, want) in [
            ("", "empty file"),
            ("a,b\n", "no timestep column"),
            ("timestep,time_s,x,x\n", "appears twice"),
            ("timestep,time_s,parameter,mode\n", "without a value column"),
            ("timestep,time_s,parameter,value\n", "without a mode column"),
            ("timestep,time_s,mode,a:b/x\n", "both a mode column"),
        ] {
            let e = parse(text).expect_err(text).to_string();
            assert!(e.contains(want), "{e}");
        }
    }
}
