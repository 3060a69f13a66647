#!/usr/bin/env python3
"""rca_peer: the papers' post-processor in Python, as a peer for rca's benchmarks.

    python3 rca_peer.py DUMPS --cathode NAME --anode NAME [--scene FILE] [-o FILE] [--timings]

Computes the electrical resistance of a DEM burden between two surfaces for every
timestep of a LIGGGHTS run, in the way Reynolds et al. (2021) and Baumgartner,
Reynolds & Akdogan describe it: contacts from the DEM (or from positions), insulators
pruned, Young's-modulus correction of the overlaps, eq. 14 per contact, a NetworkX graph
for connectivity, and the weighted graph Laplacian solved with SciPy for the free nodes
with the cathode at 1 V and the anode at 0 V.

It reads the same `scene.toml` as rca (docs/scene.md) and writes the same CSV columns
(docs/scene.md, "Output"), so that the two can be compared row by row (compare.py) and
timed side by side. The physics follows docs/model.md §1-4; section numbers below refer
to it. Everything is vectorised with NumPy except what the papers did with NetworkX.
"""

from __future__ import annotations

import argparse
import gzip
import glob
import io
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Iterator, Optional

import networkx as nx
import numpy as np
import pandas as pd
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

CSV_COLUMNS = [
    "timestep", "time_s", "resistance_ohm", "resistance_full_ohm", "connected",
    "n_particles", "n_conductive", "n_contacts", "n_cathode", "n_anode", "n_network",
    "n_deep", "current_imbalance", "residual",
]
TIMING_COLUMNS = ["parse_s", "contacts_s", "graph_s", "solve_s"]


class PeerError(Exception):
    """Any error of the run: printed as `error: …`, exit code 2 (as rca)."""


class TruncatedFrame(PeerError):
    """A frame that stops early (a run still being written): excused on the last frame."""


class ModelError(Exception):
    """Bad geometry in contact `index` of a vectorised formula; the caller names the ids."""

    def __init__(self, index: int, msg: str):
        super().__init__(msg)
        self.index = index


# ---------------------------------------------------------------------------------------
# Scene (docs/scene.md)
# ---------------------------------------------------------------------------------------

