//! Readers for the files LIGGGHTS writes: `dump custom` of atoms and `dump local` of
//! `compute pair/gran/local` and `compute wall/gran/local`, and the VTK particle files of
//! `dump custom/vtk`, `atom/vtk` and `custom/vtm` (legacy and XML; see `vtk`).
//!
//! Architecture invariant: this crate knows the LIGGGHTS output formats and nothing else — no
//! scene, no physics, no graphs. Frames are streamed ([`FrameReader`] yields one raw frame at a
//! time, gzip read transparently) and parsed independently ([`parse_atoms`], [`parse_pairs`],
//! [`parse_walls`]) so that callers can parse frames in parallel. Only the columns a caller asks
//! for are converted to numbers.

mod error;
mod header;
mod layout;
mod number;
mod parse;
mod reader;
mod series;
mod vtk;

pub use error::DumpError;
pub use header::{BoxBounds, DumpKind, Header};
pub use layout::{
    DEFAULT_PAIR_KEYWORDS, DEFAULT_WALL_KEYWORDS, LayoutError, LocalLayout, LocalSource,
};
pub use parse::{
    AtomColumns, AtomFrame, IdIndex, PairFrame, WallFrame, parse_atoms, parse_pairs, parse_walls,
};
pub use reader::{FrameFormat, FrameReader, RawFrame};
pub use series::{DumpSeries, precision_note, sniff_header, sniff_kind};