@dataclass
class Elastic:
    youngs_modulus: float
    poisson_ratio: float

    def compliance(self) -> float:
        return (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus


@dataclass
class Material:
    name: str
    types: list
    conductivity: Optional[float]
    sim: Optional[Elastic]
    real: Optional[Elastic]


@dataclass
class Surface:
    name: str
    shape: Optional[tuple]  # ("plane", point, unit normal) / ("electrode", ...) / ("cylinder", ...)
    mesh: Optional[int]
    sim: Optional[Elastic]
    real: Optional[Elastic]


@dataclass
class Report:
    length_scale: float = 1.0
    parallel: float = 1.0
    series: float = 1.0


@dataclass
class Scene:
    path: str
    dump: dict
    materials: list
    surfaces: dict
    report: Report
    report_modes: dict
    electrode_contact: str  # "half" | "ideal"
    deep_overlap: str  # "clamp" | "reject"
    contact_mismatch_tolerance: float
    type_material: dict = field(default_factory=dict)

    def report_for(self, cathode: str, anode: str) -> Report:
        return self.report_modes.get((cathode, anode), self.report)

    def surface(self, name: str) -> Surface:
        if name not in self.surfaces:
            names = ", ".join(sorted(self.surfaces)) or "none"
            raise PeerError(f"{self.path}: no surface named {name!r}; the scene defines {names}")
        return self.surfaces[name]


KEYS = {
    "": {"dump", "simulation", "materials", "surfaces", "report", "network"},
    "dump": {"dt", "atoms", "pair_contacts", "pair_keywords", "wall_contacts", "wall_keywords"},
    "simulation": {"youngs_modulus", "poisson_ratio"},
    "material": {"types", "conductivity", "youngs_modulus", "poisson_ratio",
                 "sim_youngs_modulus", "sim_poisson_ratio"},
    "surface": {"plane", "electrode", "cylinder", "mesh", "youngs_modulus", "poisson_ratio",
                "sim_youngs_modulus", "sim_poisson_ratio"},
    "plane": {"point", "normal"},
    "electrode": {"axis", "tip_z", "radius"},
    "cylinder": {"axis", "radius"},
    "report": {"length_scale", "parallel", "series", "modes"},
    "mode": {"length_scale", "parallel", "series"},
    "network": {"electrode_contact", "deep_overlap", "contact_mismatch_tolerance"},
}


def _check_keys(path, table, kind, d):
    if not isinstance(d, dict):
        raise PeerError(f"{path}: {table or 'the file'} must be a table")
    unknown = sorted(set(d) - KEYS[kind])
    if unknown:
        raise PeerError(f"{path}: unknown field `{unknown[0]}` in [{table}], expected one of "
                        + ", ".join(f"`{k}`" for k in sorted(KEYS[kind])))


def _num(path, key, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise PeerError(f"{path}: {key} must be a number, got {v!r}")
    return float(v)


def _positive(path, key, v):
    v = _num(path, key, v)
    if not (math.isfinite(v) and v > 0.0):
        raise PeerError(f"{path}: {key} must be a positive number, got {v}")
    return v


def _poisson(path, key, v):
    v = _num(path, key, v)
    if not (math.isfinite(v) and -1.0 < v < 0.5):
        raise PeerError(f"{path}: {key} must be in (-1, 0.5), got {v}")
    return v


def _elastic(path, table, sim_global, t):
    """(DEM moduli, real moduli) of a material or surface table (docs/scene.md, Young's
    modulus correction)."""
    sim_y = t.get("sim_youngs_modulus", sim_global.get("youngs_modulus"))
    sim_nu = t.get("sim_poisson_ratio", sim_global.get("poisson_ratio"))
    if sim_y is not None and sim_nu is not None:
        sim = Elastic(_positive(path, f"{table}: DEM youngs_modulus", sim_y),
                      _poisson(path, f"{table}: DEM poisson_ratio", sim_nu))
    elif sim_y is not None:
        raise PeerError(f"{path}: {table}: the DEM's youngs_modulus is known but not its "
                        f"poisson_ratio; set [simulation] poisson_ratio or {table}.sim_poisson_ratio")
    elif sim_nu is not None:
        raise PeerError(f"{path}: {table}: the DEM's poisson_ratio is given without its "
                        f"youngs_modulus; set [simulation] youngs_modulus or {table}.sim_youngs_modulus")
    else:
        sim = None
    y, nu = t.get("youngs_modulus"), t.get("poisson_ratio")
    if y is None and nu is None:
        return sim, None
    if sim is None:
        raise PeerError(f"{path}: {table}: real moduli need the DEM's moduli too: set "
                        "[simulation] youngs_modulus and poisson_ratio")
    real = Elastic(_positive(path, f"{table}.youngs_modulus", sim.youngs_modulus if y is None else y),
                   _poisson(path, f"{table}.poisson_ratio", sim.poisson_ratio if nu is None else nu))
    return sim, real


def _vec(path, key, v, n):
    if not (isinstance(v, list) and len(v) == n):
        raise PeerError(f"{path}: {key} must be an array of {n} numbers")
    out = [_num(path, key, x) for x in v]
    if not all(math.isfinite(x) for x in out):
        raise PeerError(f"{path}: {key} must be finite")
    return out


def _globs(path, key, v):
    if not (isinstance(v, list) and all(isinstance(s, str) for s in v)):
        raise PeerError(f"{path}: {key} must be an array of strings")
    return v


def load_scene(path: str) -> Scene:
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        raise PeerError(f"{path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise PeerError(f"{path}: TOML parse error: {e}") from None
    _check_keys(path, "", "", raw)
    dump = raw.get("dump", {})
    _check_keys(path, "dump", "dump", dump)
    dump = dict(dump)
    if "dt" in dump:
        dump["dt"] = _positive(path, "dump.dt", dump["dt"])
    for k in ("atoms", "pair_contacts", "pair_keywords", "wall_contacts", "wall_keywords"):
        if k in dump:
            dump[k] = _globs(path, f"dump.{k}", dump[k])
    for name in ("pair", "wall"):
        if f"{name}_keywords" in dump and f"{name}_contacts" not in dump:
            raise PeerError(f"{path}: dump.{name}_keywords is given but dump.{name}_contacts is not; "
                            f"name the {name} contact dump files or remove the keywords")
    simulation = raw.get("simulation", {})
    _check_keys(path, "simulation", "simulation", simulation)

    materials, type_material = [], {}
    for name in sorted(raw.get("materials", {})):  # rca keeps them in name order
        m = raw["materials"][name]
        table = f"materials.{name}"
        _check_keys(path, table, "material", m)
        types = m.get("types")
        if not isinstance(types, list) or any(isinstance(t, bool) or not isinstance(t, int) or t < 0
                                               for t in types):
            raise PeerError(f"{path}: {table}.types must be an array of non-negative integers")
        if not types:
            raise PeerError(f"{path}: {table}.types is empty; list the LIGGGHTS atom types of this material")
        for t in types:
            if t in type_material:
                raise PeerError(f"{path}: atom type {t} is in both materials."
                                f"{materials[type_material[t]].name} and {table}")
            type_material[t] = len(materials)
        cond = m.get("conductivity")
        if cond is not None:
            cond = _positive(path, f"{table}.conductivity", cond)
        sim, real = _elastic(path, table, simulation, m)
        materials.append(Material(name, types, cond, sim, real))

    surfaces = {}
    for name, s in raw.get("surfaces", {}).items():
        table = f"surfaces.{name}"
        _check_keys(path, table, "surface", s)
        shapes = [k for k in ("plane", "electrode", "cylinder") if k in s]
        if len(shapes) > 1:
            raise PeerError(f"{path}: {table} has {len(shapes)} shapes; give one of plane, electrode, cylinder")
        mesh = s.get("mesh")
        if mesh is not None and (isinstance(mesh, bool) or not isinstance(mesh, int) or mesh < 0):
            raise PeerError(f"{path}: {table}.mesh must be a non-negative integer")
        if not shapes and mesh is None:
            raise PeerError(f"{path}: {table} needs a shape (plane, electrode or cylinder) or a mesh index")
        shape = None
        if shapes:
            kind = shapes[0]
            g = s[kind]
            _check_keys(path, f"{table}.{kind}", kind, g)
            if kind == "plane":
                point = _vec(path, f"{table}.plane.point", g.get("point"), 3)
                normal = _vec(path, f"{table}.plane.normal", g.get("normal"), 3)
                n = math.sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2])
                if not (math.isfinite(n) and n > 0.0):
                    raise PeerError(f"{path}: {table}.plane needs a finite point and a non-zero normal")
                shape = ("plane", point, [c / n for c in normal])
            elif kind == "electrode":
                axis = _vec(path, f"{table}.electrode.axis", g.get("axis"), 2)
                tip_z = _vec(path, f"{table}.electrode.tip_z", [g.get("tip_z")], 1)[0]
                radius = _positive(path, f"{table}.electrode.radius", g.get("radius"))
                shape = ("electrode", axis, tip_z, radius)
            else:
                axis = _vec(path, f"{table}.cylinder.axis", g.get("axis"), 2)
                radius = _positive(path, f"{table}.cylinder.radius", g.get("radius"))
                shape = ("cylinder", axis, radius)
        sim, real = _elastic(path, table, simulation, s)
        surfaces[name] = Surface(name, shape, mesh, sim, real)
    meshes = {}
    for s in surfaces.values():
        if s.mesh is not None:
            if s.mesh in meshes:
                raise PeerError(f"{path}: mesh {s.mesh} is claimed by both surfaces.{meshes[s.mesh]} "
                                f"and surfaces.{s.name}")
            meshes[s.mesh] = s.name
    if "wall_contacts" not in dump:
        for s in surfaces.values():
            if s.shape is None:
                raise PeerError(f"{path}: surfaces.{s.name} is given only by a mesh index, so it needs "
                                "the wall contact dump: set dump.wall_contacts (or give the surface a shape)")

    rep = raw.get("report", {})
    _check_keys(path, "report", "report", rep)
    report = Report(*(_positive(path, f"report.{k}", rep.get(k, 1.0))
                      for k in ("length_scale", "parallel", "series")))
    modes = {}
    for key, m in rep.get("modes", {}).items():
        _check_keys(path, f"report.modes.{key!r}", "mode", m)
        c, sep, a = key.partition(":")
        if not sep:
            raise PeerError(f"{path}: report.modes.{key!r}: name a mode as \"CATHODE:ANODE\", e.g. \"electrode:base\"")
        for s in (c, a):
            if s not in surfaces:
                raise PeerError(f"{path}: report.modes.{key!r}: no surface named {s!r}")
        modes[(c, a)] = Report(*(_positive(path, f"report.modes.{key!r}.{k}", m.get(k, getattr(report, k)))
                                 for k in ("length_scale", "parallel", "series")))

    net = raw.get("network", {})
    _check_keys(path, "network", "network", net)
    ec = net.get("electrode_contact", "half")
    if ec not in ("half", "half_term", "ideal"):
        raise PeerError(f"{path}: network.electrode_contact = {ec!r}; expected \"half\" or \"ideal\"")
    deep = net.get("deep_overlap", "clamp")
    if deep not in ("clamp", "reject"):
        raise PeerError(f"{path}: network.deep_overlap = {deep!r}; expected \"clamp\" or \"reject\"")
    tol = _positive(path, "network.contact_mismatch_tolerance", net.get("contact_mismatch_tolerance", 1e-3))
    return Scene(path, dump, materials, surfaces, report, modes,
                 "ideal" if ec == "ideal" else "half", deep, tol, type_material)


# Young's modulus correction (§2): δ_true = δ_DEM · (Y*_DEM / Y*_real)^(2/3), Y* pairwise.

def correction_factor(sim_a, sim_b, real_a, real_b) -> float:
    if sim_a is None or sim_b is None:
        return 1.0  # a body without DEM moduli: the contact is not corrected
    real_a = real_a or sim_a
    real_b = real_b or sim_b
    y_sim = 1.0 / (sim_a.compliance() + sim_b.compliance())
    y_real = 1.0 / (real_a.compliance() + real_b.compliance())
    ratio = y_sim / y_real
    return 1.0 if ratio == 1.0 else ratio ** (2.0 / 3.0)


# ---------------------------------------------------------------------------------------
# Local dump column layout (crates/rca-dump/src/layout.rs; docs/liggghts.md §2b-c)
# ---------------------------------------------------------------------------------------

# LIGGGHTS 3.8 writes the columns in this fixed order whatever order the keywords are given in.
LOCAL_ORDER = [("pos", 6), ("vel", 6), ("id", 3), ("force", 3), ("force_normal", 3),
               ("force_tangential", 3), ("torque", 3), ("torque_normal", 3),
               ("torque_tangential", 3), ("history", 3), ("contactArea", 1), ("delta", 1),
               ("contactPoint", 3), ("ms_id", 2), ("heatFlux", 1)]
DEFAULT_KEYWORDS = ["pos", "vel", "id", "force", "torque", "history", "contactArea"]


@dataclass
class LocalLayout:
    source: str  # "pair" | "wall"
    width: int
    ids: tuple  # pair: (id_i, id_j); wall: (mesh id, particle id)
    delta: Optional[int]
    pos: Optional[int]  # pair: centre of i (j at +3); wall: particle centre (contact point at -3)


def local_layout(source: str, keywords: list) -> LocalLayout:
    names = [n for n, _ in LOCAL_ORDER]
    seen = set()
    for k in keywords:
        if k not in names:
            raise PeerError(f"unknown keyword {k!r}; LIGGGHTS knows {', '.join(names)}")
        if k in seen:
            raise PeerError(f"keyword {k!r} given twice")
        seen.add(k)
    start, col = {}, 0
    for name, width in LOCAL_ORDER:
        if name in seen:
            start[name] = col
            col += width
    if "id" not in start:
        raise PeerError('keyword "id" is required: without it rows cannot be tied to particles')
    i = start["id"]
    ids = (i, i + 1) if source == "pair" else (i, i + 2)
    pos = start.get("pos")
    if pos is not None and source == "wall":
        pos += 3  # the particle centre follows the contact point
    return LocalLayout(source, col, ids, start.get("delta"), pos)


# ---------------------------------------------------------------------------------------
# Reading dumps: files → frames (plain or gzip), frames in timestep order
# ---------------------------------------------------------------------------------------

MARKER = b"ITEM: TIMESTEP"
BLOCK = 1 << 23


def open_dump(path: str):
    """A binary file object, decompressing when the file starts with the gzip magic bytes."""
    try:
        f = open(path, "rb")
    except OSError as e:
        raise PeerError(f"{path}: {e.strerror}") from None
    magic = f.read(2)
    f.seek(0)
    return gzip.GzipFile(fileobj=f, mode="rb") if magic == b"\x1f\x8b" else f


@dataclass
class RawFrame:
    path: str
    first_line: int  # 1-based line of `ITEM: TIMESTEP`
    timestep: int
    text: bytes
    last_in_file: bool


def _quick_timestep(text: bytes) -> Optional[int]:
    lines = text.split(b"\n", 2)
    try:
        return int(lines[1].strip()) if len(lines) > 1 else None
    except ValueError:
        return None


def iter_frames(path: str) -> Iterator[RawFrame]:
    """The frames of one file, one frame in memory at a time: each frame runs from its
    `ITEM: TIMESTEP` to the next one at the start of a line."""
    with open_dump(path) as f:
        buf, line, eof = bytearray(), 1, False

        def fill():
            nonlocal eof
            chunk = f.read(BLOCK)
            eof = not chunk
            buf.extend(chunk)

        while True:
            # Skip blank space between frames and at the end of the file.
            while True:
                k = len(buf) - len(buf.lstrip())
                line += buf.count(b"\n", 0, k)
                del buf[:k]
                if buf or eof:
                    break
                fill()
            if not buf:
                return
            while len(buf) < len(MARKER) and not eof:
                fill()
            if not buf.startswith(MARKER):
                found = bytes(buf.split(b"\n", 1)[0][:80]).decode(errors="replace")
                raise PeerError(f"{path}:{line}: expected `ITEM: TIMESTEP` at the start of a frame, found {found!r}")
            searched = 1
            while True:
                p = buf.find(b"\n" + MARKER, searched)
                if p >= 0:
                    end = p + 1
                    break
                if eof:
                    end = None
                    break
                searched = max(1, len(buf) - len(MARKER))  # a marker may straddle the next block
                fill()
            if end is None:
                text = bytes(buf)
                buf.clear()
            else:
                text = bytes(buf[:end])
                del buf[:end]
            ts = _quick_timestep(text)
            if ts is None:
                raise PeerError(f"{path}:{line + 1}: expected a timestep (integer) after `ITEM: TIMESTEP`")
            yield RawFrame(path, line, ts, text, end is None)
            line += text.count(b"\n")


def first_timestep(path: str) -> Optional[int]:
    with open_dump(path) as f:
        head = f.read(256)
    if not head.strip():
        return None
    lines = [l for l in head.split(b"\n")]
    while lines and not lines[0].strip():
        lines.pop(0)
    if not lines or lines[0].rstrip() != MARKER:
        raise PeerError(f"{path}:1: not a LIGGGHTS dump: expected `ITEM: TIMESTEP`")
    try:
        return int(lines[1].strip())
    except (IndexError, ValueError):
        raise PeerError(f"{path}:2: expected a timestep (integer) after `ITEM: TIMESTEP`") from None


def iter_series(files: list) -> Iterator[tuple]:
    """(frame, is_last_of_series) over several files ordered by their first timestep; the
    timesteps must increase strictly across the whole series."""
    keyed = sorted((t, f) for f in files if (t := first_timestep(f)) is not None)
    frames = (fr for _, f in keyed for fr in iter_frames(f))
    prev = None
    cur = next(frames, None)
    while cur is not None:
        if prev is not None and cur.timestep <= prev.timestep:
            raise PeerError(f"{cur.path}: timestep {cur.timestep}: frame (line {cur.first_line}) does not "
                            f"come after timestep {prev.timestep} of {prev.path}; frames must have "
                            "increasing timesteps across files")
        nxt = next(frames, None)
        yield cur, nxt is None
        prev, cur = cur, nxt


class LocalStream:
    """A local-dump series read in step with the atom frames."""

    def __init__(self, what: str, files: list):
        self.what, self.files = what, files
        self.series = iter_series(files)
        self.ahead: Optional[RawFrame] = None
        self.ended = False

    def take(self, timestep: int) -> Optional[RawFrame]:
        while True:
            if self.ahead is None and not self.ended:
                got = next(self.series, None)
                if got is None:
                    self.ended = True
                else:
                    self.ahead = got[0]
            if self.ahead is None:
                return None
            if self.ahead.timestep < timestep:
                self.ahead = None  # a local frame without an atom frame: skipped
            elif self.ahead.timestep == timestep:
                f, self.ahead = self.ahead, None
                return f
            else:
                return None


# ---------------------------------------------------------------------------------------
# Parsing one frame: the header by hand, the data block with pandas' C reader
# ---------------------------------------------------------------------------------------

@dataclass
class Header:
    timestep: int
    kind: str  # "atoms" | "local"
    n_rows: int
    flags: list
    bounds: list
    triclinic: bool
    columns: list
    data_offset: int
    header_lines: int


def parse_header(raw: RawFrame) -> Header:
    text, pos, n = raw.text, 0, 0

    def next_line(what):
        nonlocal pos, n
        if pos >= len(text):
            raise TruncatedFrame(f"{raw.path}:{raw.first_line + n}: the frame stops before {what}")
        e = text.find(b"\n", pos)
        e = len(text) if e < 0 else e
        l = text[pos:e].rstrip(b"\r")
        pos = e + 1
        n += 1
        return l.decode(errors="replace")

    def bad(expected, got):
        return PeerError(f"{raw.path}:{raw.first_line + n - 1}: expected {expected}, found {got!r}")

    l = next_line("ITEM: TIMESTEP")
    if l.rstrip() != "ITEM: TIMESTEP":
        raise bad("`ITEM: TIMESTEP`", l)
    l = next_line("the timestep")
    if not l.strip().isdigit():
        raise bad("a timestep (integer)", l)
    timestep = int(l)
    l = next_line("ITEM: NUMBER OF …")
    if l.rstrip() == "ITEM: LABEL":
        next_line("the label")
        l = next_line("ITEM: NUMBER OF …")
    if not l.startswith("ITEM: NUMBER OF "):
        raise bad("`ITEM: NUMBER OF ATOMS` or `ITEM: NUMBER OF ENTRIES`", l)
    kind = "atoms" if l[len("ITEM: NUMBER OF "):].strip() == "ATOMS" else "local"
    l = next_line("the number of rows")
    if not l.strip().isdigit():
        raise bad("a row count (integer)", l)
    n_rows = int(l)
    l = next_line("ITEM: BOX BOUNDS")
    if not l.startswith("ITEM: BOX BOUNDS"):
        raise bad("`ITEM: BOX BOUNDS …`", l)
    flags = l[len("ITEM: BOX BOUNDS"):].split()
    triclinic = bool(flags) and flags[0] == "xy"
    if triclinic:
        flags = flags[3:]
    bounds = []
    for _ in range(3):
        l = next_line("box bounds")
        try:
            v = [float(x) for x in l.split()]
        except ValueError:
            raise bad("box bounds `lo hi`", l) from None
        if len(v) != (3 if triclinic else 2):
            raise bad(f"{3 if triclinic else 2} numbers of box bounds", l)
        bounds.append(v[:2])
    l = next_line("ITEM: ATOMS … or ITEM: ENTRIES …")
    words = l.split()
    if len(words) < 2 or words[0] != "ITEM:" or (kind == "atoms" and words[1] != "ATOMS"):
        raise bad("`ITEM: ATOMS` or `ITEM: ENTRIES` followed by column names", l)
    return Header(timestep, kind, n_rows, flags, bounds, triclinic, words[2:], pos, n)


def _diagnose_rows(raw: RawFrame, h: Header, width: int):
    """Slow path, only when the fast reader's shape checks fail: find the first bad row and
    say what is wrong with it, as rca does."""
    data = raw.text[h.data_offset:]
    first = raw.first_line + h.header_lines
    lines = data.split(b"\n")
    for row in range(h.n_rows):
        if row >= len(lines) or (row == len(lines) - 1 and not lines[row]):
            raise TruncatedFrame(f"{raw.path}:{raw.first_line}: timestep {h.timestep}: the frame stops "
                                 f"after {row} of {h.n_rows} rows")
        ntok = len(lines[row].split())
        if ntok != width:
            complete = row < len(lines) - 1
            if not complete and raw.last_in_file:
                raise TruncatedFrame(f"{raw.path}:{raw.first_line}: timestep {h.timestep}: the frame stops "
                                     f"after {row} of {h.n_rows} rows")
            if ntok == 0:
                raise PeerError(f"{raw.path}:{first + row}: blank line where row {row + 1} of {h.n_rows} was expected")
            raise PeerError(f"{raw.path}:{first + row}: expected {width} columns, found {ntok}")
    rest = b"\n".join(lines[h.n_rows:])
    if rest.strip():
        raise PeerError(f"{raw.path}:{first + h.n_rows}: more rows than the {h.n_rows} the header announces")


def read_table(raw: RawFrame, h: Header, width: int) -> np.ndarray:
    """The data block as an (n_rows, width) float64 array (ids < 2^53 are exact)."""
    data = raw.text[h.data_offset:]
    body = data.rstrip()
    if h.n_rows == 0:
        if body:
            _diagnose_rows(raw, h, width)
        return np.empty((0, width))
    # One line per row, no blank line inside: otherwise let the slow path explain.
    if body.count(b"\n") + 1 != h.n_rows:
        _diagnose_rows(raw, h, width)
    try:
        df = pd.read_csv(io.BytesIO(body), sep=r"\s+", header=None, engine="c")
    except (pd.errors.ParserError, ValueError):
        _diagnose_rows(raw, h, width)
        raise
    if df.shape != (h.n_rows, width) or df.isna().to_numpy().any():
        _diagnose_rows(raw, h, width)
    try:
        return df.to_numpy(dtype=np.float64)
    except (ValueError, TypeError):
        # A token that is not a number: find it for the message.
        for c in range(df.shape[1]):
            col = pd.to_numeric(df[c], errors="coerce")
            bad = np.flatnonzero(col.isna().to_numpy())
            if bad.size:
                k = int(bad[0])
                raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines + k}: column {c + 1}: "
                                f"expected a number, found {df.iat[k, c]!r}") from None
        raise


def _ids(raw, h, col: np.ndarray, what: str) -> np.ndarray:
    ok = np.isfinite(col) & (col >= 0) & (col == np.floor(col))
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines + k}: expected {what} "
                        f"(a non-negative integer), found {col[k]}")
    return col.astype(np.int64)


def _finite(raw, h, col: np.ndarray, what: str) -> np.ndarray:
    ok = np.isfinite(col)
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines + k}: expected {what} "
                        f"(a finite number), found {col[k]}")
    return col


@dataclass
class Atoms:
    path: str
    data_line: int
    timestep: int
    flags: list
    bounds: list
    triclinic: bool
    ids: np.ndarray
    types: np.ndarray
    pos: np.ndarray  # (n, 3)
    radius: np.ndarray
    sorter: np.ndarray  # argsort of ids, for id → row lookups

    def rows_of(self, ids: np.ndarray) -> tuple:
        """Row index of each id, and a mask of the ids that are in the frame."""
        if self.ids.size == 0:
            return np.zeros(ids.shape, np.int64), np.zeros(ids.shape, bool)
        k = np.searchsorted(self.ids, ids, sorter=self.sorter)
        k = np.minimum(k, self.ids.size - 1)
        rows = self.sorter[k]
        return rows, self.ids[rows] == ids


def parse_atoms(raw: RawFrame) -> Atoms:
    h = parse_header(raw)
    if h.kind != "atoms":
        raise PeerError(f"{raw.path}:{raw.first_line + 2}: expected a dump custom of atoms "
                        "(`ITEM: NUMBER OF ATOMS`), found a dump local")
    cols = h.columns

    def at(names):
        return next((i for i, c in enumerate(cols) if c in names), None)

    need = {}
    for key, names in (("id", ["id"]), ("type", ["type"]), ("x", ["x", "xu"]), ("y", ["y", "yu"]),
                       ("z", ["z", "zu"])):
        need[key] = at(names)
        if need[key] is None:
            raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines - 1}: the dump has no `{names[0]}` "
                            f"column (columns: {' '.join(cols)}); rca needs id, type, x, y, z and radius")
    rcol, scale = at(["radius"]), 1.0
    if rcol is None:
        rcol, scale = at(["diameter"]), 0.5
    if rcol is None:
        raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines - 1}: the dump has no `radius` "
                        f"(or `diameter`) column (columns: {' '.join(cols)})")
    t = read_table(raw, h, len(cols))
    ids = _ids(raw, h, t[:, need["id"]], "a particle id")
    types = _ids(raw, h, t[:, need["type"]], "an atom type")
    pos = np.column_stack([_finite(raw, h, t[:, need[a]], a) for a in "xyz"])
    radius = _finite(raw, h, t[:, rcol], "the radius") * scale
    data_line = raw.first_line + h.header_lines
    if (radius <= 0).any():
        k = int(np.flatnonzero(radius <= 0)[0])
        raise PeerError(f"{raw.path}:{data_line + k}: particle {ids[k]} has radius {radius[k]} m; radii must be positive")
    sorter = np.argsort(ids, kind="stable")
    dup = np.flatnonzero(np.diff(ids[sorter]) == 0)
    if dup.size:
        a, b = sorted((int(sorter[dup[0]]), int(sorter[dup[0] + 1])))
        raise PeerError(f"{raw.path}:{data_line + b}: duplicate particle id {ids[a]} (first on line {data_line + a})")
    return Atoms(raw.path, data_line, h.timestep, h.flags, h.bounds, h.triclinic, ids, types,
                 pos, radius, sorter)


@dataclass
class Local:
    path: str
    data_line: int
    id_a: np.ndarray  # pair: id_i; wall: mesh id
    id_b: np.ndarray  # pair: id_j; wall: particle id
    delta: Optional[np.ndarray]
    pos: Optional[np.ndarray]  # (n, 6)


def parse_local(raw: RawFrame, layout: LocalLayout, want_pos: bool) -> Local:
    h = parse_header(raw)
    if h.kind != "local":
        raise PeerError(f"{raw.path}:{raw.first_line + 2}: expected a dump local "
                        "(`ITEM: NUMBER OF ENTRIES`), found a dump custom of atoms")
    if len(h.columns) != layout.width:
        what = "pair_keywords" if layout.source == "pair" else "wall_keywords"
        raise PeerError(f"{raw.path}:{raw.first_line + h.header_lines - 1}: the dump has {len(h.columns)} "
                        f"columns but the scene's {what} give {layout.width}; list the keywords the "
                        "deck passed to the compute")
    t = read_table(raw, h, layout.width)
    a = _ids(raw, h, t[:, layout.ids[0]], "an id")
    b = _ids(raw, h, t[:, layout.ids[1]], "an id")
    delta = None if layout.delta is None else _finite(raw, h, t[:, layout.delta], "delta")
    pos = None
    if want_pos and layout.pos is not None:
        base = layout.pos - 3 if layout.source == "wall" else layout.pos
        pos = np.column_stack([_finite(raw, h, t[:, base + k], "a position") for k in range(6)])
    return Local(raw.path, raw.first_line + h.header_lines, a, b, delta, pos)


# ---------------------------------------------------------------------------------------
# Contact resistance (§1, eq. 14, cancellation-free) and the electrode half-term (§3.5)
# ---------------------------------------------------------------------------------------

def artanh_one_minus(u: np.ndarray) -> np.ndarray:
    """artanh(1 − u) for 0 < u < 2 without forming 1 − u where it would cancel."""
    with np.errstate(divide="ignore", invalid="ignore"):
        small = 0.5 * np.log((2.0 - u) / u)
        large = 0.5 * np.log1p(2.0 * (1.0 - u) / u)  # 1 − u exact (Sterbenz) for u ≥ 0.5
    return np.where(u < 0.5, small, large)


def pair_resistance(ri, rj, si, sj, delta, policy: str):
    """Ω of each touching pair (eq. 14) and a deep-overlap flag; delta > 0 (corrected)."""
    r_ij = (ri + rj) - delta
    if (r_ij <= 0).any() or np.isnan(r_ij).any():
        k = int(np.flatnonzero(~(r_ij > 0))[0])
        raise ModelError(k, f"coincident centres: centre distance {r_ij[k]} m")
    # s = r − d on each side: s_i = δ (r_ij + r_j − r_i) / (2 r_ij), an exact identity.
    s_i = delta * ((r_ij + rj) - ri) / (2.0 * r_ij)
    s_j = delta * ((r_ij + ri) - rj) / (2.0 * r_ij)
    deep_i = s_i >= ri
    deep_j = s_j >= rj
    deep = deep_i | deep_j
    with np.errstate(divide="ignore", invalid="ignore"):
        ohm = (artanh_one_minus(s_i / ri) / (math.pi * si * ri)
               + artanh_one_minus(s_j / rj) / (math.pi * sj * rj))
    if deep.any():
        if policy == "reject":
            k = int(np.flatnonzero(deep)[0])
            d_over_r = 1.0 - s_i[k] / ri[k] if deep_i[k] else 1.0 - s_j[k] / rj[k]
            raise ModelError(k, "deep overlap: the contact plane is at or behind a particle "
                             f"centre (d/r = {d_over_r})")
        # Clamp: the contact plane moves to the centre of the deep sphere; the other's
        # half-term is evaluated at d = r_ij.
        r_o = np.where(deep_i, rj, ri)
        s_o = np.where(deep_i, sj, si)
        with np.errstate(divide="ignore", invalid="ignore"):
            half = 0.5 * np.log((r_o + r_ij) / (r_o - r_ij)) / (math.pi * s_o * r_o)
        ohm = np.where(deep, half, ohm)
    return ohm, deep


def wall_half_resistance(r, sigma, delta, policy: str):
    """Half-term artanh(d/r)/(π σ r) with d = r − δ (δ > 0, corrected); deep (δ ≥ r) gives an
    ideal contact (Ω = 0) under clamp."""
    deep = delta >= r
    if deep.any() and policy == "reject":
        k = int(np.flatnonzero(deep)[0])
        raise ModelError(k, "deep overlap: the contact plane is at or behind a particle centre "
                         f"(d/r = {1.0 - delta[k] / r[k]})")
    with np.errstate(divide="ignore", invalid="ignore"):
        ohm = artanh_one_minus(delta / r) / (math.pi * sigma * r)
    return np.where(deep, 0.0, ohm), deep


def surface_distance(shape: tuple, pos: np.ndarray) -> np.ndarray:
    """Signed distance from centres to a surface, positive on the burden side."""
    x, y, z = pos[:, 0], pos[:, 1], pos[:, 2]
    if shape[0] == "plane":
        _, p, n = shape
        return (x - p[0]) * n[0] + (y - p[1]) * n[1] + (z - p[2]) * n[2]
    if shape[0] == "electrode":
        _, axis, tip_z, radius = shape
        c = tip_z + radius
        rho = np.hypot(x - axis[0], y - axis[1])
        return np.where(z >= c, rho - radius, np.hypot(rho, z - c) - radius)
    _, axis, radius = shape
    return radius - np.hypot(x - axis[0], y - axis[1])


# ---------------------------------------------------------------------------------------
# One frame
# ---------------------------------------------------------------------------------------

@dataclass
class Config:
    scene: Scene
    cathode: Surface
    anode: Surface
    pair_layout: Optional[LocalLayout]
    wall_layout: Optional[LocalLayout]
    report: Report
    factor: np.ndarray  # material × material overlap correction
    rca_count: bool = True  # n_network as rca counts it (else: this peer's unknowns)


def frame_error(atoms: Atoms, msg: str) -> PeerError:
    return PeerError(f"{atoms.path}: timestep {atoms.timestep}: {msg}")


def pair_contacts(cfg: Config, atoms: Atoms, sigma: np.ndarray, conductive: np.ndarray,
                  pairs: Optional[Local]):
    """Conductive–conductive contacts (rows i < j) and their DEM overlaps."""
    periodic = [f.startswith("p") for f in atoms.flags[:3]]
    if atoms.triclinic and any(periodic):
        raise frame_error(atoms, "triclinic periodic boxes are not supported")
    if pairs is None:
        if any(periodic):
            raise frame_error(atoms, f"the box is periodic ({' '.join(atoms.flags)}); the geometric "
                              "contact search does not wrap around periodic boundaries, so name the "
                              "pair contact dump in [dump] pair_contacts")
        return geometric_pairs(atoms, conductive)
    where = lambda k: f"{pairs.path}:{pairs.data_line + k}"
    same = np.flatnonzero(pairs.id_a == pairs.id_b)
    if same.size:
        k = int(same[0])
        raise frame_error(atoms, f"pair contact at {where(k)} joins particle {pairs.id_a[k]} to itself")
    a, ok_a = atoms.rows_of(pairs.id_a)
    b, ok_b = atoms.rows_of(pairs.id_b)
    bad = np.flatnonzero(~(ok_a & ok_b))
    if bad.size:
        k = int(bad[0])
        missing = pairs.id_a[k] if not ok_a[k] else pairs.id_b[k]
        raise frame_error(atoms, f"pair contact at {where(k)} names particle id {missing}, which is not in the atom dump")
    d = atoms.pos[a] - atoms.pos[b]
    for axis in range(3):
        if periodic[axis]:
            length = atoms.bounds[axis][1] - atoms.bounds[axis][0]
            d[:, axis] -= length * np.round(d[:, axis] / length)  # minimum image
    ra, rb = atoms.radius[a], atoms.radius[b]
    from_pos = ra + rb - np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    if pairs.delta is not None:
        delta = pairs.delta
        # Checked on every row, insulators included: a mismatch means the dumps disagree.
        off = np.flatnonzero(np.abs(delta - from_pos) > cfg.scene.contact_mismatch_tolerance * np.minimum(ra, rb))
        if off.size:
            k = int(off[0])
            raise frame_error(atoms, f"pair contact {pairs.id_a[k]}–{pairs.id_b[k]} at {where(k)}: the pair "
                              f"dump gives overlap {delta[k]:e} m but the atom positions give {from_pos[k]:e} m; "
                              "the dumps disagree (different timesteps, or positions written with too few digits?)")
    else:
        delta = from_pos
    lo, hi = np.minimum(pairs.id_a, pairs.id_b), np.maximum(pairs.id_a, pairs.id_b)
    order = np.lexsort((hi, lo))
    twice = np.flatnonzero((np.diff(lo[order]) == 0) & (np.diff(hi[order]) == 0))
    if twice.size:
        k1, k2 = sorted((int(order[twice[0]]), int(order[twice[0] + 1])))
        raise frame_error(atoms, f"pair contact {lo[k1]}–{hi[k1]} is listed twice, at {where(k1)} and {where(k2)}")
    keep = (sigma[a] > 0) & (sigma[b] > 0) & (delta > 0)
    a, b, delta = a[keep], b[keep], delta[keep]
    return np.minimum(a, b), np.maximum(a, b), delta


def geometric_pairs(atoms: Atoms, conductive: np.ndarray):
    """All touching conductive pairs from positions: a k-d tree query within the largest
    diameter, then the exact test r_i + r_j − |x_i − x_j| > 0."""
    if conductive.size < 2:
        e = np.empty(0, np.int64)
        return e, e, np.empty(0)
    pos, rad = atoms.pos[conductive], atoms.radius[conductive]
    tree = cKDTree(pos)
    # A hair above 2 r_max so that a pair of the largest spheres at a tiny overlap is not
    # lost to the tree's own rounding; the exact test below decides.
    pairs = tree.query_pairs(2.0 * rad.max() * (1.0 + 1e-12), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = pos[i] - pos[j]
    d2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
    s = rad[i] + rad[j]
    touch = d2 < s * s
    delta = s[touch] - np.sqrt(d2[touch])
    i, j = conductive[i[touch]], conductive[j[touch]]
    keep = delta > 0
    return np.minimum(i, j)[keep], np.maximum(i, j)[keep], delta[keep]


def surface_contacts(surface: Surface, atoms: Atoms, sigma: np.ndarray, conductive: np.ndarray,
                     walls: Optional[Local]):
    """Conductive particles touching a surface (one contact each) and their DEM overlaps."""
    if surface.mesh is not None and walls is not None:
        sel = np.flatnonzero(walls.id_a == surface.mesh)
        rows, ok = atoms.rows_of(walls.id_b[sel])
        if not ok.all():
            k = int(sel[np.flatnonzero(~ok)[0]])
            raise frame_error(atoms, f"wall contact at {walls.path}:{walls.data_line + k} names particle id "
                              f"{walls.id_b[k]}, which is not in the atom dump")
        if walls.delta is not None:
            delta = walls.delta[sel]
        elif walls.pos is not None:
            p = walls.pos[sel]
            dist = np.sqrt((p[:, 0] - p[:, 3]) ** 2 + (p[:, 1] - p[:, 4]) ** 2 + (p[:, 2] - p[:, 5]) ** 2)
            delta = atoms.radius[rows] - dist
        else:
            raise frame_error(atoms, f"the wall contact dump {walls.path} has neither delta nor pos columns")
        keep = (sigma[rows] > 0) & (delta > 0)
        rows, delta = rows[keep], delta[keep]
        # Several triangles of one mesh: keep the deepest row of each particle.
        order = np.lexsort((-delta, rows))
        rows, delta = rows[order], delta[order]
        first = np.ones(rows.size, bool)
        first[1:] = rows[1:] != rows[:-1]
        return rows[first], delta[first]
    if surface.shape is None:
        raise frame_error(atoms, f"surface {surface.name!r} is given only by a mesh index; name the wall "
                          "contact dump in [dump] wall_contacts or give the surface a shape")
    delta = atoms.radius[conductive] - surface_distance(surface.shape, atoms.pos[conductive])
    keep = delta > 0
    return conductive[keep], delta[keep]


def attachments(cfg: Config, surface: Surface, atoms: Atoms, material, sigma, rows, delta):
    """Conductance of each touching particle to the electrode node (np.inf = ideal), and
    the number of deep contacts clamped."""
    if cfg.scene.electrode_contact == "ideal":
        return np.full(rows.size, np.inf), 0
    s = cfg.scene
    wall_f = np.array([correction_factor(m.sim, surface.sim, m.real, surface.real) for m in s.materials])
    d = delta * wall_f[material[rows]] if rows.size else delta
    try:
        ohm, deep = wall_half_resistance(atoms.radius[rows], sigma[rows], d, s.deep_overlap)
    except ModelError as e:
        raise frame_error(atoms, f"particle {atoms.ids[rows[e.index]]} against surface "
                          f"{surface.name!r}: {e}") from None
    with np.errstate(divide="ignore"):
        g = 1.0 / ohm  # a deep or too small half-term is an ideal attachment
    return np.where(np.isfinite(g), g, np.inf), int(deep.sum())


def step_time(timestep: int, dt: float) -> float:
    per_second = 1.0 / dt
    rounded = round(per_second)
    if rounded >= 1 and abs(per_second - rounded) <= 1e-9 * rounded:
        return timestep / rounded
    return timestep * dt


# Graph nodes of the two electrodes (particle rows are 0..n-1).
CATHODE, ANODE = -1, -2


def process_frame(cfg: Config, raw_atoms: RawFrame, raw_pairs, raw_walls, clock) -> dict:
    t0 = clock()
    atoms = parse_atoms(raw_atoms)
    pairs = parse_local(raw_pairs, cfg.pair_layout, False) if raw_pairs is not None else None
    walls = (parse_local(raw_walls, cfg.wall_layout, cfg.wall_layout.delta is None)
             if raw_walls is not None else None)
    t1 = clock()

    # Materials: every atom type must be listed; σ = 0 marks insulators.
    s = cfg.scene
    n = atoms.ids.size
    types = atoms.types
    lut_types = np.array(sorted(s.type_material), dtype=np.int64)
    lut_mat = np.array([s.type_material[t] for t in lut_types], dtype=np.int64)
    k = np.searchsorted(lut_types, types)
    k = np.minimum(k, max(lut_types.size - 1, 0))
    known = lut_types[k] == types if lut_types.size else np.zeros(n, bool)
    if not known.all():
        r = int(np.flatnonzero(~known)[0])
        raise frame_error(atoms, f"particle {atoms.ids[r]} (line {atoms.data_line + r}) has atom type "
                          f"{types[r]}, which no [materials] table of {s.path} lists")
    material = lut_mat[k] if n else np.empty(0, np.int64)
    cond = np.array([m.conductivity or 0.0 for m in s.materials])
    sigma = cond[material] if n else np.empty(0)
    conductive = np.flatnonzero(sigma > 0)

    # Particle–particle contacts → eq. 14 on the corrected overlaps → conductances.
    i, j, delta = pair_contacts(cfg, atoms, sigma, conductive, pairs)
    delta_true = delta * cfg.factor[material[i], material[j]] if i.size else delta
    try:
        ohm, deep = pair_resistance(atoms.radius[i], atoms.radius[j], sigma[i], sigma[j],
                                    delta_true, s.deep_overlap)
    except ModelError as e:
        raise frame_error(atoms, f"contact {atoms.ids[i[e.index]]}–{atoms.ids[j[e.index]]}: {e}") from None
    n_deep = int(deep.sum())
    with np.errstate(divide="ignore"):
        g = 1.0 / ohm
    if not np.isfinite(g).all():
        k = int(np.flatnonzero(~np.isfinite(g))[0])
        raise frame_error(atoms, f"contact {atoms.ids[i[k]]}–{atoms.ids[j[k]]}: resistance {ohm[k]:e} Ω "
                          "is too small to invert")

    # Electrode contacts.
    c_rows, c_delta = surface_contacts(cfg.cathode, atoms, sigma, conductive, walls)
    a_rows, a_delta = surface_contacts(cfg.anode, atoms, sigma, conductive, walls)
    c_g, c_deep = attachments(cfg, cfg.cathode, atoms, material, sigma, c_rows, c_delta)
    a_g, a_deep = attachments(cfg, cfg.anode, atoms, material, sigma, a_rows, a_delta)
    n_deep += c_deep + a_deep
    t2 = clock()

    row = {
        "timestep": atoms.timestep,
        "time_s": None if s.dump.get("dt") is None else step_time(atoms.timestep, s.dump["dt"]),
        "resistance_ohm": math.inf, "connected": False,
        "n_particles": n, "n_conductive": int(conductive.size), "n_contacts": int(i.size),
        "n_cathode": int(c_rows.size), "n_anode": int(a_rows.size), "n_network": 0,
        "n_deep": n_deep, "current_imbalance": None, "residual": None, "n_solved": 0,
    }
    net = build_network(n, i, j, g, c_rows, c_g, a_rows, a_g)
    t3 = clock()
    if net == "short":
        row.update(resistance_ohm=0.0, connected=True, current_imbalance=0.0, residual=0.0)
    elif net is not None:
        H, free = net
        res, imbalance, residual = solve_network(H, free)
        row.update(resistance_ohm=res, connected=True, n_solved=len(free),
                   current_imbalance=imbalance, residual=residual)
    rep = cfg.report
    row["resistance_full_ohm"] = row["resistance_ohm"] * rep.series / (rep.parallel * rep.length_scale)
    t4 = clock()
    row["timings"] = (t1 - t0, t2 - t1, t3 - t2, t4 - t3)
    # rca's unknown count, for the n_network column only: not part of the papers' pipeline,
    # so outside the stage timings.
    if isinstance(net, tuple):
        row["n_network"] = rca_unknowns(net[0]) if cfg.rca_count else len(net[1])
    return row


# ---------------------------------------------------------------------------------------
# The network (§3): NetworkX for connectivity, SciPy for the Laplacian solve
# ---------------------------------------------------------------------------------------

def build_network(n, i, j, g, c_rows, c_g, a_rows, a_g):
    """The graph of the component joining the electrodes, without dangling trees.

    Nodes are particle rows 0..n-1 and the two electrodes CATHODE, ANODE; edge weights are
    conductances in S. Ideally attached particles are merged into their electrode node.
    Returns None (open circuit), "short" (a particle ideally on both electrodes), or
    (graph, free nodes).
    """
    ideal_c, ideal_a = np.isinf(c_g), np.isinf(a_g)
    if np.intersect1d(c_rows[ideal_c], a_rows[ideal_a]).size:
        return "short"
    node = np.arange(n, dtype=np.int64)  # node of each row
    node[c_rows[ideal_c]] = CATHODE
    node[a_rows[ideal_a]] = ANODE

    # Every conductance in node space; parallel edges (from merging) add up.
    u = np.concatenate([node[i], node[c_rows[~ideal_c]], node[a_rows[~ideal_a]]])
    v = np.concatenate([node[j], np.full((~ideal_c).sum(), CATHODE), np.full((~ideal_a).sum(), ANODE)])
    w = np.concatenate([g, c_g[~ideal_c], a_g[~ideal_a]])
    keep = u != v  # both ends on one electrode: no current
    lo, hi, w = np.minimum(u, v)[keep], np.maximum(u, v)[keep], w[keep]
    order = np.lexsort((hi, lo))
    lo, hi, w = lo[order], hi[order], w[order]
    first = np.ones(lo.size, bool)
    first[1:] = (lo[1:] != lo[:-1]) | (hi[1:] != hi[:-1])
    starts = np.flatnonzero(first)
    w = np.add.reduceat(w, starts) if w.size else w
    lo, hi = lo[starts], hi[starts]

    G = nx.Graph()
    G.add_nodes_from([CATHODE, ANODE])
    G.add_weighted_edges_from(zip(lo.tolist(), hi.tolist(), w.tolist()))
    component = nx.node_connected_component(G, CATHODE)
    if ANODE not in component:
        return None
    # Dangling trees carry no current: peel free nodes of degree ≤ 1 until none is left.
    alive = component - {CATHODE, ANODE}
    degree = dict(G.degree(alive))
    stack = [x for x, d in degree.items() if d <= 1]
    while stack:
        x = stack.pop()
        if x not in alive:
            continue
        alive.discard(x)
        for y in G[x]:
            if y in alive:
                degree[y] -= 1
                if degree[y] <= 1:
                    stack.append(y)
    free = sorted(alive)
    return G.subgraph(free + [CATHODE, ANODE]), free


def _peel(H) -> int:
    """Drops free nodes of degree ≤ 1 until none is left; returns how many."""
    stack = [x for x, d in H.degree() if x >= 0 and d <= 1]
    dropped = 0
    while stack:
        x = stack.pop()
        if x not in H:
            continue
        nbrs = [y for y in H[x] if y >= 0]
        H.remove_node(x)
        dropped += 1
        stack += [y for y in nbrs if H.degree(y) <= 1]
    return dropped


def rca_unknowns(H) -> int:
    """The number of unknowns rca solves for (its `n_network`, since rca commit 61791a5):
    the free nodes left once dangling trees are dropped and every maximal chain of free
    degree-2 nodes is contracted into one edge, repeated until nothing changes (a chain
    that closes on a node leaves that node with fewer neighbours). Topology only: this
    peer solves the full system and does not use the contraction for its result."""
    H = nx.Graph(H)
    while True:
        dropped = _peel(H)
        links = [x for x, d in H.degree() if x >= 0 and d == 2]
        chains = list(nx.connected_components(H.subgraph(links)))
        ends = []
        for chain in chains:
            out = [y for x in chain for y in H[x] if y not in chain]
            if len(out) == 2 and out[0] != out[1]:
                ends.append(out)  # one resistor between the chain's two ends
        for chain in chains:
            H.remove_nodes_from(chain)
        H.add_edges_from(ends)  # merges with a parallel edge, as rca does
        if not dropped and not chains:
            return H.number_of_nodes() - 2


def solve_network(H, free):
    """R, Kirchhoff imbalance and relative backward error of the cathode 1 V / anode 0 V solve."""
    nf = len(free)
    L = nx.laplacian_matrix(H, nodelist=free + [CATHODE, ANODE], weight="weight").tocsc()
    direct = -L[nf, nf + 1]  # conductance straight from cathode to anode
    if nf == 0:
        return 1.0 / direct, 0.0, 0.0
    A = L[:nf, :nf]
    g_c = -L[:nf, [nf]].toarray().ravel()  # conductances to the cathode
    g_a = -L[:nf, [nf + 1]].toarray().ravel()  # and to the anode
    b = g_c * 1.0  # Dirichlet: V_cathode = 1, V_anode = 0
    # SuperLU with its default COLAMD ordering: on the 200k-particle bed 0.08 s against
    # 1.6 s with MMD_AT_PLUS_A (see README.md).
    v = spla.spsolve(A, b)
    i_cathode = float(g_c @ (1.0 - v)) + direct
    i_anode = float(g_a @ v) + direct
    current = 0.5 * (i_cathode + i_anode)
    r = b - A @ v
    a_norm = abs(A).sum(axis=1).max()
    denom = a_norm * np.abs(v).max() + np.abs(b).max()
    residual = float(np.abs(r).max() / denom) if denom > 0 else 0.0
    return 1.0 / current, abs(i_cathode - i_anode) / current, residual


# ---------------------------------------------------------------------------------------
# Inputs: DUMPS (directory / file / glob) and the scene's globs
# ---------------------------------------------------------------------------------------

def _has_glob(s: str) -> bool:
    return any(c in s for c in "*?[")


def base_dir(dumps: str) -> str:
    if os.path.isdir(dumps):
        return dumps
    if os.path.isfile(dumps) or _has_glob(dumps):
        parts = []
        for comp in os.path.dirname(dumps).split(os.sep):
            if _has_glob(comp):
                break
            parts.append(comp)
        d = os.sep.join(parts)
        return d or "."
    return dumps


def expand(base: str, patterns: list, key: str) -> list:
    out = set()
    for p in patterns:
        full = p if os.path.isabs(p) else os.path.join(glob.escape(base), p)
        found = [f for f in glob.glob(full) if os.path.isfile(f)]
        if not found:
            raise PeerError(f"{key} = {p!r} matches no file ({os.path.join(base, p)})")
        out.update(found)
    return sorted(out)


def sniff_is_atoms(path: str) -> bool:
    try:
        with open_dump(path) as f:
            head = f.read(1 << 16)
    except (OSError, EOFError, gzip.BadGzipFile):
        return False
    if not head.startswith(MARKER):
        return False
    try:
        return parse_header(RawFrame(path, 1, 0, head, True)).kind == "atoms"
    except PeerError:
        return False


def resolve_inputs(dumps: str, scene: Scene):
    base = base_dir(dumps)
    if os.path.isdir(dumps):
        if "atoms" in scene.dump:
            atoms = expand(base, scene.dump["atoms"], "dump.atoms")
        else:
            atoms = sorted(os.path.join(dumps, f) for f in os.listdir(dumps)
                           if os.path.isfile(os.path.join(dumps, f)) and sniff_is_atoms(os.path.join(dumps, f)))
            if not atoms:
                raise PeerError(f"{dumps}: no LIGGGHTS atom dump (dump custom) found; name them with "
                                "[dump] atoms = [\"glob\"] in the scene")
    elif os.path.isfile(dumps):
        atoms = [dumps]
    elif _has_glob(dumps):
        atoms = sorted(f for f in glob.glob(dumps) if os.path.isfile(f))
        if not atoms:
            raise PeerError(f"{dumps!r} matches no file")
    else:
        raise PeerError(f"{dumps}: no such file or directory")
    pairs = walls = None
    if "pair_contacts" in scene.dump:
        try:
            layout = local_layout("pair", scene.dump.get("pair_keywords", DEFAULT_KEYWORDS))
        except PeerError as e:
            raise PeerError(f"{scene.path}: dump.pair_keywords: {e}") from None
        pairs = (expand(base, scene.dump["pair_contacts"], "dump.pair_contacts"), layout)
    if "wall_contacts" in scene.dump:
        try:
            layout = local_layout("wall", scene.dump.get("wall_keywords", DEFAULT_KEYWORDS))
        except PeerError as e:
            raise PeerError(f"{scene.path}: dump.wall_keywords: {e}") from None
        if layout.delta is None and layout.pos is None:
            raise PeerError(f"{scene.path}: dump.wall_keywords must include \"delta\" (or \"pos\") to know "
                            "each wall contact's overlap")
        walls = (expand(base, scene.dump["wall_contacts"], "dump.wall_contacts"), layout)
    return atoms, pairs, walls


# ---------------------------------------------------------------------------------------
# CSV output: numbers in their shortest round-trip form, written as rca (ryu) writes them
# ---------------------------------------------------------------------------------------

def fmt_f64(v: float) -> str:
    v = float(v)  # a NumPy scalar's repr is not the bare number
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0.0:
        return "-0.0" if math.copysign(1.0, v) < 0 else "0.0"
    sign = "-" if v < 0 else ""
    t = Decimal(repr(abs(v))).as_tuple()  # repr: the shortest digits that round-trip
    digits = "".join(map(str, t.digits))
    k = t.exponent
    stripped = digits.rstrip("0")
    k += len(digits) - len(stripped)
    digits = stripped.lstrip("0")
    length = len(digits)
    kk = length + k  # 10^(kk-1) <= v < 10^kk
    if 0 <= k and kk <= 16:
        out = digits + "0" * k + ".0"
    elif 0 < kk <= 16:
        out = digits[:kk] + "." + digits[kk:]
    elif -5 < kk <= 0:
        out = "0." + "0" * (-kk) + digits
    elif length == 1:
        out = f"{digits}e{kk - 1}"
    else:
        out = f"{digits[0]}.{digits[1:]}e{kk - 1}"
    return sign + out


def csv_fields(row: dict, timings: bool, n_solved: bool = False) -> list:
    opt = lambda v: "" if v is None else fmt_f64(v)
    f = [str(row["timestep"]), opt(row["time_s"]), fmt_f64(row["resistance_ohm"]),
         fmt_f64(row["resistance_full_ohm"]), "true" if row["connected"] else "false"]
    f += [str(row[k]) for k in ("n_particles", "n_conductive", "n_contacts", "n_cathode",
                                "n_anode", "n_network", "n_deep")]
    f += [opt(row["current_imbalance"]), opt(row["residual"])]
    if timings:
        f += [fmt_f64(t) for t in row["timings"]]
    if n_solved:
        f.append(str(row["n_solved"]))
    return f


# ---------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------

def run(args) -> int:
    scene_path = args.scene or os.path.join(base_dir(args.dumps), "scene.toml")
    scene = load_scene(scene_path)
    cathode, anode = scene.surface(args.cathode), scene.surface(args.anode)
    if args.cathode == args.anode:
        raise PeerError(f"cathode and anode are both {args.cathode!r}; name two different surfaces")
    atoms, pairs, walls = resolve_inputs(args.dumps, scene)
    nm = len(scene.materials)
    factor = np.ones((nm, nm))
    for a, ma in enumerate(scene.materials):
        for b, mb in enumerate(scene.materials):
            factor[a, b] = correction_factor(ma.sim, mb.sim, ma.real, mb.real)
    cfg = Config(scene, cathode, anode, pairs and pairs[1], walls and walls[1],
                 scene.report_for(args.cathode, args.anode), factor, not args.no_rca_count)
    pair_stream = LocalStream("pair contact", pairs[0]) if pairs else None
    wall_stream = LocalStream("wall contact", walls[0]) if walls else None

    out = open(args.output, "w", newline="\n") if args.output else sys.stdout
    warn = (lambda m: None) if args.quiet else (lambda m: print(f"warning: {m}", file=sys.stderr))
    rows = skipped = 0
    try:
        header = CSV_COLUMNS + (TIMING_COLUMNS if args.timings else []) + (["n_solved"] if args.n_solved else [])
        out.write(",".join(header) + "\n")
        out.flush()
        for raw, is_last in iter_series(atoms):
            local = []
            missing = None
            for stream in (pair_stream, wall_stream):
                if stream is None:
                    local.append(None)
                    continue
                f = stream.take(raw.timestep)
                if f is None and missing is None:
                    missing = (f"{raw.path}: timestep {raw.timestep}: the {stream.what} dump has no frame "
                               f"for this timestep (read {', '.join(stream.files)})")
                local.append(f)
            if missing is not None:
                if is_last:
                    warn(f"{missing}; skipping this last frame (still being written?)")
                    skipped += 1
                    break
                raise PeerError(missing)
            try:
                row = process_frame(cfg, raw, local[0], local[1], time.perf_counter)
            except TruncatedFrame as e:
                if not is_last:
                    raise
                warn(f"{e}; skipping this last frame (still being written?)")
                skipped += 1
                continue
            out.write(",".join(csv_fields(row, args.timings, args.n_solved)) + "\n")
            out.flush()
            rows += 1
    finally:
        if out is not sys.stdout:
            out.close()
    if skipped and not args.quiet:
        print(f"{rows} rows written, {skipped} frame(s) skipped", file=sys.stderr)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="rca_peer.py", description=__doc__.split("\n\n")[0])
    p.add_argument("dumps", metavar="DUMPS", help="a directory of dumps, one dump file, or a glob (quote it)")
    p.add_argument("--cathode", required=True, help="surface at 1 V (a [surfaces.NAME] of the scene)")
    p.add_argument("--anode", required=True, help="surface at 0 V")
    p.add_argument("--scene", help="scene file [default: DUMPS/scene.toml, or next to the file or glob]")
    p.add_argument("-o", "--output", help="write the CSV here instead of stdout")
    p.add_argument("--timings", action="store_true", help="add per-stage seconds to each row")
    p.add_argument("--n-solved", action="store_true",
                   help="add a last column n_solved: the unknowns this peer solves for (the "
                        "papers' system, without rca's series-chain contraction)")
    p.add_argument("--no-rca-count", action="store_true",
                   help="report this peer's own unknowns as n_network instead of counting rca's "
                        "(skips that bookkeeping, ~1 s at 200k particles; for timing runs)")
    p.add_argument("-q", "--quiet", action="store_true", help="no warnings on stderr")
    args = p.parse_args(argv)
    try:
        return run(args)
    except PeerError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
